"""prt.sh_eval against the closed forms of conventions §1, and SH rotation (computed in Python
until the C API has it) against its definition c_g = M c_f with g(w) = f(R^T w)."""
import math

import numpy as np
import pytest

import prt


def closed_form(x, y, z):
    """Bands 0..2 with exact constants (conventions §1, Cartesian form, CS phase)."""
    c0 = 0.5 * math.sqrt(1 / math.pi)
    c1 = math.sqrt(3 / (4 * math.pi))
    c2 = 0.5 * math.sqrt(15 / math.pi)
    c20 = 0.25 * math.sqrt(5 / math.pi)
    return np.array([c0, -c1 * y, c1 * z, -c1 * x, c2 * x * y, -c2 * y * z, c20 * (3 * z * z - 1),
                     -c2 * x * z, 0.5 * c2 * (x * x - y * y)])


def unit_directions(n, seed=1):
    d = np.random.default_rng(seed).normal(size=(n, 3))
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def test_sh_count():
    assert [prt.sh_count(l) for l in (0, 1, 2, 64)] == [1, 4, 9, 65 * 65]
    assert prt.sh_count(-1) == 0 and prt.sh_count(65) == 0


def test_bands_0_to_2_equal_the_closed_form():
    for d in unit_directions(50):
        # The recurrence and the closed form round differently: a few ulps of 1.1 at most.
        np.testing.assert_allclose(prt.sh_eval(2, d), closed_form(*d), rtol=0, atol=1e-15)
    assert prt.sh_eval(1, (0, 0, 1))[2] == pytest.approx(math.sqrt(3 / (4 * math.pi)), abs=1e-16)


def test_direction_need_not_be_normalised():
    d = np.array([0.3, -0.4, 0.5])
    np.testing.assert_allclose(prt.sh_eval(4, 1e6 * d), prt.sh_eval(4, d), rtol=0, atol=1e-15)


def test_vectorised_form_equals_the_single_calls():
    dirs = unit_directions(20)
    many = prt.sh_eval(3, dirs)
    assert many.shape == (20, 16) and many.dtype == np.float64
    for row, d in zip(many, dirs):
        assert np.array_equal(row, prt.sh_eval(3, d))


def test_bad_arguments_raise_the_library_status():
    for order, d in ((65, (0, 0, 1)), (-1, (0, 0, 1)), (2, (0, 0, 0)), (2, (np.nan, 0, 1))):
        with pytest.raises(prt.Error) as e:
            prt.sh_eval(order, d)
        assert e.value.status_name == "PRT_ERROR_INVALID_ARGUMENT"
        assert e.value.status == prt.ERROR_INVALID_ARGUMENT and e.value.message
    with pytest.raises(ValueError):
        prt.sh_eval(2, (1, 2))
    with pytest.raises(TypeError):
        prt.sh_eval(2.0, (0, 0, 1))


def rodrigues(axis, angle):
    """An independent rotation matrix: Rodrigues' formula, angle in radians."""
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


def test_rotation_axis_angle():
    np.testing.assert_allclose(prt.rotation_axis_angle((1, 2, -0.5), 40), rodrigues((1, 2, -0.5), math.radians(40)),
                               rtol=0, atol=1e-15)
    # Exact at multiples of 90 degrees: 90 about +x maps +z to -y.
    assert np.array_equal(prt.rotation_axis_angle((1, 0, 0), 90) @ [0, 0, 1], [0, -1, 0])
    with pytest.raises(prt.Error) as e:
        prt.rotation_axis_angle((0, 0, 0), 10)
    assert e.value.status_name == "PRT_ERROR_INVALID_ARGUMENT"


@pytest.mark.parametrize("order", [0, 1, 2, 6, 16])
def test_rotation_matrix_rotates_functions(order):
    # Rotating f by R gives g(w) = f(R^-1 w) = f(R^T w), coefficients M(R) c (prt.h).
    r = rodrigues((1, 2, -0.5), 0.7)
    m = prt.sh_rotation_matrix(order, r)
    c = np.random.default_rng(order).normal(size=prt.sh_count(order))
    dirs = unit_directions(40, seed=order + 10)
    f_at_rt_w = prt.sh_eval(order, dirs @ r) @ c   # rows of dirs @ r are R^T w
    g_at_w = prt.sh_eval(order, dirs) @ (m @ c)
    np.testing.assert_allclose(g_at_w, f_at_rt_w, rtol=0, atol=1e-11)
    np.testing.assert_allclose(m @ m.T, np.eye(len(c)), rtol=0, atol=1e-12)
    blocks = prt.sh_rotation_blocks(order, r)
    assert [b.shape for b in blocks] == [(2 * l + 1, 2 * l + 1) for l in range(order + 1)]
    assert all(b.base is blocks[0].base is not None for b in blocks)  # views of the one packed buffer


def test_rotating_y10_about_x_by_90_degrees_gives_y1m1():
    # R maps +z to -y: g(w) = f(R^T w) = sqrt(3/4pi) (R^T w).z = -sqrt(3/4pi) y = Y1-1(w)
    c = np.zeros(4)
    c[2] = 1.0
    np.testing.assert_allclose(prt.sh_rotate(c, prt.rotation_axis_angle((1, 0, 0), 90)), [0, 1, 0, 0],
                               rtol=0, atol=1e-15)


def test_rotate_along_an_axis_and_misuse():
    r = rodrigues((0, 1, 0), 1.1)
    m = prt.sh_rotation_matrix(2, r)
    light = np.random.default_rng(3).normal(size=(9, 3))
    np.testing.assert_allclose(prt.sh_rotate(light, r), m @ light, rtol=0, atol=1e-14)
    data = np.random.default_rng(4).normal(size=(5, 2, 9)).astype(np.float32)  # a transport's layout
    rotated = prt.sh_rotate(data, r, axis=-1)
    assert rotated.shape == (5, 2, 9)
    np.testing.assert_allclose(rotated, data.astype(np.float64) @ m.T, rtol=0, atol=1e-14)
    with pytest.raises(prt.Error) as e:
        prt.sh_rotation_matrix(2, np.diag([1.0, 1.0, -1.0]))  # a reflection
    assert e.value.status_name == "PRT_ERROR_INVALID_ARGUMENT" and "reflection" in e.value.message
    with pytest.raises(ValueError):
        prt.sh_rotate(np.zeros(5), r)
    with pytest.raises(ValueError):
        prt.sh_rotate(np.zeros(4), np.eye(2))
    with pytest.raises(prt.Error):
        prt.sh_rotation_matrix(65, np.eye(3))
