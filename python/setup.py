"""pip install --no-build-isolation ./python: installs the package CMake built (build/python/indoormap, or
$INDOORMAP_BUILD/python/indoormap) — build it first with scripts/build.sh. Nothing is compiled here."""
import os
import pathlib
import re
import shutil

from setuptools import Distribution, setup
from setuptools.command.build_py import build_py

HERE = pathlib.Path(__file__).resolve().parent
BUILD = pathlib.Path(os.environ.get("INDOORMAP_BUILD", HERE.parent / "build")).resolve()
BUILT = BUILD / "python" / "indoormap"


def version():
    text = (HERE.parent / "CMakeLists.txt").read_text()
    return re.search(r"project\(indoormap VERSION ([0-9.]+)", text).group(1)


class CopyBuiltPackage(build_py):
    """The package is CMake's output: copy it into the wheel."""

    def run(self):
        super().run()
        if not list(BUILT.glob("_indoormap*.so")):
            raise SystemExit(f"{BUILT}: the compiled module is missing; build first (bash scripts/build.sh)")
        target = pathlib.Path(self.build_lib) / "indoormap"
        target.mkdir(parents=True, exist_ok=True)
        for f in BUILT.iterdir():
            if f.suffix in (".py", ".so"):
                shutil.copy2(f, target / f.name)


class BinaryDistribution(Distribution):
    """A compiled module: the wheel is for this platform and Python only."""

    def has_ext_modules(self):
        return True


setup(version=version(), packages=["indoormap"], cmdclass={"build_py": CopyBuiltPackage}, distclass=BinaryDistribution)
