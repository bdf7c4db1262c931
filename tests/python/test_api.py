"""The binding's own contract: errors carry the library's status, numpy crosses without copies,
lifetimes are safe in any order, progress callbacks cancel and propagate, bakes release the GIL."""
import gc
import os
import signal
import threading
import time
import types

import numpy as np
import pytest

import prt
from prt import _ffi, _mesh

from conftest import BUNNY, HOMEWORK_XML, STUDIO, TEST_DATA

HOMEWORK_MESH = os.path.join(TEST_DATA, "games202", "mary.obj")


def quad():
    """Two triangles of a unit square in z = 0, facing +z."""
    positions = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], np.float32)
    return positions, np.array([[0, 1, 2], [0, 2, 3]], np.uint32)


def status_of(excinfo):
    return excinfo.value.status_name


# --- errors -------------------------------------------------------------------------------------

def test_error_carries_status_name_and_message(ctx):
    with pytest.raises(prt.Error) as e:
        ctx.project_file("/no/such/env.exr")
    assert e.value.status == prt.ERROR_IO == prt.lib.PRT_ERROR_IO
    assert e.value.status_name == "PRT_ERROR_IO"
    assert "/no/such/env.exr" in e.value.message
    assert str(e.value).startswith("PRT_ERROR_IO: ")


@pytest.mark.parametrize("call", [
    lambda ctx, scene: ctx.project_file("/no/such/folder"),
    lambda ctx, scene: prt.Scene(ctx).load_mesh("/no/such/mesh.obj"),
    lambda ctx, scene: prt.Transport.read(ctx, "/no/such/t.prtt"),
    lambda ctx, scene: prt.Transport.read(None, "/no/such/t.prtt"),
    lambda ctx, scene: prt.read_homework_scene(ctx, "/no/such/prt.xml"),
    lambda ctx, scene: prt.light_read(ctx, "/no/such/light.txt"),
    lambda ctx, scene: prt.light_write(ctx, np.zeros((9, 3)), 2, "/no/such/dir/light.txt"),
    lambda ctx, scene: scene.bake(order=0, samples=4).write("/no/such/dir/t.prtt", ctx),
], ids=["env", "mesh", "prtt", "prtt-no-context", "xml", "light-read", "light", "write"])
def test_missing_files_are_io_errors(ctx, bunny, call):
    with pytest.raises(prt.Error) as e:
        call(ctx, bunny)
    assert status_of(e) == "PRT_ERROR_IO"


def test_bad_orders_are_invalid_arguments(ctx, bunny):
    for call in (lambda: bunny.bake(order=65), lambda: bunny.bake(order=-1),
                 lambda: ctx.project_file(STUDIO, order=65), lambda: prt.light_format(np.zeros((1, 3)), 65)):
        with pytest.raises(prt.Error) as e:
            call()
        assert status_of(e) == "PRT_ERROR_INVALID_ARGUMENT"
        assert "65" in e.value.message or "-1" in e.value.message


def test_unknown_enum_strings_are_value_errors_naming_the_choices(bunny, ctx):
    with pytest.raises(ValueError, match="sampler must be one of 'default', 'random', 'stratified', 'fibonacci'"):
        bunny.bake(sampler="sobol")
    with pytest.raises(ValueError, match="type must be one of"):
        bunny.bake(type="glossy")
    with pytest.raises(ValueError, match="'srgb'"):
        ctx.project_file(STUDIO, ldr="gamma")
    with pytest.raises(ValueError, match="layout"):
        ctx.project_file(STUDIO, layout=1)


def test_baking_an_uncommitted_scene_fails(ctx):
    scene = prt.Scene(ctx)
    scene.add_mesh(*quad())
    with pytest.raises(prt.Error) as e:
        scene.bake()
    assert status_of(e) == "PRT_ERROR_INVALID_ARGUMENT" and "commit" in e.value.message


def test_nan_positions_and_bad_indices_are_rejected_by_the_library(ctx):
    positions, indices = quad()
    positions[2, 1] = np.nan
    with pytest.raises(prt.Error) as e:
        prt.Scene(ctx).add_mesh(positions, indices)
    assert status_of(e) == "PRT_ERROR_INVALID_ARGUMENT" and "vertex 2" in e.value.message
    positions, indices = quad()
    indices[1, 2] = 4
    with pytest.raises(prt.Error) as e:
        prt.Scene(ctx).add_mesh(positions, indices)
    assert status_of(e) == "PRT_ERROR_INVALID_ARGUMENT"


def test_shapes_are_checked_before_the_call(ctx):
    positions, indices = quad()
    scene = prt.Scene(ctx)
    with pytest.raises(ValueError, match="positions must have shape"):
        scene.add_mesh(positions[:, :2], indices)
    with pytest.raises(ValueError, match="indices must have shape"):
        scene.add_mesh(positions, indices.ravel())
    with pytest.raises(ValueError, match="normals has 3 rows"):
        scene.add_mesh(positions, indices, normals=positions[:3])
    with pytest.raises(ValueError, match=r"\[0, 2\^32\)"):
        scene.add_mesh(positions, indices.astype(np.int64) - 1)
    with pytest.raises(TypeError):
        scene.add_mesh(positions, indices.astype(np.float32))
    with pytest.raises(ValueError, match="6 faces"):
        ctx.project_cube([np.zeros((4, 4, 3), np.float32)] * 5)
    with pytest.raises(ValueError):
        ctx.project_latlong(np.zeros((4, 8, 2), np.float32))
    assert scene.vertex_count == 0  # nothing reached the scene


def test_bad_pixels_name_the_face(ctx):
    faces = [np.ones((4, 4, 3), np.float32) for _ in range(6)]
    faces[5][1, 2, 0] = np.inf
    with pytest.raises(prt.Error) as e:
        ctx.project_cube(faces)
    assert status_of(e) == "PRT_ERROR_BAD_INPUT" and "negz" in e.value.message


def test_a_corrupt_transport_file_is_bad_input(tmp_path, bunny):
    bunny.bake(order=1, samples=4).write(tmp_path / "t.prtt")
    raw = bytearray((tmp_path / "t.prtt").read_bytes())
    raw[4] = 7  # version
    (tmp_path / "bad.prtt").write_bytes(bytes(raw))
    with pytest.raises(prt.Error) as e:
        prt.Transport.read(None, tmp_path / "bad.prtt")
    assert status_of(e) == "PRT_ERROR_BAD_INPUT"


def test_homework_transport_needs_the_scene_it_was_baked_from(ctx, bunny, tmp_path):
    other = prt.Scene(ctx)
    other.add_mesh(*quad())
    other.commit()
    t = bunny.bake(order=1, samples=4, units="geometric")
    with pytest.raises(prt.Error) as e:
        t.write_homework(other, tmp_path / "transport.txt")
    assert status_of(e) == "PRT_ERROR_INVALID_ARGUMENT"


def test_unknown_device_is_a_device_error():
    with pytest.raises(prt.Error) as e:
        prt.Context(device="no device is called this")
    assert status_of(e) == "PRT_ERROR_DEVICE"


# --- progress -----------------------------------------------------------------------------------

def test_progress_reports_fractions(bunny):
    seen = []
    bunny.bake(order=1, samples=8, progress=seen.append)
    assert seen and seen[-1] == 1.0 and all(0.0 <= f <= 1.0 for f in seen) and seen == sorted(seen)


def test_progress_returning_true_cancels(bunny):
    with pytest.raises(prt.Error) as e:
        bunny.bake(order=1, samples=8, progress=lambda fraction: True)
    assert status_of(e) == "PRT_ERROR_CANCELLED" and e.value.status == prt.ERROR_CANCELLED


def test_an_exception_in_progress_cancels_and_propagates(bunny):
    class Stop(Exception):
        pass

    def progress(fraction):
        raise Stop("from the callback at %g" % fraction)

    with pytest.raises(Stop, match="from the callback"):
        bunny.bake(order=1, samples=8, progress=progress)
    assert bunny.bake(order=1, samples=8).vertex_count == bunny.vertex_count  # still usable


def test_ctrl_c_cancels_a_bake(ctx):
    # A real SIGINT while the C code runs: Python raises it in the next progress callback,
    # which cancels the bake; bake() re-raises it.
    scene = prt.Scene(ctx)
    scene.load_mesh(HOMEWORK_MESH)
    scene.commit()
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.2, os.kill, (os.getpid(), signal.SIGINT))
    try:
        start = time.perf_counter()
        timer.start()
        with pytest.raises(KeyboardInterrupt):
            scene.bake(order=2, samples=65536)  # about 30 s when not interrupted
        assert time.perf_counter() - start < 10
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    assert scene.bake(order=1, samples=4).vertex_count == scene.vertex_count


def test_progress_must_not_reenter_the_baking_context(ctx, bunny):
    with pytest.raises(RuntimeError, match="progress callback"):
        bunny.bake(order=1, samples=8, progress=lambda f: ctx.device)


# --- numpy without copies -----------------------------------------------------------------------

def test_transport_data_is_a_view_of_the_c_buffer(bunny):
    t = bunny.bake(order=2, samples=8, seed=1)
    info = _ffi._desc("prt_transport_info")
    assert prt.lib.prt_transport_get(t._ptr, info) == prt.OK
    assert t.data.ctypes.data == int(prt.ffi.cast("uintptr_t", info.data))
    assert t.data.shape == (bunny.vertex_count, 1, 9) and t.data.dtype == np.float32
    assert not t.data.flags.writeable and not t.data.flags.owndata
    with pytest.raises(ValueError):
        t.data[0, 0, 0] = 1.0


def test_views_outlive_their_transport_scene_and_context():
    ctx = prt.Context()
    scene = prt.Scene(ctx)
    scene.load_mesh(BUNNY)
    scene.commit()
    del ctx  # the scene keeps it
    gc.collect()
    t = scene.bake(order=1, samples=8, seed=3)
    positions = scene.data.positions
    data, expected = t.data, t.data.copy()
    del t, scene
    gc.collect()
    assert np.array_equal(data, expected)  # the transport's buffer lives while its view does
    assert positions.shape[1] == 3 and np.isfinite(positions).all()


def test_scene_data_views_once_committed_copies_before(ctx):
    scene = prt.Scene(ctx)
    scene.add_mesh(*quad())
    before = scene.data
    assert before.positions.flags.owndata and before.positions.flags.writeable
    scene.commit()
    after = scene.data
    assert not after.positions.flags.writeable and not after.positions.flags.owndata
    assert np.shares_memory(after.positions, scene.data.positions)
    np.testing.assert_array_equal(after.positions, quad()[0])
    np.testing.assert_array_equal(after.normals, np.tile([0, 0, 1], (4, 1)))
    assert after.triangles.dtype == np.uint32 and after.has_albedo.dtype == np.bool_


def test_scene_warnings_name_the_mesh(ctx):
    scene = prt.Scene(ctx)
    assert scene.warnings == []
    scene.load_mesh(HOMEWORK_MESH)
    assert scene.warnings == [
        HOMEWORK_MESH + ": mtllib Marry.mtl not found: no albedo",
        HOMEWORK_MESH + ": 2 degenerate triangles (zero area or a repeated index) are not traced"]
    positions = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32)
    scene.add_mesh(positions, [[0, 1, 2], [0, 0, 1]])
    assert scene.warnings[2] == ("prt_mesh_desc: 1 degenerate triangles (zero area or a repeated "
                                 "index) are not traced")
    assert len(scene.warnings) == 3


def test_matching_arrays_are_passed_without_copies():
    positions, _ = quad()
    assert _mesh._rows(positions, "p")[0] is positions
    interleaved = np.zeros((4, 6), np.float32)  # position and normal per vertex
    view = interleaved[:, :3]
    passed, stride = _mesh._rows(view, "p")
    assert passed is view and stride == 24
    for other in (positions.astype(np.float64), np.asfortranarray(positions), positions.astype(">f4")):
        converted, stride = _mesh._rows(other, "p")
        assert converted.flags.c_contiguous and converted.dtype == np.float32 and stride == 0
        assert not np.shares_memory(converted, other)
    tri = np.zeros((2, 3), np.uint32)
    assert _mesh._triangles(tri) is tri


def test_converted_and_strided_inputs_bake_the_same_bits(ctx, bunny):
    d = bunny.data
    reference = prt.Scene(ctx)
    reference.add_mesh(d.positions, d.corners, normals=d.normals)
    reference.commit()
    expected = reference.bake(order=2, samples=16, seed=9).data
    interleaved = np.concatenate([d.positions, d.normals], axis=1)  # (n, 6): strided rows
    variants = [
        (d.positions.astype(np.float64), d.corners.astype(np.int64), np.asfortranarray(d.normals)),
        (interleaved[:, :3], d.corners, interleaved[:, 3:]),
    ]
    for positions, indices, normals in variants:
        scene = prt.Scene(ctx)
        scene.add_mesh(positions, indices, normals=normals)
        scene.commit()
        assert np.array_equal(scene.bake(order=2, samples=16, seed=9).data, expected)


def test_projection_output_is_float64_rows(ctx):
    out = ctx.project_latlong(np.ones((8, 16), np.float32), order=1)
    assert out.shape == (4, 3) and out.dtype == np.float64 and out.flags.c_contiguous
    # A constant environment of 1 projects to sqrt(4 pi) on Y00 and 0 elsewhere.
    np.testing.assert_allclose(out[0], np.sqrt(4 * np.pi), rtol=1e-6)
    np.testing.assert_allclose(out[1:], 0, atol=1e-6)


# --- bakes --------------------------------------------------------------------------------------

def test_every_bake_option_reaches_the_library(ctx, bunny):
    base = dict(order=2, samples=32, seed=4)
    reference = bunny.bake(**base).data
    differs = [dict(seed=5), dict(sampler="random"), dict(sampler="stratified"), dict(sampler="fibonacci"),
               dict(sampler="hemisphere"), dict(estimator="plain"),
               dict(type="unshadowed", monte_carlo_unshadowed=True), dict(units="geometric"),
               dict(albedo=0.5), dict(ray_offset=1e-2), dict(samples=64)]
    for extra in differs:
        assert not np.array_equal(bunny.bake(**{**base, **extra}).data, reference), extra
    same = [dict(sampler="cosine"), dict(estimator="control_variate"), dict(albedo=(1, 1, 1))]
    for extra in same:
        assert np.array_equal(bunny.bake(**{**base, **extra}).data, reference), extra
    if ctx.device["has_fp64"]:
        double = bunny.bake(**base, precision="double").data
        np.testing.assert_allclose(double, reference, atol=1e-4)
    with pytest.raises(ValueError):
        bunny.bake(samples=-1)


def test_unshadowed_radiance_is_the_closed_form(ctx):
    # Unshadowed, albedo rho: T_k = rho/pi A_l Y_k(n) (conventions §3); the quad faces +z.
    scene = prt.Scene(ctx)
    scene.add_mesh(*quad())
    scene.commit()
    t = scene.bake(order=2, type="unshadowed", albedo=0.5)
    a = np.array([np.pi, 2 * np.pi / 3, 2 * np.pi / 3, 2 * np.pi / 3] + [np.pi / 4] * 5)
    expected = 0.5 / np.pi * a * prt.sh_eval(2, (0, 0, 1))
    np.testing.assert_allclose(t.data[:, 0, :], np.tile(expected, (4, 1)), atol=1e-6)


def test_apply_albedo_and_radiance(ctx, bunny):
    light = ctx.project_file(STUDIO, order=2)
    g = bunny.bake(order=2, samples=16, seed=1, units="geometric")
    assert g.units == "geometric" and g.channels == 1
    grey = g.apply_albedo(bunny)
    colour = g.apply_albedo(bunny, (1.0, 0.5, 0.25))
    assert grey.units == "radiance" and grey.channels == 1 and colour.channels == 3
    np.testing.assert_allclose(grey.data, g.data / np.pi, rtol=1e-6)
    shaded = colour.radiance(light)
    assert shaded.shape == (bunny.vertex_count, 3)
    np.testing.assert_allclose(shaded[:, 1], 0.5 * grey.radiance(light)[:, 1], rtol=1e-5, atol=1e-9)
    with pytest.raises(ValueError, match="apply_albedo"):
        g.radiance(light)


def test_bakes_release_the_gil(bunny):
    done = []
    worker = threading.Thread(target=lambda: done.append(bunny.bake(order=4, samples=2048, seed=1)))
    spins, start = 0, time.perf_counter()
    worker.start()
    while worker.is_alive():
        spins += 1
    elapsed = time.perf_counter() - start
    worker.join()
    assert done
    # Had the bake held the GIL, this thread would not have run while it did (a few spins at
    # most, one per switch interval); it ran at Python speed instead.
    assert elapsed < 0.05 or spins > 1000 * elapsed, (spins, elapsed)


def test_threads_can_share_a_context(ctx, bunny):
    results, errors = [], []

    def work(seed):
        try:
            results.append((seed, bunny.bake(order=1, samples=16, seed=seed).data.copy()))
        except Exception as e:  # pragma: no cover - reported below
            errors.append(e)

    threads = [threading.Thread(target=work, args=(s,)) for s in (1, 2, 1)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    same = [d for s, d in results if s == 1]
    assert np.array_equal(same[0], same[1])


# --- the rest of the surface ---------------------------------------------------------------------

@pytest.mark.opencl  # about OpenCL itself: left out of the PRT_DEVICE=host run
def test_devices_and_context_info(ctx):
    devices = prt.devices()
    assert devices and ctx.device in devices
    assert set(ctx.device) == {"platform_index", "device_index", "is_cpu", "has_fp64", "compute_units",
                               "platform_name", "device_name", "device_version"}
    assert prt.version() == prt.__version__ == prt.VERSION


def test_homework_scene(ctx):
    hs = prt.read_homework_scene(ctx, HOMEWORK_XML)
    assert (hs.type, hs.bounce, hs.sample_count, hs.albedo) == ("shadowed", 1, 100, None)
    assert os.path.isdir(hs.cubemap) and hs.mesh.endswith("mary.obj") and os.path.isabs(hs.mesh)
    assert prt.read_homework_scene(None, HOMEWORK_XML) == hs


def test_light_format_and_write(ctx, tmp_path):
    rgb = np.arange(12, dtype=np.float64).reshape(4, 3) / 3
    text = prt.light_format(rgb)  # order inferred from the rows
    assert text == prt.light_format(rgb.ravel(), 1)
    assert text.splitlines()[1] == "1 1.33333333 1.66666667"
    prt.light_write(None, rgb, 1, tmp_path / "light.txt")
    assert (tmp_path / "light.txt").read_text() == text
    with pytest.raises(ValueError, match="order 2 needs 9 rows"):
        prt.light_format(rgb, 2)
    with pytest.raises(prt.Error) as e:
        prt.light_format(np.full((4, 3), np.nan))
    assert status_of(e) == "PRT_ERROR_INVALID_ARGUMENT"


def test_light_read(ctx, tmp_path):
    rgb = np.random.default_rng(2).normal(size=(16, 3))
    prt.light_write(ctx, rgb, 3, tmp_path / "light.txt")
    back, order = prt.light_read(ctx, tmp_path / "light.txt")
    assert order == 3 and back.shape == (16, 3)
    np.testing.assert_allclose(back, rgb, rtol=5e-9)  # 9 significant digits
    assert np.array_equal(prt.light_read(None, tmp_path / "light.txt")[0], back)
    (tmp_path / "bad.txt").write_text("1 2 3\n4 5\n")
    with pytest.raises(prt.Error) as e:
        prt.light_read(None, tmp_path / "bad.txt")
    assert status_of(e) == "PRT_ERROR_BAD_INPUT" and "bad.txt" in e.value.message


def test_trimesh_like_objects(ctx, bunny):
    d = bunny.data
    mesh = types.SimpleNamespace(vertices=d.positions.astype(np.float64), faces=d.corners.astype(np.int64),
                                 vertex_normals=d.normals)
    scene = prt.Scene.from_trimesh(ctx, mesh)
    reference = prt.Scene(ctx)
    reference.add_mesh(d.positions, d.corners)
    reference.commit()
    assert np.array_equal(scene.bake(order=1, samples=8).data, reference.bake(order=1, samples=8).data)
    two = types.SimpleNamespace(dump=lambda: [mesh, mesh])  # a trimesh.Scene's geometries
    s2 = prt.Scene(ctx)
    assert s2.add_trimesh(two) == 0 and s2.vertex_count == 2 * bunny.vertex_count
    with pytest.raises(TypeError):
        prt.Scene(ctx).add_trimesh(object())


def test_real_trimesh_when_installed(ctx):
    trimesh = pytest.importorskip("trimesh", reason="trimesh is optional (pip install trimesh)")
    mesh = trimesh.creation.icosphere(subdivisions=2)
    scene = prt.Scene.from_trimesh(ctx, mesh, normals=True)
    assert scene.vertex_count == len(mesh.vertices)
    t = scene.bake(order=2, type="shadowed", samples=64, seed=1)
    # A convex sphere occludes nothing: shadowed equals unshadowed (control variate is exact).
    u = scene.bake(order=2, type="unshadowed")
    np.testing.assert_allclose(t.data, u.data, atol=1e-6)
