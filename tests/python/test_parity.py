"""Results through Python equal the C API's bit for bit: the Python calls against the C
command-line tool's files (both run the same library), and numpy inputs against file inputs."""
import struct

import numpy as np

import prt
from prt import homework

from conftest import BUNNY, HOMEWORK_XML, STUDIO, read_bytes


def test_light_equals_prt_light(ctx, cli, tmp_path):
    cli("light", STUDIO, "--order", 4, "-o", tmp_path / "cli.txt")
    rgb = ctx.project_file(STUDIO, order=4)
    assert rgb.shape == (25, 3) and rgb.dtype == np.float64
    prt.light_write(ctx, rgb, 4, tmp_path / "py.txt")
    assert read_bytes(tmp_path / "py.txt") == read_bytes(tmp_path / "cli.txt")
    assert prt.light_format(rgb, 4).encode() == read_bytes(tmp_path / "cli.txt")
    # light.txt holds 9 significant digits: parsed back, each value is within 5e-9 relative.
    parsed, order = prt.light_read(ctx, tmp_path / "cli.txt")
    assert order == 4
    np.testing.assert_allclose(parsed, rgb, rtol=5e-9, atol=0)


def test_bake_equals_prt_bake(ctx, cli, tmp_path):
    seed, samples = 12345, 128
    cli("bake", "--mesh", BUNNY, "--env", STUDIO, "--seed", seed, "--samples", samples, "-o", tmp_path)
    scene = prt.Scene(ctx)
    scene.load_mesh(BUNNY)
    scene.commit()
    geometric = scene.bake(order=2, type="shadowed", samples=samples, seed=seed, units="geometric")
    radiance = geometric.apply_albedo(scene)
    geometric.write_homework(scene, tmp_path / "py_transport.txt")
    radiance.write(tmp_path / "py_transport.prtt", ctx)
    assert read_bytes(tmp_path / "py_transport.prtt") == read_bytes(tmp_path / "transport.prtt")
    assert read_bytes(tmp_path / "py_transport.txt") == read_bytes(tmp_path / "transport.txt")
    back = prt.Transport.read(ctx, tmp_path / "transport.prtt")
    assert (back.order, back.channels, back.units, back.vertex_count) == (2, 1, "radiance", scene.vertex_count)
    assert np.array_equal(back.data.view(np.uint32), radiance.data.view(np.uint32))


def test_prtt_layout_is_the_documented_one(bunny, tmp_path):
    t = bunny.bake(order=1, samples=16, seed=2)
    t.write(tmp_path / "t.prtt")
    raw = read_bytes(tmp_path / "t.prtt")
    magic, version, order, channels, vertices, units, type_, r, g, b, reserved = struct.unpack("<4sIIIQIIfffI", raw[:48])
    assert (magic, version, order, channels, vertices, units) == (b"PRTT", 2, 1, 1, t.vertex_count, 0)
    assert (type_, r, g, b, reserved) == (1, 1.0, 1.0, 1.0, 0)  # shadowed (the default), albedo 1
    assert raw[48:] == t.data.astype("<f4").tobytes()


def test_homework_pipeline_equals_prt_bake_of_the_xml(ctx, cli, tmp_path):
    cli("bake", HOMEWORK_XML, "-o", tmp_path)
    out = tmp_path / "py"
    out.mkdir()
    result = homework.bake(HOMEWORK_XML, out_dir=out, ctx=ctx)
    for name in ("light.txt", "transport.txt", "transport.prtt"):
        assert read_bytes(out / name) == read_bytes(tmp_path / name), name
    back = homework.read_transport_txt(out / "transport.txt", result.scene)
    assert back.vertex_count == result.scene.vertex_count and back.data.shape[1:] == (1, 9)
    # 9 significant digits give every float32 back exactly (vertices on no corner read as 0).
    used = np.unique(result.scene.data.corners.ravel())
    assert np.array_equal(back.data[used].view(np.uint32), result.transport.data[used].view(np.uint32))


def write_hdr(path, rgbe):
    """A flat (uncompressed) Radiance .hdr of uint8 (h, w, 4) RGBE pixels."""
    h, w, _ = rgbe.shape
    with open(path, "wb") as f:
        f.write(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y %d +X %d\n" % (h, w))
        f.write(np.ascontiguousarray(rgbe, np.uint8).tobytes())


def random_rgbe(rng, h, w):
    rgbe = rng.integers(0, 256, size=(h, w, 4)).astype(np.uint8)
    rgbe[..., 3] = rng.integers(120, 140, size=(h, w))
    rgbe[0, 0, :2] = 100  # not the 2, 2 that would start an RLE scanline
    # RGBE decodes to mantissa * 2^(e - 136), exact in float32: the same floats prt reads.
    rgb = rgbe[..., :3].astype(np.float32) * np.ldexp(np.float32(1), rgbe[..., 3:4].astype(np.int32) - 136)
    return rgbe, rgb.astype(np.float32)


def test_latlong_from_numpy_equals_from_file(ctx, tmp_path):
    rgbe, rgb = random_rgbe(np.random.default_rng(7), 16, 32)
    write_hdr(tmp_path / "env.hdr", rgbe)
    from_file = ctx.project_file(tmp_path / "env.hdr", order=3)
    from_numpy = ctx.project_latlong(rgb, order=3)
    assert np.array_equal(from_numpy.view(np.uint64), from_file.view(np.uint64))
    # Four channels (alpha ignored) and a cropped (row-strided) view give the same bits.
    rgba = np.concatenate([rgb, np.ones_like(rgb[..., :1])], axis=2)
    assert np.array_equal(ctx.project_latlong(rgba, order=3), from_file)
    wide = np.zeros((16, 40, 3), np.float32)
    wide[:, 4:36] = rgb
    assert np.array_equal(ctx.project_latlong(wide[:, 4:36], order=3), from_file)


def test_cube_from_numpy_equals_from_a_folder(ctx, tmp_path):
    rng = np.random.default_rng(8)
    names = ("posx", "negx", "posy", "negy", "posz", "negz")
    faces = {}
    for name in names:
        rgbe, faces[name] = random_rgbe(rng, 8, 8)
        write_hdr(tmp_path / (name + ".hdr"), rgbe)
    for layout in ("gl", "games202"):
        from_file = ctx.project_file(tmp_path, order=2, layout=layout)
        assert np.array_equal(ctx.project_cube([faces[n] for n in names], order=2, layout=layout), from_file)
        assert np.array_equal(ctx.project_cube(faces, order=2, layout=layout), from_file)
    grey = [faces[n][..., 0] for n in names]
    g = ctx.project_cube(grey, order=2)
    assert np.array_equal(g[:, 0], g[:, 1]) and np.array_equal(g[:, 0], g[:, 2])


def test_scene_from_numpy_equals_scene_from_a_file(ctx, bunny, tmp_path):
    # The same mesh as numpy arrays and as an OBJ file (one `v` per vertex, written at 9 digits
    # so every float32 comes back; no normals, so both compute the area-weighted ones): the
    # scenes hold the same bits and bake to the same bits.
    d = bunny.data
    with open(tmp_path / "mesh.obj", "w") as f:
        f.writelines("v %.9g %.9g %.9g\n" % tuple(p) for p in d.positions.tolist())
        f.writelines("f %d %d %d\n" % tuple(t) for t in (d.corners + 1).tolist())
    from_file = prt.Scene(ctx)
    from_file.load_mesh(tmp_path / "mesh.obj")
    from_file.commit()
    from_numpy = prt.Scene(ctx)
    assert from_numpy.add_mesh(d.positions.astype(np.float64), d.corners.astype(np.int64)) == 0
    from_numpy.commit()
    for mine, theirs in zip(from_numpy.data, from_file.data):
        assert np.array_equal(mine, theirs)
    a = from_numpy.bake(order=3, samples=64, seed=5)
    b = from_file.bake(order=3, samples=64, seed=5)
    assert np.array_equal(a.data.view(np.uint32), b.data.view(np.uint32))
