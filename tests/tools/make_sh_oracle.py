#!/usr/bin/env python3
"""Writes tests/data/sh_oracle.txt: real SH basis values from an implementation independent of
prt (scipy), for tests/test_sh_basis.cpp.

Regenerate the golden file (only when the direction set or the format changes; the values are a
property of the maths, not of prt):

    pip install "scipy>=1.15" numpy mpmath
    python3 tests/tools/make_sh_oracle.py tests/data/sh_oracle.txt

The output is deterministic (fixed seed, fixed direction list); with the same scipy the file is
byte-identical, and with another scipy only the last digits of some values (and the versions in
the header) may change.

Values: scipy.special.sph_harm_y(l, m, polar, azimuth) (complex, Condon-Shortley phase
included), turned into the real basis of docs/conventions.md section 1:
    m > 0: sqrt(2) * Re Y_l^m,   m < 0: sqrt(2) * Im Y_l^|m|,   m = 0: Re Y_l^0,
evaluated in double at polar = atan2(hypot(x, y), z), azimuth = atan2(y, x) of the direction
exactly as printed in the file (17 significant digits, which round-trip to the same doubles).

Accuracy of the oracle itself: every value is cross-checked against mpmath.spherharm at 30
digits (a separate implementation, hypergeometric series with its own cancellation control),
evaluated at the angles of the printed doubles computed at 30 digits. The script aborts when
an error exceeds the bound it states (ABORT_REL below) and writes the measured maxima into
the header, absolute and relative to the band scale sqrt((2l+1)/(4 pi)), which bounds every
|Y_lm| of band l.

File format (after '#' comment lines):
    dir <order> <x> <y> <z>
    (order+1)^2 lines, one value each, in index order k = l(l+1) + m
repeated for each direction.
"""

import math
import sys

import mpmath
import numpy as np
import scipy
import scipy.special

SEED = 20240611
ABORT_REL = 1e-13  # refuse to write an oracle worse than this, relative to the band scale


def fmt(v):
    return "%.17g" % v


def unit_from_angles(polar, azimuth):
    s = math.sin(polar)
    return (s * math.cos(azimuth), s * math.sin(azimuth), math.cos(polar))


def directions():
    """(order, (x, y, z), label), each component rounded through its 17-digit text."""
    rng = np.random.default_rng(SEED)
    out = []

    def random_unit():
        while True:
            v = rng.normal(size=3)
            n = float(np.linalg.norm(v))
            if n > 1e-3:
                return tuple(float(c) / n for c in v)

    for _ in range(20):
        out.append((32, random_unit(), "random"))
    out.append((32, (0.0, 0.0, 1.0), "north pole"))
    out.append((32, (0.0, 0.0, -1.0), "south pole"))
    out.append((32, unit_from_angles(1e-6, 0.8), "near north pole, polar 1e-6"))
    out.append((32, unit_from_angles(math.pi - 1e-6, 2.3), "near south pole, polar pi-1e-6"))
    az = 1.2345
    out.append((32, (math.cos(az), math.sin(az), 0.0), "equator"))
    for _ in range(4):
        out.append((64, random_unit(), "random"))
    # What the test reads back: the doubles of the printed text.
    return [(o, tuple(float(fmt(c)) for c in v), lab) for o, v, lab in out]


def real_sh_scipy(order, x, y, z):
    polar = math.atan2(math.hypot(x, y), z)
    azimuth = math.atan2(y, x)
    vals = [0.0] * (order + 1) ** 2
    r2 = math.sqrt(2.0)
    for l in range(order + 1):
        for m in range(0, l + 1):
            c = complex(scipy.special.sph_harm_y(l, m, polar, azimuth))
            if m == 0:
                vals[l * (l + 1)] = c.real
            else:
                vals[l * (l + 1) + m] = r2 * c.real
                vals[l * (l + 1) - m] = r2 * c.imag
    return vals


def real_sh_mpmath(order, x, y, z):
    mpmath.mp.dps = 30
    X, Y, Z = mpmath.mpf(x), mpmath.mpf(y), mpmath.mpf(z)
    polar = mpmath.atan2(mpmath.sqrt(X * X + Y * Y), Z)
    azimuth = mpmath.atan2(Y, X)
    vals = [mpmath.mpf(0)] * (order + 1) ** 2
    r2 = mpmath.sqrt(2)
    for l in range(order + 1):
        for m in range(0, l + 1):
            c = mpmath.spherharm(l, m, polar, azimuth)
            if m == 0:
                vals[l * (l + 1)] = mpmath.re(c)
            else:
                vals[l * (l + 1) + m] = r2 * mpmath.re(c)
                vals[l * (l + 1) - m] = r2 * mpmath.im(c)
    return vals


def self_check_convention():
    """The Cartesian bands 0..2 of conventions section 1, so a convention slip aborts here."""
    pi = math.pi
    x, y, z = 0.48, -0.6, 0.64  # unit
    v = real_sh_scipy(2, x, y, z)
    c1 = math.sqrt(3 / (4 * pi))
    c2 = math.sqrt(15 / (4 * pi))
    want = [
        1 / (2 * math.sqrt(pi)),
        -c1 * y, c1 * z, -c1 * x,
        c2 * x * y, -c2 * y * z, math.sqrt(5 / (16 * pi)) * (3 * z * z - 1), -c2 * x * z,
        math.sqrt(15 / (16 * pi)) * (x * x - y * y),
    ]
    for k, (a, b) in enumerate(zip(v, want)):
        if abs(a - b) > 1e-14:
            raise SystemExit("convention check failed at k=%d: scipy %r, formula %r" % (k, a, b))


def main():
    if len(sys.argv) != 2:
        raise SystemExit("usage: make_sh_oracle.py OUTPUT_PATH")
    major, minor = (int(p) for p in scipy.__version__.split(".")[:2])
    if (major, minor) < (1, 15):
        raise SystemExit("scipy >= 1.15 is required (sph_harm_y); found " + scipy.__version__)
    self_check_convention()

    dirs = directions()
    blocks = []
    worst = {}  # order -> (max abs error, max error / band scale, where)
    for order, (x, y, z), label in dirs:
        vals = real_sh_scipy(order, x, y, z)
        ref = real_sh_mpmath(order, x, y, z)
        wa, wr, where = worst.get(order, (0.0, 0.0, ""))
        for l in range(order + 1):
            scale = math.sqrt((2 * l + 1) / (4 * math.pi))
            for m in range(-l, l + 1):
                k = l * (l + 1) + m
                e = float(abs(mpmath.mpf(vals[k]) - ref[k]))
                wa = max(wa, e)
                if e / scale > wr:
                    wr, where = e / scale, "l=%d m=%d, %s" % (l, m, label)
        if wr > ABORT_REL:
            raise SystemExit("scipy disagrees with mpmath by %.3g (band-relative) at %s"
                             % (wr, where))
        worst[order] = (wa, wr, where)
        blocks.append((order, (x, y, z), vals))

    header = [
        "Real spherical harmonics oracle for tests/test_sh_basis.cpp (prt).",
        "Generator: tests/tools/make_sh_oracle.py; regenerate with"
        " python3 tests/tools/make_sh_oracle.py tests/data/sh_oracle.txt",
        "Values: scipy.special.sph_harm_y %s (numpy %s, Python %s), in double."
        % (scipy.__version__, np.__version__, sys.version.split()[0]),
        "Convention: docs/conventions.md section 1: real, orthonormal, Condon-Shortley phase;",
        "  m>0: sqrt2*Re(Y_l^m), m<0: sqrt2*Im(Y_l^|m|), m=0: Re(Y_l^0); index k = l(l+1)+m;",
        "  polar = atan2(hypot(x,y), z) from +z, azimuth = atan2(y, x) from +x towards +y.",
        "Directions: 20 random (seed %d) + poles (0,0,+-1) + near poles (polar 1e-6, pi-1e-6)"
        " + one on the equator at order 32; 4 random at order 64." % SEED,
        "  x y z have 17 significant digits: use exactly these doubles (unit to ~1e-16).",
        "Oracle accuracy: every value checked against mpmath %s spherharm at 30 digits,"
        % mpmath.__version__,
        "  at the angles of the printed doubles (mpmath at 30 and 60 digits agree to ~1e-28).",
        "  Measured maximum |scipy - mpmath|:",
    ]
    for order in sorted(worst):
        wa, wr, where = worst[order]
        header.append("  order %d: %.2e absolute, %.2e relative to sqrt((2l+1)/(4pi)) (at %s)"
                      % (order, wa, wr, where))
    header.append("Format: 'dir <order> <x> <y> <z>', then (order+1)^2 lines, one value each,"
                  " in k order.")

    with open(sys.argv[1], "w", newline="\n") as f:
        for h in header:
            f.write("# " + h + "\n")
        for order, (x, y, z), vals in blocks:
            f.write("dir %d %s %s %s\n" % (order, fmt(x), fmt(y), fmt(z)))
            for v in vals:
                f.write(fmt(v) + "\n")
    for h in header[-len(worst) - 2:]:
        print(h)


if __name__ == "__main__":
    main()
