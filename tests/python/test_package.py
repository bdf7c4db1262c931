"""The README's `pip install ./bindings/python`: the package carries libprt, prt.h and the headers
prt.h includes (prt_homework.h, prt_version.h), and imports from where it was installed, with no
PRT_LIBRARY or PRT_INCLUDE to help it. (A header missing from the package broke the install once.)"""
import os
import subprocess
import sys

import pytest

from conftest import REPO


def test_the_package_carries_every_header_and_imports(tmp_path):
    # A venv of Python 3.12 or later has no setuptools unless asked ([test] brings it).
    pytest.importorskip("setuptools", reason="setup.py needs setuptools (pip install setuptools)")
    env = {k: v for k, v in os.environ.items() if k not in ("PRT_LIBRARY", "PRT_INCLUDE")}
    target = tmp_path / "site"
    # What pip runs for a source install (setup.py's build_py copies the library and headers),
    # without pip's isolated build environment, which would need PyPI.
    r = subprocess.run([sys.executable, "setup.py", "-q", "build_py", "--build-lib", str(target)],
                       env=env, capture_output=True, text=True, timeout=300,
                       cwd=os.path.join(REPO, "bindings", "python"))
    assert r.returncode == 0, r.stdout + r.stderr
    lib = target / "prt" / "_lib"
    assert {"prt.h", "prt_homework.h", "prt_version.h"} <= set(os.listdir(lib))
    env["PYTHONPATH"] = str(target)
    r = subprocess.run([sys.executable, "-c", "import prt; print(prt.VERSION, prt.header_path)"],
                       env=env, capture_output=True, text=True, timeout=120, cwd=str(tmp_path))
    assert r.returncode == 0, r.stderr
    version, header = r.stdout.split()
    assert header == str(lib / "prt.h")
    assert version.count(".") == 2
