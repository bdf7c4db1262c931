"""The accuracy feature's outputs: Transport.stats and .std_error, the .prtt error map through
Transport.write(error_map=True), Scene.bake(target_error=, min_samples=) and the new samplers,
and `prt bake --report` parsed back with json.load (docs/formats.md, "Bake report")."""
import json
import math
import os
import struct
import subprocess

import numpy as np
import pytest

import prt

from conftest import BUNNY, STUDIO, TEST_DATA


def prtt_with_map(path, data, std_error, order=1, channels=1, units=0, type_=1):
    """A version 2 .prtt written by hand (docs/formats.md): flags bit 0, the map after the data."""
    data = np.asarray(data, "<f4").ravel()
    se = np.asarray(std_error, "<f4").ravel()
    vertices = data.size // (channels * (order + 1) ** 2)
    head = b"PRTT" + struct.pack("<IIIQIIfffI", 2, order, channels, vertices, units, type_, 1, 1, 1, 1)
    with open(path, "wb") as f:
        f.write(head + data.tobytes() + se.tobytes())


def test_std_error_and_stats_of_a_file_with_an_error_map(tmp_path):
    data = np.linspace(-1, 2, 3 * 4).reshape(3, 1, 4)
    se = np.array([0.01, 0.02, 0.0, 0.04] * 3).reshape(3, 1, 4)
    prtt_with_map(tmp_path / "m.prtt", data, se)
    t = prt.Transport.read(None, tmp_path / "m.prtt")
    assert t.std_error is not None
    assert t.std_error.shape == t.data.shape == (3, 1, 4)
    assert t.std_error.dtype == np.float32
    assert not t.std_error.flags.writeable
    np.testing.assert_array_equal(t.std_error, se.astype(np.float32))
    s = t.stats
    assert s["type"] == "shadowed"
    assert (s["order"], s["vertices"], s["rays"], s["bake_seconds"]) == (1, 3, 0, 0.0)
    assert s["target_error"] is None
    want = math.sqrt(float(np.sum(se.astype(np.float32).astype(np.float64) ** 2))) / math.sqrt(
        float(np.sum(data.astype(np.float32).astype(np.float64) ** 2)))
    assert s["estimated_error"] == pytest.approx(want, rel=1e-12)
    assert set(s) == {"type", "order", "vertices", "exact_vertices", "rays", "samples_min", "samples_max",
                      "samples_mean", "estimated_error", "target_error", "bounces", "passes", "bake_seconds",
                      "bounce_tail", "direct_rays", "bounce_rays", "direct_error", "bounce_error", "direct_seconds",
                      "bounce_seconds", "texels_moved", "texels_invalid", "seams", "seam_jump_before",
                      "seam_jump_after", "estimated_error_raw"}
    assert (s["texels_moved"], s["texels_invalid"], s["seams"]) == (0, 0, 0)  # a per-vertex transport
    assert s["estimated_error_raw"] is None  # not in a file

    # Written back with the map: the same bytes; without: no map, and the estimate unknown.
    t.write(tmp_path / "again.prtt", error_map=True)
    assert (tmp_path / "again.prtt").read_bytes() == (tmp_path / "m.prtt").read_bytes()
    t.write(tmp_path / "plain.prtt")
    plain = prt.Transport.read(None, tmp_path / "plain.prtt")
    assert plain.std_error is None
    assert plain.stats["estimated_error"] is None
    np.testing.assert_array_equal(plain.data, t.data)
    with pytest.raises(prt.Error) as e:
        plain.write(tmp_path / "none.prtt", error_map=True)
    assert e.value.status == prt.ERROR_INVALID_ARGUMENT
    assert "no std_error" in e.value.message
    assert not (tmp_path / "none.prtt").exists()


def test_a_malformed_error_map_is_refused_naming_the_field(tmp_path):
    prtt_with_map(tmp_path / "neg.prtt", np.ones(4), [0.1, -0.2, 0.0, 0.0])
    with pytest.raises(prt.Error) as e:
        prt.Transport.read(None, tmp_path / "neg.prtt")
    assert e.value.status == prt.ERROR_BAD_INPUT
    assert str(tmp_path / "neg.prtt") in e.value.message
    assert "error map (std_error) vertex 0 channel 0 coefficient 1 is negative" in e.value.message


def test_bake_stats_and_the_new_options(bunny):
    t = bunny.bake(order=2, type="shadowed", samples=16)
    s = t.stats
    assert isinstance(s["type"], str)
    assert isinstance(s["rays"], int) and isinstance(s["samples_mean"], float)
    # Options the type does not use are refused before the library is called.
    with pytest.raises(ValueError, match="target_error applies to types 'shadowed' and 'interreflected' only"):
        bunny.bake(type="unshadowed", target_error=0.01)
    with pytest.raises(ValueError, match="min_samples applies with target_error only"):
        bunny.bake(type="shadowed", min_samples=8)
    for bad in (0, -1, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="target_error must be a finite number > 0"):
            bunny.bake(type="shadowed", target_error=bad)
    with pytest.raises(ValueError, match=r"min_samples must be in \[1, 67108864\]"):
        bunny.bake(type="shadowed", target_error=0.1, min_samples=0)
    assert prt._ffi._ENUMS["sampler"]["hemisphere"] == prt.lib.PRT_SAMPLER_HEMISPHERE == 4
    assert prt._ffi._ENUMS["sampler"]["cosine"] == prt.lib.PRT_SAMPLER_COSINE == 5


def test_bake_passes_target_error_and_the_samplers_to_the_library(bunny):
    """What the library does with them is its own (lib/bake); what arrives is what was asked:
    the target comes back in the stats, the bake's errors as std_error."""
    t = bunny.bake(order=1, type="shadowed", samples=256, target_error=0.2, min_samples=16)
    s = t.stats
    assert s["target_error"] == 0.2
    assert s["type"] == "shadowed" and s["vertices"] == bunny.vertex_count
    assert t.std_error is not None and t.std_error.shape == t.data.shape
    assert 0 <= s["estimated_error"] <= 0.2
    want = math.sqrt(float(np.sum(t.std_error.astype(np.float64) ** 2))) / math.sqrt(
        float(np.sum(t.data.astype(np.float64) ** 2)))
    assert s["estimated_error"] == pytest.approx(want, rel=1e-3)
    hemi = bunny.bake(order=1, type="shadowed", samples=16, sampler="hemisphere")
    cos = bunny.bake(order=1, type="shadowed", samples=16, sampler="cosine")
    assert not np.array_equal(hemi.data, cos.data)


def run_cli(cli_path, *args):
    return subprocess.run([cli_path] + [os.fsencode(a) if isinstance(a, bytes) else str(a) for a in args],
                          capture_output=True)


@pytest.fixture(scope="module")
def cli_path():
    path = os.environ.get("PRT_CLI") or os.path.join(os.path.dirname(os.path.dirname(prt.library_path)), "bin", "prt")
    assert os.access(path, os.X_OK), "set PRT_CLI to the command-line tool (%s is not there)" % path
    return path


def strict_json(path):
    """json.load that refuses NaN and Infinity (not JSON) and duplicate keys."""
    def no_constant(name):
        raise ValueError("%s is not JSON" % name)

    def unique(pairs):
        keys = [k for k, _ in pairs]
        assert len(keys) == len(set(keys)), "duplicate keys in %s" % keys
        return dict(pairs)

    with open(path, "rb") as f:
        return json.loads(f.read().decode("utf-8"), parse_constant=no_constant, object_pairs_hook=unique)


NUMBER = (int, float)


def test_prt_bake_report_parses_with_every_field(tmp_path, cli_path):
    out = tmp_path / "out"
    r = run_cli(cli_path, "bake", "--mesh", BUNNY, "--env", STUDIO, "--samples", "16", "--seed", "3", "-o", out,
                "--report", out / "report.json")
    assert r.returncode == 0, r.stderr
    rep = strict_json(out / "report.json")
    types = {"type": str, "order": int, "vertices": int, "exact_vertices": int, "rays": int, "samples_min": int,
             "samples_mean": NUMBER, "samples_max": int, "bounces": int, "passes": int, "bake_seconds": NUMBER,
             "seconds": NUMBER, "sampler": str, "estimator": str, "seed": int, "mesh": str, "env": str,
             "output_dir": str, "error_map": bool, "files": list, "prt_version": str}
    for key, kind in types.items():
        assert key in rep, key
        assert isinstance(rep[key], kind), (key, rep[key])
        assert not isinstance(rep[key], bool) or kind is bool, key
    assert rep["type"] == "shadowed" and rep["order"] == 2 and rep["vertices"] == 2501
    assert rep["target_error"] is None          # no --target-error
    assert rep["scene"] is None and rep["mesh"] == BUNNY and rep["env"] == STUDIO
    assert rep["seed"] == 3 and rep["samples"] == 16 and rep["sampler"] == "default"
    assert rep["estimated_error"] is None or isinstance(rep["estimated_error"], float)
    assert rep["files"] == ["light.txt", "transport.txt", "transport.prtt"]
    assert rep["prt_version"] == prt.VERSION
    # The whole command's time includes the bake's.
    assert 0 < rep["bake_seconds"] <= rep["seconds"] < 600
    # What the report says matches the transport written with it.
    t = prt.Transport.read(None, out / "transport.prtt")
    assert t.vertex_count == rep["vertices"]
    # The summary line on stderr, one line.
    err = r.stderr.decode()
    lines = [l for l in err.splitlines() if l.startswith("prt: shadowed order 2: estimated error ")]
    assert len(lines) == 1, err


def test_prt_bake_report_with_a_target_and_odd_paths(tmp_path, cli_path):
    # A mesh path with a quote, a backslash, a tab and a byte that is not UTF-8: the report stays
    # valid JSON, the byte as U+FFFD.
    odd = os.path.join(os.fsencode(str(tmp_path)), b'we"ird\\ \t\xff')
    os.mkdir(odd)
    mesh = os.path.join(odd, b"bunny.obj")
    with open(BUNNY, "rb") as src, open(mesh, "wb") as dst:
        dst.write(src.read())
    out = tmp_path / "out"
    r = run_cli(cli_path, "bake", "--mesh", mesh, "--env", STUDIO, "--samples", "32", "--target-error", "0.05",
                "--min-samples", "8", "-o", out, "--report", tmp_path / "elsewhere.json")
    assert r.returncode == 0, r.stderr
    rep = strict_json(tmp_path / "elsewhere.json")
    assert rep["mesh"] == mesh.decode("utf-8", "replace")
    assert "\ufffd" in rep["mesh"] and '"' in rep["mesh"] and "\\" in rep["mesh"] and "\t" in rep["mesh"]
    assert rep["target_error"] == 0.05
    assert rep["min_samples"] == 8
    assert "(target 0.05)" in r.stderr.decode()


def test_prt_bake_target_error_with_unshadowed_is_refused(tmp_path, cli_path):
    r = run_cli(cli_path, "bake", "--mesh", BUNNY, "--env", STUDIO, "--type", "unshadowed", "--target-error", "0.01",
                "-o", tmp_path, "--report", tmp_path / "r.json")
    assert r.returncode == 1
    assert r.stderr.decode().startswith("prt: error: --target-error does not apply to unshadowed transport")
    assert os.listdir(tmp_path) == []


def test_homework_bake_takes_target_error_min_samples_and_error_map(tmp_path, ctx):
    from conftest import HOMEWORK_XML
    from prt import homework
    r = prt._homework_api.homework_bake(ctx, order=1, mesh=BUNNY, env=STUDIO, output_dir=tmp_path / "a", samples=16,
                               target_error=0.2, min_samples=8)
    assert r["error_map"] is False
    assert set(r["stats"]) >= {"type", "estimated_error", "rays", "samples_mean"}
    assert r["files"] == ["light.txt", "transport.txt", "transport.prtt"]
    # Refused where the type has no error to target, naming the setting; nothing written.
    with pytest.raises(prt._homework_api.HomeworkBakeError) as e:
        prt._homework_api.homework_bake(ctx, mesh=BUNNY, env=STUDIO, output_dir=tmp_path / "b", type="unshadowed",
                               target_error=0.1)
    assert e.value.rejected == "target_error" and e.value.stage == "settings"
    with pytest.raises(prt._homework_api.HomeworkBakeError) as e:
        prt._homework_api.homework_bake(ctx, mesh=BUNNY, env=STUDIO, output_dir=tmp_path / "b", min_samples=4)
    assert e.value.rejected == "min_samples"
    assert not (tmp_path / "b").exists()
    with pytest.raises(ValueError, match="target_error does not apply to unshadowed transport"):
        homework.bake(HOMEWORK_XML, out_dir=tmp_path / "c", ctx=ctx, type="unshadowed", target_error=0.1)
    # error_map: the file holds the radiance transport's errors.
    r = prt._homework_api.homework_bake(ctx, order=1, mesh=BUNNY, env=STUDIO, output_dir=tmp_path / "d", samples=16,
                               error_map=True)
    assert r["error_map"] is True
    back = prt.Transport.read(ctx, tmp_path / "d" / "transport.prtt")
    np.testing.assert_array_equal(back.std_error, r["radiance"].std_error)


def test_bounces_auto_needs_a_target_and_reports_its_tail(ctx):
    scene = prt.Scene(ctx)
    scene.load_mesh(os.path.join(TEST_DATA, "meshes", "cornell_box.obj"))
    scene.commit()
    t = scene.bake(type="interreflected", bounces="auto", target_error=3e-2, albedo=0.7, order=2)
    assert t.stats["bounces"] >= 2
    assert t.stats["bounce_tail"] is not None and 0 <= t.stats["bounce_tail"] <= 3e-2
    with pytest.raises(prt.Error, match="bounces='auto' needs type interreflected and a target_error") as e:
        scene.bake(type="interreflected", bounces="auto")  # in the Python spelling (issue 27)
    assert "prt_bake_desc.bounces PRT_BOUNCES_AUTO" in e.value.c_message
    with pytest.raises(ValueError, match="auto"):
        scene.bake(type="interreflected", bounces="many")
    assert scene.bake(type="shadowed", samples=64).stats["bounce_tail"] is None
