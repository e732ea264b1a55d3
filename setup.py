"""Builds cubist's compiled module (_cubist) with CMake for `pip install .`; the rest of the
package is pyproject.toml's. Only the library and the module are built: no command, Vulkan,
preview or tests."""

import os
import subprocess
import sys
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).resolve().parent


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build = Path(self.build_temp) / "cmake"
        build.mkdir(parents=True, exist_ok=True)
        flags = [
            "-DCMAKE_BUILD_TYPE=Release",
            f"-DPython3_EXECUTABLE={sys.executable}",
            *(f"-DCUBIST_{name}=OFF" for name in ("CLI", "VULKAN", "PREVIEW", "TESTS", "INSTALL")),
            "-DCUBIST_PYTHON=ON",
        ]
        subprocess.run(["cmake", "-S", str(ROOT), "-B", str(build), *flags], check=True)
        jobs = str(os.cpu_count() or 1)
        subprocess.run(["cmake", "--build", str(build), "--target", "cubist_python", "-j", jobs], check=True)
        built = next((build / "python" / "cubist").glob("_cubist*.so"))
        target = Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        self.copy_file(str(built), str(target))


setup(ext_modules=[Extension("cubist._cubist", sources=[])], cmdclass={"build_ext": CMakeBuild})
