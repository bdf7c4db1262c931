"""prt.homework: reachable as an attribute of prt, and its output folder checked before the bake."""
import os
import subprocess
import sys

import numpy as np
import pytest

from prt import homework

from conftest import HOMEWORK_XML, REPO


def test_import_prt_is_enough_for_prt_homework():
    # A fresh interpreter: in this one another test may already have imported prt.homework.
    code = "import prt; print(prt.homework.bake.__name__, prt.homework.read_light.__name__)"
    env = dict(os.environ, PYTHONPATH=os.path.join(REPO, "bindings", "python"))
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["bake", "read_light"]


CALLS = []  # the progress fractions of the last bake_in: empty when no bake started


def bake_in(ctx, out_dir, **kw):
    CALLS.clear()
    return homework.bake(HOMEWORK_XML, out_dir=out_dir, ctx=ctx, progress=CALLS.append, **kw)


def test_a_missing_output_folder_without_parent_fails_before_the_bake(ctx, tmp_path):
    missing = tmp_path / "no" / "such"
    with pytest.raises(FileNotFoundError, match="output folder") as e:
        bake_in(ctx, missing)
    assert str(missing) in str(e.value)
    assert CALLS == [] and not missing.parent.exists()


def test_a_file_as_output_folder_fails_before_the_bake(ctx, tmp_path):
    (tmp_path / "file").write_text("x")
    with pytest.raises(NotADirectoryError, match="file"):
        bake_in(ctx, tmp_path / "file")
    assert CALLS == []


def test_an_output_folder_without_write_access_fails_before_the_bake(ctx):
    # /proc refuses new files even to root (whom chmod would not stop).
    if not os.path.isdir("/proc/self"):
        pytest.skip("needs Linux /proc")
    with pytest.raises(OSError, match="cannot create files in the output folder") as e:
        bake_in(ctx, "/proc")
    assert "/proc" in str(e.value) and CALLS == []


def test_a_missing_output_folder_with_a_parent_is_created(ctx, tmp_path):
    result = bake_in(ctx, tmp_path / "new")
    assert CALLS and sorted(os.listdir(tmp_path / "new")) == ["light.txt", "transport.prtt", "transport.txt"]
    assert result.files["light"] == os.path.join(str(tmp_path / "new"), "light.txt")


def test_homework_options_follow_the_type(ctx, tmp_path):
    # The xml's bounce and sample count go to the bake only where the type reads them, so
    # every type bakes from the same xml; an option given here that the type ignores is an error.
    for type in ("unshadowed", "shadowed", "interreflected"):
        r = homework.bake(HOMEWORK_XML, out_dir=tmp_path, ctx=ctx, type=type, order=1)
        assert r.transport.vertex_count == r.scene.vertex_count
    with pytest.raises(ValueError, match="bounces"):
        homework.bake(HOMEWORK_XML, out_dir=tmp_path, ctx=ctx, type="shadowed", bounces=2)
    a = homework.bake(HOMEWORK_XML, out_dir=tmp_path, ctx=ctx, type="interreflection", bounces=1, order=1)
    b = homework.bake(HOMEWORK_XML, out_dir=tmp_path, ctx=ctx, type="interreflected", bounces=1, order=1)
    assert np.array_equal(a.transport.data, b.transport.data)
