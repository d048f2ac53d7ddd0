import numpy as np
import pytest

from fivebar.runtime import Robot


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
