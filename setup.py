"""Package discovery for the fivebar-codegen distribution; the metadata is in pyproject.toml.

The repository keeps the installed packages in top-level folders (derive/, generated/,
runtime/, templates/, robots/) that install as fivebar.derive, fivebar.generated, ... .
setuptools cannot discover packages under such a mapping from pyproject.toml alone, so
this file walks each folder: every folder below one of them is a package, with or without
an __init__.py (e.g. generated/matlab, which holds only data), and a new subpackage
(runtime/quarc, runtime/drawing, derive/appendix, ...) needs no edit anywhere. Package data
(which file types besides .py) is listed in pyproject.toml, [tool.setuptools.package-data].

The build step also compiles the C side once, so that a first use need not (issue 21): after
the packages are copied into the build folder, ``python -m fivebar.runtime.prebuilt`` builds
each model variant's C library and single-call extension into ``fivebar/runtime/_prebuilt/``
with a manifest of build keys and SHA-256s (checked at run time like the compile cache's
sidecars; the cache stays for other flags and as the fallback). Without a compiler, or with
``FIVEBAR_NO_PREBUILD=1``, the step says so and the package installs without them. NumPy is
a build requirement for it (``setup_requires``: pip installs it into the isolated build env).

The wheel carries those binaries (a C library per variant, a CPython extension for this
interpreter's ABI), so it is not pure: :class:`BinaryDistribution` tags it for the interpreter and
platform that built it (e.g. ``cp311-cp311-linux_x86_64``), never ``py3-none-any``. The
libraries are built for the building CPU (``-march=native``); on another CPU their build key
does not match and the compile cache serves, as for any other flags.
"""
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

from setuptools import Distribution, find_namespace_packages, setup
from setuptools.command.build_py import build_py

ROOT = Path(__file__).resolve().parent

#: Installed package -> repository folder.
PACKAGE_ROOTS = {
    "fivebar": "fivebar",
    "fivebar.derive": "derive",
    "fivebar.generated": "generated",
    "fivebar.runtime": "runtime",
    "fivebar.templates": "templates",
    "fivebar.robots": "robots",
}
_NOT_PACKAGES = ["__pycache__", "*.__pycache__", "*.egg-info", "build", "dist"]


def discover_packages(root: Path = ROOT) -> list[str]:
    """Every package of the distribution, by walking the folders of PACKAGE_ROOTS."""
    packages = []
    for name, folder in PACKAGE_ROOTS.items():
        packages.append(name)
        packages += [f"{name}.{sub}" for sub in find_namespace_packages(where=str(root / folder), exclude=_NOT_PACKAGES)]
    return sorted(packages)


class BuildWithPrebuiltC(build_py):
    """build_py, then the C library and the single-call extension of every variant."""

    def run(self):
        super().run()
        if getattr(self, "editable_mode", False) or os.environ.get("FIVEBAR_NO_PREBUILD") == "1":
            return  # an editable install compiles into the cache on first use
        dest = Path(self.build_lib) / "fivebar" / "runtime" / "_prebuilt"
        shutil.rmtree(dest, ignore_errors=True)
        env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(Path(self.build_lib).resolve()),
                                                             os.environ.get("PYTHONPATH", "")]))
        start = time.perf_counter()
        print("fivebar: compiling the C backend into the package (about a minute; FIVEBAR_NO_PREBUILD=1 skips)",
              file=sys.stderr, flush=True)
        proc = subprocess.run([sys.executable, "-m", "fivebar.runtime.prebuilt", str(dest)], env=env)
        if proc.returncode != 0:
            shutil.rmtree(dest, ignore_errors=True)
            print("fivebar: the C backend was not prebuilt; the first use compiles it into the cache",
                  file=sys.stderr, flush=True)
        else:
            print(f"fivebar: C backend prebuilt in {time.perf_counter() - start:.0f} s", file=sys.stderr, flush=True)


class BinaryDistribution(Distribution):
    """The distribution carries binaries (built in build_py, not as ext_modules): saying so
    makes the wheel non-pure, installed into platlib and tagged for this interpreter, ABI and
    platform (e.g. cp311-cp311-linux_x86_64) instead of py3-none-any."""

    def has_ext_modules(self):
        return True


CMDCLASS = {"build_py": BuildWithPrebuiltC}

if __name__ == "__main__":
    setup(packages=discover_packages(), package_dir=dict(PACKAGE_ROOTS), setup_requires=["numpy>=1.26"],
          cmdclass=CMDCLASS, distclass=BinaryDistribution)
