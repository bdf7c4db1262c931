"""Packages libprt and prt.h with the Python code, so an installed `prt` needs no build tree.

Where the library comes from, first match wins:
  1. PRT_LIBRARY (path of libprt.so), with PRT_INCLUDE (prt.h or its folder) for the header;
  2. PRT_BUILD_DIR/lib/libprt.so (a CMake build folder);
  3. <repository>/build/lib/libprt.so, what `make` builds (the repository is PRT_SOURCE_DIR, else
     the folder two levels above this file);
  4. otherwise CMake builds the `prt` target of the repository into setuptools' build_temp
     (needs cmake and the library's dependencies: `make deps`).
The header is PRT_INCLUDE, else <repository>/include/prt.h. Both files are copied into
prt/_lib/, where the package looks first after PRT_LIBRARY (prt/_loader.py).
"""
import importlib.util
import os
import shutil
import subprocess
import sys

from setuptools import setup
from setuptools.command.build_py import build_py
from setuptools.dist import Distribution

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.abspath(os.environ.get("PRT_SOURCE_DIR") or os.path.join(HERE, "..", ".."))
LIB_NAME = "libprt.dylib" if sys.platform == "darwin" else "libprt.so"


def _header():
    inc = os.environ.get("PRT_INCLUDE")
    if inc:
        return os.path.join(inc, "prt.h") if os.path.isdir(inc) else inc
    return os.path.join(REPO, "include", "prt.h")


def _version():
    spec = importlib.util.spec_from_file_location("_prt_header", os.path.join(HERE, "prt", "_header.py"))
    header = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(header)
    with open(_header(), encoding="utf-8") as f:
        c = header.preprocess(f.read())[1]
    return "%d.%d.%d" % (c["PRT_VERSION_MAJOR"], c["PRT_VERSION_MINOR"], c["PRT_VERSION_PATCH"])


def _find_or_build_library(build_temp):
    candidates = []
    if os.environ.get("PRT_LIBRARY"):
        candidates.append(os.environ["PRT_LIBRARY"])
    if os.environ.get("PRT_BUILD_DIR"):
        candidates.append(os.path.join(os.environ["PRT_BUILD_DIR"], "lib", LIB_NAME))
    candidates.append(os.path.join(REPO, "build", "lib", LIB_NAME))
    for c in candidates:
        if os.path.isfile(c):
            print("prt: packaging %s" % c)
            return c
    if not os.path.isfile(os.path.join(REPO, "CMakeLists.txt")):
        raise SystemExit("prt: no libprt found (tried %s) and no CMakeLists.txt in %s to build one; "
                         "set PRT_LIBRARY or PRT_SOURCE_DIR" % (", ".join(candidates), REPO))
    cmake = shutil.which("cmake")
    if not cmake:
        raise SystemExit("prt: no libprt found (tried %s) and no cmake to build it; run `make` at the "
                         "repository root first" % ", ".join(candidates))
    build = os.path.join(os.path.abspath(build_temp), "cmake")
    print("prt: no libprt found (tried %s); building it in %s" % (", ".join(candidates), build))
    subprocess.check_call([cmake, "-S", REPO, "-B", build, "-DCMAKE_BUILD_TYPE=Release"])
    subprocess.check_call([cmake, "--build", build, "--target", "prt", "-j", str(os.cpu_count() or 2)])
    return os.path.join(build, "lib", LIB_NAME)


class BuildPyWithLibrary(build_py):
    def run(self):
        super().run()
        build_temp = self.get_finalized_command("build").build_temp
        library = _find_or_build_library(build_temp)
        target = os.path.join(self.build_lib, "prt", "_lib")
        os.makedirs(target, exist_ok=True)
        # The real file, not the libprt.so -> libprt.so.0 -> libprt.so.0.1.0 symlinks.
        shutil.copyfile(os.path.realpath(library), os.path.join(target, LIB_NAME))
        shutil.copymode(os.path.realpath(library), os.path.join(target, LIB_NAME))
        shutil.copyfile(_header(), os.path.join(target, "prt.h"))


class BinaryDistribution(Distribution):
    """The wheel holds a shared library: tag it for this platform, not as pure Python."""

    def has_ext_modules(self):
        return True


cmdclass = {"build_py": BuildPyWithLibrary}
try:
    try:
        from setuptools.command.bdist_wheel import bdist_wheel
    except ImportError:
        from wheel.bdist_wheel import bdist_wheel

    class PlatformWheel(bdist_wheel):
        def get_tag(self):
            # ABI-mode cffi: any Python 3 on this platform, no CPython ABI dependence.
            return ("py3", "none", super().get_tag()[2])

    cmdclass["bdist_wheel"] = PlatformWheel
except ImportError:
    pass

setup(version=_version(), cmdclass=cmdclass, distclass=BinaryDistribution)
