"""Scene.bake(denoise=) (issue 25 section 1; docs/accuracy.md section 7): "auto" passes through to
prt_bake_desc.denoise, the stats carry both estimates, and the options it does not apply to are
ValueErrors (the C library's checks are tests/test_denoise.cpp's)."""
import numpy as np
import pytest

import prt

from conftest import BUNNY


@pytest.fixture(scope="module")
def scene():
    ctx = prt.Context()
    s = prt.Scene(ctx)
    s.load_mesh(BUNNY)
    s.commit()
    return s


def test_denoise_auto_filters_and_reports_both_estimates(scene):
    raw = scene.bake(type="shadowed", samples=64, seed=3)
    f = scene.bake(type="shadowed", samples=64, seed=3, denoise="auto")
    assert raw.stats["estimated_error_raw"] == raw.stats["estimated_error"]
    assert f.stats["rays"] == raw.stats["rays"]
    assert f.stats["estimated_error_raw"] == pytest.approx(raw.stats["estimated_error"], rel=1e-6)
    assert f.stats["estimated_error"] < f.stats["estimated_error_raw"]
    assert not np.array_equal(f.data, raw.data)
    assert f.std_error is not None


def test_denoise_off_is_the_default(scene):
    a = scene.bake(type="shadowed", samples=32, seed=5)
    b = scene.bake(type="shadowed", samples=32, seed=5, denoise="off")
    assert a.data.tobytes() == b.data.tobytes()


def test_denoise_with_a_target_stops_on_the_filtered_estimate(scene):
    t = scene.bake(type="shadowed", target_error=0.02, denoise="auto")
    assert t.stats["estimated_error"] <= 0.02
    assert t.stats["estimated_error_raw"] >= t.stats["estimated_error"]


def test_denoise_refusals(scene):
    with pytest.raises(ValueError, match="denoise"):
        scene.bake(type="interreflected", bounces=1, samples=16, denoise="auto")
    with pytest.raises(ValueError, match="denoise"):
        scene.bake(type="unshadowed", denoise="auto")
    with pytest.raises(ValueError, match="denoise must be one of"):
        scene.bake(type="shadowed", samples=16, denoise="on")
    with pytest.raises(prt.Error, match="independent replicates"):
        scene.bake(type="shadowed", samples=16, sampler="stratified", denoise="auto")


def test_homework_bake_denoise_and_its_report(tmp_path):
    import json
    from prt._homework_api import homework_bake
    from conftest import STUDIO
    ctx = prt.Context()
    homework_bake(ctx, mesh=BUNNY, env=STUDIO, output_dir=tmp_path, samples=64, denoise="auto",
                  report=tmp_path / "r.json")
    r = json.load(open(tmp_path / "r.json"))
    assert r["denoise"] == "auto"
    assert 0 < r["estimated_error"] < r["estimated_error_raw"]
    homework_bake(ctx, mesh=BUNNY, env=STUDIO, output_dir=tmp_path, samples=64, report=tmp_path / "off.json")
    off = json.load(open(tmp_path / "off.json"))
    assert off["denoise"] == "off"
    assert off["estimated_error"] == off["estimated_error_raw"]


def test_distributed_refuses_denoise():
    from prt import distributed
    with pytest.raises(ValueError, match="denoise 'auto' is not supported by prt.distributed"):
        distributed.bake_on(None, [BUNNY], distributed.bake_fields(samples=16, denoise="auto"), vertex_count=10)


def test_bake_texels_passes_denoise_through():
    ctx = prt.Context()
    s = prt.Scene(ctx)
    n = 17
    u, v = np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n))
    p = np.stack([u.ravel() * 2 - 1, v.ravel() * 2 - 1, np.zeros(n * n)], 1).astype(np.float32)
    at = lambda i, j: j * n + i  # noqa: E731
    tris = np.array([t for j in range(n - 1) for i in range(n - 1)
                     for t in ((at(i, j), at(i + 1, j), at(i + 1, j + 1)), (at(i, j), at(i + 1, j + 1), at(i, j + 1)))],
                    np.uint32)
    s.add_mesh(p, tris, normals=np.tile(np.float32([0, 0, 1]), (n * n, 1)),
               uv=np.stack([u.ravel(), v.ravel()], 1).astype(np.float32))
    # an occluder: a small tilted triangle above the floor
    s.add_mesh(np.float32([[-0.2, -0.2, 0.3], [0.2, -0.2, 0.3], [0.0, 0.2, 0.1]]), np.uint32([[0, 1, 2]]))
    s.commit()
    raw = s.bake_texels(24, 24, samples=64, seed=2)
    f = s.bake_texels(24, 24, samples=64, seed=2, denoise="auto")
    assert f.stats["estimated_error"] < f.stats["estimated_error_raw"]
    assert f.stats["estimated_error_raw"] == pytest.approx(raw.stats["estimated_error"], rel=1e-6)
