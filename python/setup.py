"""setuptools hook of pyproject.toml: with GEO_BUNDLE_LIBRARY=/path/to/libgeo.so.0
in the environment, pip install ./python copies that library into the
package, which then needs neither GEO_LIBRARY nor an installed libgeo."""
import os
import shutil

from setuptools import setup
from setuptools.command.build_py import build_py


class BuildPy(build_py):
    def run(self):
        super().run()
        bundle = os.environ.get("GEO_BUNDLE_LIBRARY")
        if bundle:
            target = os.path.join(self.build_lib, "geo", "libgeo.so.0")
            shutil.copyfile(bundle, target)


setup(cmdclass={"build_py": BuildPy})
