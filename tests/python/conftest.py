"""Shared fixtures of the Python binding's tests (run by `make test`; see bindings/python/README.md).

The binding under test is the source tree's (bindings/python), whatever is installed. It finds
libprt as prt/_loader.py says: PRT_LIBRARY, else the package copy, else PRT_BUILD_DIR or the
repository's build/. The C command-line tool the parity tests compare against is PRT_CLI, else
bin/prt of the build folder the library came from. Nothing is skipped for a missing library or
tool: the run fails and says what to set.
"""
import os
import subprocess
import sys
import tempfile

import pytest

REPO = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
sys.path.insert(0, os.path.join(REPO, "bindings", "python"))

# PoCL compiles kernels into a cache it must be able to write (docs/style.md); CTest and the
# Makefile set it, a bare `pytest` gets a private one rather than ~/.cache.
os.environ.setdefault("POCL_CACHE_DIR", os.path.join(tempfile.gettempdir(), "prt-pytest-pocl-cache"))
os.makedirs(os.environ["POCL_CACHE_DIR"], exist_ok=True)

import prt  # noqa: E402  (fails here, with the lookup order in the message, when libprt is missing)



def pytest_configure(config):
    # Tests about OpenCL itself (devices, driver diagnostics): CTest's python_bindings_host runs
    # the rest with PRT_DEVICE=host (-m "not opencl").
    config.addinivalue_line("markers", "opencl: needs the OpenCL engine (left out under PRT_DEVICE=host)")
    config.addinivalue_line("markers", "dask: starts a Dask cluster of local processes (CTest's python_distributed)")


TEST_DATA = os.path.join(REPO, "tests", "data")
BUNNY = os.path.join(TEST_DATA, "meshes", "bunny_5k.obj")
STUDIO = os.path.join(REPO, "data", "env", "studio.exr")
HOMEWORK_XML = os.path.join(TEST_DATA, "games202", "prt.xml")


def pytest_report_header(config):
    return "prt %s: library %s, header %s" % (prt.VERSION, prt.library_path, prt.header_path)


@pytest.fixture(scope="session")
def ctx():
    """One context for the session: creating one builds the kernels (about a second on PoCL)."""
    return prt.Context()


@pytest.fixture(scope="session")
def bunny(ctx):
    scene = prt.Scene(ctx)
    scene.load_mesh(BUNNY)
    return scene.commit()


@pytest.fixture(scope="session")
def cli():
    """Runs the C command-line tool: cli("light", ...) -> CompletedProcess (checked)."""
    path = os.environ.get("PRT_CLI") or os.path.join(os.path.dirname(os.path.dirname(prt.library_path)), "bin", "prt")
    if not os.access(path, os.X_OK):
        pytest.fail("the C command-line tool is needed to compare against and %s is not there: build "
                    "the prt_cli target next to %s, or set PRT_CLI=/path/to/prt" % (path, prt.library_path))

    def run(*args):
        return subprocess.run([path] + [str(a) for a in args], check=True, capture_output=True, text=True)

    return run


def read_bytes(path):
    with open(path, "rb") as f:
        return f.read()
