"""Byte-identity of prt.homework.bake's files (issue 12): the "python." rows of
tests/data/golden/hashes.tsv (FNV-1a 64 of each file's bytes, as tests/test_golden.cpp hashes
the API's and the CLI's outputs), written before the homework policy moved into the library.
PRT_UPDATE_GOLDEN=1 rewrites these rows only, keeping the others: only at a commit whose outputs
are known good, never to make a refactor pass."""
import os

import pytest

from prt import homework

from conftest import HOMEWORK_XML, REPO, read_bytes

TABLE = os.path.join(REPO, "tests", "data", "golden", "hashes.tsv")
SECTION = "python."


def fnv1a(data):
    h = 1469598103934665603
    for b in data:
        h = ((h ^ b) * 1099511628211) & 0xFFFFFFFFFFFFFFFF
    return "%016x" % h


def read_table():
    rows = {}
    with open(TABLE, encoding="ascii") as f:
        for line in f:
            line = line.rstrip("\n")
            if line and not line.startswith("#"):
                name, h = line.split("\t")
                rows[name] = h
    return rows


@pytest.mark.opencl  # the stored hashes are of PoCL's kernels (tests/test_golden.cpp)
def test_homework_bake_files_are_byte_identical_to_the_stored_hashes(ctx, tmp_path):
    got = {}
    cases = {
        "default": {},  # the xml's settings: shadowed, 100 samples, the homework's policy
        "interreflected.b2": dict(type="interreflected", bounces=2, samples=64, seed=5, albedo=(0.5, 0.6, 0.7),
                                  order=3, sampler="random"),
        "unshadowed.order1": dict(type="unshadowed", order=1),
    }
    for name, kw in cases.items():
        out = tmp_path / name
        homework.bake(HOMEWORK_XML, out_dir=out, ctx=ctx, **kw)
        for f in sorted(os.listdir(out)):
            got["%shomework.%s.%s" % (SECTION, name, f)] = fnv1a(read_bytes(out / f))
    table = read_table()
    if os.environ.get("PRT_UPDATE_GOLDEN") == "1":
        table = {k: v for k, v in table.items() if not k.startswith(SECTION)}
        table.update(got)
        with open(TABLE, "w", encoding="ascii") as f:
            f.write("# FNV-1a 64 of each output's bytes (tests/test_golden.cpp); written by PRT_UPDATE_GOLDEN=1\n")
            for k in sorted(table):
                f.write("%s\t%s\n" % (k, table[k]))
        return
    want = {k: v for k, v in table.items() if k.startswith(SECTION)}
    assert got == want
