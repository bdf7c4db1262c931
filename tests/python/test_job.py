"""The homework's job from Python (prt._job): the library's option table is prt bake's and
prt.homework_bake's, refusals are typed and named by keyword, and warnings come as categories by
their kind (prt_context_warning_kind), never read from their text."""
import os
import subprocess
import warnings

import numpy as np
import pytest

import prt
from prt import _homework_api, _job
from conftest import STUDIO, TEST_DATA

CORNELL = os.path.join(TEST_DATA, "meshes", "cornell_box.obj")


def test_the_option_table_is_prt_bakes():
    names = [o["name"] for o in _job.options()]
    assert len(names) == len(set(names)) >= 28
    cli = os.environ.get("PRT_CLI")
    if not cli:
        pytest.skip("PRT_CLI is not set (CTest sets it)")
    help_text = subprocess.run([cli, "bake", "--help"], capture_output=True, text=True, check=True).stdout
    for o in _job.options():
        if not o["positional"]:
            assert "--" + o["name"].replace("_", "-") in help_text  # the CLI's flags are the table


def test_a_refused_value_is_a_value_error_naming_its_keyword(tmp_path):
    ctx = prt.Context()
    with pytest.raises(ValueError, match=r"^PRT_ERROR_INVALID_ARGUMENT: target_error: '0.0' is not a number > 0") as e:
        _homework_api.homework_bake(ctx, mesh=CORNELL, env=STUDIO, target_error=0.0, output_dir=tmp_path / "o")
    assert isinstance(e.value, prt.Error) and e.value.rejected == "target_error"
    with pytest.raises(_homework_api.HomeworkBakeError) as e:  # a setting the type would not use
        _homework_api.homework_bake(ctx, mesh=CORNELL, env=STUDIO, bounces=2, output_dir=tmp_path / "o")
    assert e.value.rejected == "bounces" and e.value.stage == "settings"
    assert "bounces applies to type='interreflected' only" in e.value.message
    assert not (tmp_path / "o").exists()  # refused before any work


@pytest.mark.opencl
def test_the_job_gives_the_summary_prt_bake_prints(tmp_path):
    ctx = prt.Context()
    r = _homework_api.homework_bake(ctx, mesh=CORNELL, env=STUDIO, samples=32, seed=3, output_dir=tmp_path,
                                    report=tmp_path / "report.json")
    assert r["summary"].startswith("prt: shadowed order 2: estimated error ")
    assert r["written"] == "prt: wrote %s/light.txt, %s/transport.txt, %s/transport.prtt, %s" % (
        tmp_path, tmp_path, tmp_path, tmp_path / "report.json")
    assert (tmp_path / "report.json").read_text().startswith("{\n  \"prt_version\": ")


def test_warnings_are_categories_by_kind():
    ctx = prt.Context()
    img = np.zeros((8, 8, 3), np.float32)  # not 2:1, and one bright pixel: it rings
    img[3, 3] = 1000.0
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        ctx.project_latlong(img, order=4)
    categories = {w.category for w in caught}
    assert prt.ImageWarning in categories and prt.RingingWarning in categories
    assert all(issubclass(c, prt.Warning) and issubclass(c, UserWarning) for c in categories)


def test_transport_from_array_and_output_write(tmp_path):
    data = np.arange(4 * 1 * 9, dtype=np.float32).reshape(4, 1, 9)
    t = prt.Transport.from_array(data)
    assert np.array_equal(t.data, data) and t.order == 2
    with pytest.raises(ValueError, match="coefficients is not"):
        prt.Transport.from_array(np.zeros((4, 1, 8), np.float32))
    path = tmp_path / "a.bin"
    prt.output_write(None, path, b"bytes\n")
    assert path.read_bytes() == b"bytes\n"
    with pytest.raises(prt.Error, match="/dev/full"):
        prt.output_write(None, "/dev/full", b"x" * (3 << 20))
