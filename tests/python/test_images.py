"""numpy images into the projections: 8- and 16-bit arrays decode as the library decodes PNG
files (ldr=, conventions §2.3), float arrays are radiance, anything else is refused."""
import struct
import warnings
import zlib

import numpy as np
import pytest

from conftest import STUDIO

FACES = ("posx", "negx", "posy", "negy", "posz", "negz")


def write_png(path, pixels):
    """A PNG of uint8 or uint16 (h, w), (h, w, 3) or (h, w, 4) pixels, unfiltered."""
    a = np.asarray(pixels)
    if a.ndim == 2:
        a = a[:, :, None]
    h, w, c = a.shape
    depth = {np.dtype(np.uint8): 8, np.dtype(np.uint16): 16}[a.dtype]
    colour_type = {1: 0, 3: 2, 4: 6}[c]
    raw = np.ascontiguousarray(a, ">u2" if depth == 16 else np.uint8).reshape(h, -1).view(np.uint8)
    rows = b"".join(b"\0" + raw[y].tobytes() for y in range(h))

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, depth, colour_type, 0, 0, 0))
                + chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b""))


@pytest.mark.parametrize("ldr", ["srgb", "gamma2.2", "linear"])
@pytest.mark.parametrize("dtype", [np.uint8, np.uint16])
def test_integer_latlong_equals_the_same_pixels_as_a_png(ctx, tmp_path, ldr, dtype):
    rng = np.random.default_rng(11)
    pixels = rng.integers(0, np.iinfo(dtype).max + 1, size=(16, 32, 3)).astype(dtype)
    pixels[0, :3] = [[0, 0, 0], [1, 1, 1], [np.iinfo(dtype).max] * 3]  # both ends of the curve
    write_png(tmp_path / "env.png", pixels)
    from_file = ctx.project_file(tmp_path / "env.png", order=3, ldr=ldr)
    from_numpy = ctx.project_latlong(pixels, order=3, ldr=ldr)
    # The library's own decode table (prt_ldr_decode_table, what lib/image/ldr.cpp decodes PNG
    # pixels with): the same floats, so the same projection.
    np.testing.assert_allclose(from_numpy, from_file, rtol=1e-12, atol=0)
    assert np.array_equal(from_numpy, from_file)
    # Four channels (alpha ignored) and grey give what the file gives for the same pixels.
    rgba = np.concatenate([pixels, pixels[..., :1]], axis=2)
    assert np.array_equal(ctx.project_latlong(rgba, order=3, ldr=ldr), from_file)
    write_png(tmp_path / "grey.png", pixels[..., 1])
    assert np.array_equal(ctx.project_latlong(pixels[..., 1], order=3, ldr=ldr),
                          ctx.project_file(tmp_path / "grey.png", order=3, ldr=ldr))


def test_integer_pixels_decode_through_the_librarys_own_table():
    import prt
    from prt import _images
    for name in ("srgb", "gamma2.2", "linear"):
        ldr = prt._ffi._enum("ldr", name)
        for bits in (8, 16):
            table = _images._ldr_table(ldr, bits)
            assert table.dtype == np.float32 and table.shape == (1 << bits,) and not table.flags.writeable
            assert _images._ldr_table(ldr, bits) is table  # read once per (ldr, bits)
            out = np.zeros(1 << bits, np.float32)
            assert prt.lib.prt_ldr_decode_table(ldr, bits, prt.ffi.from_buffer("float[]", out), out.size) == prt.OK
            assert out.tobytes() == table.tobytes()
            assert table[0] == 0 and table[-1] == 1
    codes = np.arange(256, dtype=np.uint8).reshape(16, 16)
    assert _images._pixels(codes, "image", None).tobytes() == _images._ldr_table(prt.lib.PRT_LDR_SRGB, 8)[codes].tobytes()
    with pytest.raises(prt.Error) as e:
        _images._ldr_table(prt.lib.PRT_LDR_SRGB, 12)
    assert e.value.status == prt.ERROR_INVALID_ARGUMENT and "bits is 12, not 8 or 16" in e.value.message


def test_uint8_decodes_as_srgb_by_default_like_files(ctx, tmp_path):
    white = np.full((8, 16, 3), 255, np.uint8)
    light = ctx.project_latlong(white, order=0)
    # A white sky of radiance 1: L00 = 4 pi Y00 = 2 sqrt(pi) = 3.54, not 255 times that.
    np.testing.assert_allclose(light[0], 2 * np.sqrt(np.pi), rtol=1e-4)
    pixels = np.random.default_rng(3).integers(0, 256, (8, 16, 3)).astype(np.uint8)
    write_png(tmp_path / "env.png", pixels)
    assert np.array_equal(ctx.project_latlong(pixels, order=2), ctx.project_file(tmp_path / "env.png", order=2))


@pytest.mark.parametrize("ldr", ["srgb", "gamma2.2"])
def test_integer_cube_faces_equal_a_folder_of_pngs(ctx, tmp_path, ldr):
    rng = np.random.default_rng(12)
    faces = {}
    for name in FACES:
        faces[name] = rng.integers(0, 256, size=(8, 8, 3)).astype(np.uint8)
        write_png(tmp_path / (name + ".png"), faces[name])
    for layout in ("gl", "games202"):
        from_file = ctx.project_file(tmp_path, order=2, layout=layout, ldr=ldr)
        assert np.array_equal(ctx.project_cube(faces, order=2, layout=layout, ldr=ldr), from_file)


def test_float_images_are_radiance_at_any_float_width(ctx):
    rgb = np.random.default_rng(13).integers(0, 64, size=(8, 16, 3)).astype(np.float32) / 4  # exact in float16
    reference = ctx.project_latlong(rgb, order=2)
    for dtype in (np.float16, np.float64):
        assert np.array_equal(ctx.project_latlong(rgb.astype(dtype), order=2), reference), dtype
    cube = [rgb[:8, :8].astype(np.float16)] * 6
    assert np.array_equal(ctx.project_cube(cube, order=2), ctx.project_cube([rgb[:8, :8]] * 6, order=2))


def test_ldr_is_refused_for_float_images(ctx):
    rgb = np.ones((8, 16, 3), np.float32)
    with pytest.raises(ValueError, match="ldr.*float32"):
        ctx.project_latlong(rgb, ldr="linear")
    with pytest.raises(ValueError, match="ldr.*float64"):
        ctx.project_cube([np.ones((4, 4, 3))] * 6, ldr="srgb")
    with pytest.raises(ValueError, match="'srgb'"):
        ctx.project_latlong(np.ones((8, 16, 3), np.uint8), ldr="gamma")


@pytest.mark.parametrize("dtype", [np.bool_, np.int8, np.int32, np.int64, np.uint32, np.complex64, object])
def test_other_pixel_types_are_type_errors_naming_the_dtype(ctx, dtype):
    image = np.ones((8, 16, 3), dtype)
    name = np.dtype(dtype).name
    with pytest.raises(TypeError, match=name):
        ctx.project_latlong(image)
    with pytest.raises(TypeError, match="face 2.*" + name):
        ctx.project_cube([np.ones((4, 4, 3), np.float32)] * 2 + [np.ones((4, 4, 3), dtype)] * 4)


def test_a_latlong_that_is_not_two_to_one_warns(ctx):
    with pytest.warns(UserWarning, match="16x16.*twice its height"):
        ctx.project_latlong(np.ones((16, 16, 3), np.float32), order=1)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ctx.project_latlong(np.ones((16, 32, 3), np.float32), order=1)
        ctx.project_file(STUDIO, order=1)
