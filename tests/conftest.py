import os
import shutil
import threading

import numpy as np
import pytest

from fivebar.runtime import Robot


def pytest_sessionstart(session):
    """Under pytest-xdist (`make test` runs two workers), build the compiled artefacts once,
    here in the controlling process, before the workers start: both model variants' C
    libraries and their single-call extensions, the two compiles side by side. Otherwise
    each worker's first C test compiles the same libraries again (about 7 s of CPU each).
    The workers then load them from the compile cache; any failure is left to the tests."""
    config = session.config
    if hasattr(config, "workerinput") or not getattr(config.option, "numprocesses", None):
        return
    if shutil.which(os.environ.get("CC") or "cc") is None:
        return

    from fivebar.runtime import backend as backend_mod
    models = ("physical", "thesis")

    def build(model):
        try:
            backend_mod.compile_library(model)
        except Exception:  # noqa: BLE001 - the tests that need it say what is wrong
            pass

    threads = [threading.Thread(target=build, args=(model,)) for model in models]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    # One after the other: cffi's compile changes the process's working directory.
    for model in models:
        try:
            backend_mod._api_module(backend_mod.CBackend(model))
        except Exception:  # noqa: BLE001
            pass


@pytest.fixture(scope="session")
def robot():
    """The embedded Quanser robot on the C backend (the compiler is part of the test rig)."""
    return Robot.default(backend="c")


@pytest.fixture(scope="session")
def robot_numpy():
    return Robot.default(backend="numpy")


@pytest.fixture
def rng():
    return np.random.default_rng(20181213)
