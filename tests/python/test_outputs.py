"""Outputs as one set (prt.OutputSet, homework.bake), and work that needs no OpenCL device."""
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import prt
from prt import homework

from conftest import BUNNY, HOMEWORK_XML, REPO


def test_output_set_commits_together_and_a_failure_replaces_nothing(tmp_path):
    out = tmp_path / "set"
    light = np.arange(27, dtype=np.float64).reshape(9, 3)
    with prt.OutputSet(None, out) as outs:          # created: its parent exists
        prt.light_write(None, light, 2, outs.stage("light.txt"))
        prt.light_write(None, light[:1], 0, outs.stage("l0.txt"))
        assert sorted(os.listdir(out)) != ["l0.txt", "light.txt"]  # staged under other names
    assert sorted(os.listdir(out)) == ["l0.txt", "light.txt"]
    before = (out / "light.txt").read_bytes()
    with pytest.raises(RuntimeError):
        with prt.OutputSet(None, out) as outs:
            prt.light_write(None, light * 2, 2, outs.stage("light.txt"))
            raise RuntimeError("the run fails before its commit")
    assert (out / "light.txt").read_bytes() == before
    assert sorted(os.listdir(out)) == ["l0.txt", "light.txt"]   # no temporary left


def test_output_set_names_a_folder_it_cannot_use(tmp_path):
    with pytest.raises(prt.Error) as e:
        prt.OutputSet(None, tmp_path / "a" / "b")
    assert e.value.status == prt.ERROR_IO
    assert "the output folder does not exist, nor does its parent" in e.value.message


def test_homework_bake_writes_its_files_as_one_set(tmp_path, ctx):
    out = tmp_path / "hw"
    out.mkdir()
    (out / "light.txt").write_text("old\n")
    os.mkdir(out / "transport.prtt")   # the last file cannot be moved into place
    with pytest.raises(prt.Error) as e:
        homework.bake(HOMEWORK_XML, out_dir=out, ctx=ctx, samples=16)
    assert "transport.prtt: cannot write" in e.value.message
    assert (out / "light.txt").read_text() == "old\n"     # not replaced alone
    assert sorted(os.listdir(out)) == ["light.txt", "transport.prtt"]


@pytest.mark.opencl  # about OpenCL itself: left out of the PRT_DEVICE=host run
def test_closed_form_work_needs_no_opencl_device(tmp_path):
    """With no OpenCL driver at all: unshadowed bakes, files and rotation work; a projection
    fails with PRT_ERROR_DEVICE and the package to install. A fresh interpreter, since the ICD
    loader reads OCL_ICD_VENDORS once per process."""
    script = textwrap.dedent("""
        import sys
        sys.path.insert(0, %r)
        import numpy as np, prt
        ctx = prt.Context()
        scene = prt.Scene(ctx)
        scene.load_mesh(%r)
        scene.commit()
        t = scene.bake(order=2, type="unshadowed")
        t.write(%r, ctx)
        back = prt.Transport.read(ctx, %r)
        assert np.array_equal(np.asarray(back.data), np.asarray(t.data))
        r = prt.rotation_axis_angle((0, 1, 0), 30)
        prt.sh_rotate(np.ones((9, 3)), r)
        try:
            ctx.project_file(%r)
        except prt.Error as e:
            print(e.status_name, e.message)
    """) % (os.path.join(REPO, "bindings", "python"), BUNNY, str(tmp_path / "t.prtt"), str(tmp_path / "t.prtt"),
            os.path.join(REPO, "tests", "data", "games202", "cubemap", "Indoor"))
    env = dict(os.environ, OCL_ICD_VENDORS="/nonexistent")
    r = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == ("PRT_ERROR_DEVICE no OpenCL device found: no OpenCL driver (ICD) is registered "
                                "in /nonexistent (install pocl-opencl-icd for the CPU) (or set PRT_DEVICE=host to compute on the host)")
