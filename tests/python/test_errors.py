"""Errors a Python caller catches by type (issue 27, item 3): prt.Error stays the base, and each
failure is also the built-in exception a numpy user reaches for (ValueError for a value out of
range, FileNotFoundError for a missing file); messages name the Python call and keywords, not
the C descriptors; complex arrays are a TypeError naming the argument; a light of another
order names both orders."""
import os
import pickle

import numpy as np
import pytest

import prt
from conftest import BUNNY, STUDIO


@pytest.mark.parametrize("order", [65, 100, -1, 2 ** 40], ids=["65", "100", "-1", "2**40"])
def test_an_order_out_of_range_is_one_value_error_whatever_its_size(bunny, ctx, order):
    # Before: 65 and 100 were a bare prt.Error ("prt_bake_desc.order 65 is outside [0, 64]"),
    # 2**40 a bare ValueError.
    for call in (lambda: bunny.bake(order=order), lambda: ctx.project_file(STUDIO, order=order)):
        with pytest.raises(ValueError, match=r"order must be in \[0, 64\], got %d" % order) as e:
            call()
        assert isinstance(e.value, prt.Error) and isinstance(e.value, prt.InvalidArgumentError)
        assert e.value.status == prt.ERROR_INVALID_ARGUMENT and "prt_bake_desc" not in str(e.value)


def test_the_librarys_invalid_arguments_are_value_errors_in_python_spelling(bunny, ctx):
    with pytest.raises(ValueError, match=r"^PRT_ERROR_INVALID_ARGUMENT: target_error=2\.0+ must be") as e:
        bunny.bake(target_error=2)
    assert isinstance(e.value, prt.Error)
    assert e.value.c_message.startswith("prt_bake_desc.target_error 2.0")  # the library's own text is kept
    scene = prt.Scene(ctx)
    scene.load_mesh(BUNNY)
    with pytest.raises(ValueError, match=r"the scene is not committed \(call Scene\.commit\(\) first\)"):
        scene.bake(samples=4)
    with pytest.raises(prt.InvalidArgumentError, match="the scene has no mesh"):
        prt.Scene(ctx).commit()


def test_python_names_of_the_c_names():
    names = prt._ffi._python_names
    assert names("prt_bake_desc.order 65 is outside [0, 64]") == "order=65 is outside [0, 64]"
    assert names("prt_bake_desc.min_samples applies with target_error only") == "min_samples applies with target_error only"
    assert names("prt_texel_desc.uv_set 2 is not 0 or 1") == "uv=2 is not 0 or 1"
    assert names("no UV set (OBJ vt, glTF TEXCOORD_0, prt_mesh_desc.uv)") == "no UV set (OBJ vt, glTF TEXCOORD_0, add_mesh(uv=))"
    assert names("prt_bake: the estimated error") == "Scene.bake: the estimated error"
    assert names("prt_bake_shard_create: x") == "prt_bake_shard_create: x"  # no Python spelling: as it is


@pytest.mark.parametrize("call", [
    lambda ctx: prt.Scene(ctx).load_mesh("/no/such/mesh.obj"),
    lambda ctx: ctx.project_file("/no/such/env.exr"),
    lambda ctx: prt.Transport.read(ctx, "/no/such/t.prtt"),
    lambda ctx: prt.Transport.read(None, "/no/such/t.prtt"),
    lambda ctx: prt.Transport.read_exr(None, "/no/such/t.exr"),
    lambda ctx: prt.light_read(ctx, "/no/such/light.txt"),
    lambda ctx: prt.read_homework_scene(ctx, "/no/such/prt.xml"),
], ids=["mesh", "env", "prtt", "prtt-no-context", "exr", "light", "xml"])
def test_a_missing_file_is_a_file_not_found_error(ctx, call):
    # Before: prt.Error(PRT_ERROR_IO) only, which `except FileNotFoundError` does not catch.
    with pytest.raises(FileNotFoundError) as e:
        call(ctx)
    err = e.value
    assert isinstance(err, prt.Error) and isinstance(err, prt.OSError) and isinstance(err, OSError)
    assert err.status_name == "PRT_ERROR_IO" and err.errno == 2 and err.filename.startswith("/no/such/")
    assert str(err).startswith("PRT_ERROR_IO: /no/such/")
    copy = pickle.loads(pickle.dumps(err))
    assert type(copy) is prt.FileNotFoundError and copy.message == err.message


def test_errors_pickle_as_their_class(bunny):
    # Dask sends a worker's exception to the client pickled.
    with pytest.raises(prt.InvalidArgumentError) as e:
        bunny.bake(target_error=2)
    copy = pickle.loads(pickle.dumps(e.value))
    assert type(copy) is prt.InvalidArgumentError and str(copy) == str(e.value) and copy.c_message == e.value.c_message
    err = prt._homework_api.HomeworkBakeError(prt.ERROR_BAD_INPUT, "m", "load", None)
    copy = pickle.loads(pickle.dumps(err))
    assert (type(copy), copy.stage, copy.message) == (prt._homework_api.HomeworkBakeError, "load", "m")


def test_other_io_failures_are_os_errors_not_file_not_found(ctx, tmp_path):
    folder = tmp_path / "folder.obj"
    folder.mkdir()
    with pytest.raises(OSError) as e:
        prt.Scene(ctx).load_mesh(str(folder))
    assert isinstance(e.value, prt.Error) and e.value.status == prt.ERROR_IO
    assert not isinstance(e.value, FileNotFoundError)


@pytest.mark.parametrize("call", [
    lambda ctx: prt.Scene(ctx).add_mesh(np.eye(3) + 0j, [[0, 1, 2]]),
    lambda ctx: prt.Scene(ctx).add_mesh(np.eye(3), [[0, 1, 2]], normals=np.eye(3) * 1j),
    lambda ctx: prt.Scene(ctx).add_mesh(np.eye(3), [[0, 1, 2]], albedo=0.5 + 0j),
    lambda ctx: prt.Scene(ctx).add_mesh(np.eye(3), [[0, 1, 2]], uv=np.zeros((3, 2), complex)),
    lambda ctx: prt.sh_eval(2, np.array([0, 0, 1j])),
    lambda ctx: prt.light_format(np.zeros((9, 3), complex)),
    lambda ctx: prt.Transport.from_array(np.zeros((2, 1, 9), complex)),
], ids=["positions", "normals", "albedo", "uv", "direction", "light", "from_array"])
def test_complex_arrays_are_type_errors_naming_the_argument(ctx, call):
    # Before: numpy's ComplexWarning and the real part, silently baked.
    with pytest.raises(TypeError, match=r"must hold real numbers, not complex"):
        call(ctx)


def test_a_complex_bake_albedo_is_a_type_error(bunny):
    with pytest.raises(TypeError, match="albedo must hold real numbers, not complex"):
        bunny.bake(albedo=0.5 + 0.1j, samples=4)


def test_a_light_of_another_order_names_both_orders(bunny, ctx):
    t = bunny.bake(order=2, samples=8)
    light3 = np.zeros((16, 3))
    with pytest.raises(ValueError, match=r"\(9, 3\) for this order-2 transport, got \(16, 3\), a light of order 3: "
                                         r"project the light at order=2"):
        t.radiance(light3)
    assert t.radiance(light3[:9]).shape == (bunny.vertex_count, 3)


def test_an_exr_of_only_subsampled_channels_is_refused_before_its_window_is_allocated():
    """fuzz/RESULTS.md 12: a 176-byte EXR whose every channel is subsampled claims a data window
    of 2.4 GB of floats; its channels were checked only after the image was allocated (under a
    1.5 GB address-space limit the load then failed as out of memory, not as the file's fault)."""
    import resource
    import subprocess
    path = os.environ.get("PRT_CLI") or os.path.join(os.path.dirname(os.path.dirname(prt.library_path)), "bin", "prt")
    bad = os.path.join(os.path.dirname(__file__), "..", "data", "malformed", "exr_fuzz_subsampled_window.exr")

    def limit():  # in the child: 1.5 GB of address space, the host engine (no OpenCL runtime)
        resource.setrlimit(resource.RLIMIT_AS, (1500 << 20, 1500 << 20))

    r = subprocess.run([path, "light", bad, "-o", os.devnull], capture_output=True, text=True, preexec_fn=limit,
                       env=dict(os.environ, PRT_DEVICE="host"))
    assert r.returncode == 1
    assert "channel R is subsampled (256x1), not supported" in r.stderr, r.stderr
