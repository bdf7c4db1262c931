"""Band windows, the ringing warning and band energies from Python (docs/lighting.md), and
`prt light --order auto --report` read back with json.load."""
import json
import math
import os
import warnings

import numpy as np
import pytest

import prt
from conftest import STUDIO, TEST_DATA

SUN_DIR = np.array([0.48, 0.6, 0.64])  # unit


def latlong_dirs(h):
    """Pixel-centre directions (conventions 2.2) of a 2h x h lat-long image, (h, 2h, 3)."""
    w = 2 * h
    phi = 2 * math.pi * ((np.arange(w) + 0.5) / w - 0.5)
    elev = math.pi * (0.5 - (np.arange(h) + 0.5) / h)
    ce = np.cos(elev)[:, None]
    return np.stack([ce * np.cos(phi)[None, :], np.broadcast_to(np.sin(elev)[:, None], (h, w)),
                     ce * np.sin(phi)[None, :]], axis=-1)


def sun_image(h=128, radius=0.06, sun=2000.0, sky=0.0):
    inside = latlong_dirs(h) @ SUN_DIR > math.cos(radius)
    v = np.where(inside, sun, sky)[..., None] * np.array([1.0, 0.8, 0.5])
    return v.astype(np.float32)


def ringing(caught):
    return [str(w.message) for w in caught if str(w.message).startswith("ringing: ")]


@pytest.mark.parametrize("order", [4, 8, 16])
def test_sun_rings_and_warns_without_a_window_and_nonneg_removes_it(ctx, order):
    img = sun_image()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        raw = ctx.project_latlong(img, order=order)
    msgs = ringing(caught)
    assert len(msgs) == 1 and "window nonneg removes it" in msgs[0]
    lo, hi = prt.light_range(raw)
    assert (lo / hi).min() < -0.01  # Gibbs lobes of several percent of the peak
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        nn = ctx.project_latlong(img, order=order, window="nonneg")
    assert ringing(caught) == []
    lo, hi = prt.light_range(nn)
    assert (lo / hi).min() >= -1e-6  # prt.h's tolerance on the check grid
    # The same window from the raw light, and its weakest-ness: 2% less smoothing rings.
    out, w, t = ctx.light_window(raw, "nonneg")
    assert np.array_equal(out, nn)
    l = np.arange(order + 1)
    np.testing.assert_allclose(w, np.exp(-t * l * (l + 1)), rtol=1e-14)
    band = np.repeat(l, 2 * l + 1)  # band of each coefficient
    weaker = raw * np.exp(-0.98 * t * band * (band + 1))[:, None]
    lo, hi = prt.light_range(weaker)
    assert (lo / hi).min() < -1e-6
    assert np.array_equal(nn[0], raw[0])  # L00 is never changed


@pytest.mark.filterwarnings("ignore:ringing")  # the raw sun rings; that is the point
@pytest.mark.parametrize("window", ["hann", "lanczos"])
def test_hann_and_lanczos_are_their_formulas(ctx, window):
    order, width = 8, 5.0
    raw = ctx.project_latlong(sun_image(64, 0.1, 500.0, 1.0), order=order)
    out, w, param = ctx.light_window(raw, window, width)
    assert param == width
    l = np.arange(order + 1)
    x = math.pi * l / (width + 1)
    expect = 0.5 * (1 + np.cos(x)) if window == "hann" else np.where(l == 0, 1.0, np.sin(x) / np.where(l == 0, 1, x))
    expect[l > width] = 0.0
    np.testing.assert_allclose(w, expect, atol=1e-15)
    assert np.array_equal(ctx.project_latlong(sun_image(64, 0.1, 500.0, 1.0), order=order, window=window,
                                              window_width=width), out)
    with pytest.raises(ValueError, match="window must be one of"):
        ctx.project_latlong(sun_image(8), order=2, window="gauss")
    with pytest.raises(prt.Error, match="window_width is 3"):
        ctx.project_latlong(sun_image(8), order=2, window="none", window_width=3)


@pytest.mark.filterwarnings("ignore:ringing")
def test_band_energies(ctx):
    const = ctx.project_latlong(np.full((64, 128, 3), 2.0, np.float32), order=5)
    e, irr = prt.light_bands(const)
    np.testing.assert_allclose(e[0], 4 * math.pi * 4.0, rtol=1e-5)  # L00 = 2 sqrt(4 pi)
    assert (e[1:] < 1e-6 * e[0]).all()  # quadrature error only (see tests/test_window.cpp)
    e, irr = prt.light_bands(ctx.project_latlong(sun_image(64, 0.1, 500.0, 1.0), order=7))
    assert (e[3::2] > 0).all() and (irr[3::2] == 0).all()  # A_l = 0 for odd l >= 3


def test_cli_order_auto_report(cli, tmp_path):
    # 1 + z: order 1 exactly, up to 5.1e-4 of quadrature and RGBE error at 128 rows (tests/test_window.cpp).
    h = 128
    z = latlong_dirs(h)[..., 2]
    img = np.repeat((1 + z)[..., None], 3, axis=2).astype(np.float32)
    # A flat RGBE .hdr (as tests/python/test_parity.py writes them): mantissas of the largest channel.
    top = img.max(axis=2)
    m, ex = np.frexp(top)
    rgbe = np.zeros((h, 2 * h, 4), np.uint8)
    rgbe[..., :3] = np.floor(img * (m * 256.0 / np.where(top > 0, top, 1))[..., None]).astype(np.uint8)
    rgbe[..., 3] = np.where(top > 0, ex + 128, 0)
    env = tmp_path / "linear.hdr"
    with open(env, "wb") as f:
        f.write(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y %d +X %d\n" % (h, 2 * h))
        f.write(rgbe.tobytes())
    report = tmp_path / "r.json"
    r = cli("light", env, "--order", "auto", "--target-error", "1e-3", "--report", report, "-o", tmp_path / "l.txt")
    assert "prt: light order 1 (auto)" in r.stderr
    with open(report) as f:
        rep = json.load(f)
    assert rep["order"] == 1 and rep["window"] == "none" and rep["max_order"] == 16
    assert 0 < rep["truncation_error"] <= 1e-3 and rep["target_error"] == 1e-3
    assert rep["window_weights"] == [1, 1]
    r = cli("light", env, "--order", "8", "--window", "nonneg", "--report", report, "-o", tmp_path / "l.txt")
    with open(report) as f:
        rep = json.load(f)
    assert rep["window"] == "nonneg" and rep["order"] == 8 and len(rep["window_weights"]) == 9
    assert min(rep["min_over_max"]) >= -1e-6


def test_homework_bake_chooses_its_order_and_windows_its_light(tmp_path, ctx):
    """order="auto" with target_error: the order chosen and its truncation error come back, the
    light is the projection at that order with the window (docs/lighting.md section 4)."""
    studio = STUDIO
    cornell = os.path.join(TEST_DATA, "meshes", "cornell_box.obj")
    r = prt._homework_api.homework_bake(ctx, order="auto", mesh=cornell, env=studio, output_dir=tmp_path / "a",
                               type="unshadowed", target_error=0.05, window="nonneg")
    order = r["order"]
    assert 0 <= order <= 16
    assert r["light"].shape == ((order + 1) ** 2, 3)
    assert r["truncation_error"] <= 0.05
    assert r["truncation_vertices"] == 76  # every vertex of a mesh of <= 256
    assert r["window_parameter"] > 0  # nonneg's t: studio.exr's sun rings at every order
    expected = ctx.project_file(studio, order=order, window="nonneg")
    np.testing.assert_array_equal(r["light"], expected)
    assert not [w for w in r["warnings"] if w.startswith("ringing: ")]  # the window removed it
    # A fixed order without max_order measures nothing; with window "none" it warns of ringing.
    r = prt._homework_api.homework_bake(ctx, order=4, mesh=cornell, env=studio, output_dir=tmp_path / "b",
                               type="unshadowed")
    assert r["order"] == 4 and r["truncation_error"] is None and r["truncation_vertices"] == 0
    assert [w for w in r["warnings"] if w.startswith("ringing: ") and "window nonneg removes it" in w]
    r = prt._homework_api.homework_bake(ctx, order=4, mesh=cornell, env=studio, output_dir=tmp_path / "c",
                               type="unshadowed", max_order=8)
    assert 0 < r["truncation_error"] < 1
    with pytest.raises(ValueError, match="auto"):
        prt._homework_api.homework_bake(ctx, order="six", mesh=cornell, env=studio, output_dir=tmp_path / "d")
    with pytest.raises(prt.Error, match="order='auto' needs target_error"):
        prt._homework_api.homework_bake(ctx, order="auto", mesh=cornell, env=studio, output_dir=tmp_path / "d")
