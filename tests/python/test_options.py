"""Bake options are never silently ignored or silently reinterpreted: out of range is a
ValueError naming the option and its range, an option the chosen type does not use is a
ValueError naming it (lib/bake/bake.cpp decides which ones each type reads)."""
import os
import re

import numpy as np
import pytest

import prt

from conftest import REPO, STUDIO


def test_zero_samples_is_an_error_as_in_the_cli(bunny):
    with pytest.raises(ValueError, match=re.escape("samples must be in [1, 67108864]")):
        bunny.bake(samples=0)
    with pytest.raises(ValueError, match=re.escape("samples must be in [1, 67108864], got 67108865")):
        bunny.bake(samples=2 ** 26 + 1)
    bunny.bake(order=1, samples=1)


@pytest.mark.parametrize("option, value, allowed", [
    ("samples", 2 ** 40, "[1, 67108864]"), ("samples", 2 ** 32, "[1, 67108864]"),
    ("seed", 2 ** 64, "[0, 18446744073709551615]"), ("seed", -1, "[0, 18446744073709551615]"),
    ("order", 2 ** 40, "[0, %d]" % prt.MAX_ORDER), ("order", -2 ** 31 - 1, "[0, %d]" % prt.MAX_ORDER),
    ("bounces", 2 ** 31, "[0, 64]"), ("bounces", 65, "[0, 64]"), ("bounces", -1, "[0, 64]"),
])
def test_out_of_range_integers_are_value_errors_naming_the_range(bunny, option, value, allowed):
    extra = {"type": "interreflected"} if option == "bounces" else {}
    with pytest.raises(ValueError, match=re.escape("%s must be in %s, got %d" % (option, allowed, value))):
        bunny.bake(**{option: value}, **extra)


def test_out_of_range_integers_elsewhere(ctx):
    calls = {
        "threads": lambda: prt.Context(threads=2 ** 31),
        "order": lambda: ctx.project_file(STUDIO, order=2 ** 40),
    }
    for name, call in calls.items():
        with pytest.raises(ValueError, match=name + " must be in"):
            call()
    for call in (lambda: prt.sh_count(2 ** 40), lambda: prt.sh_eval(2 ** 40, (0, 0, 1)),
                 lambda: prt.light_format(np.zeros((9, 3)), 2 ** 40),
                 lambda: prt.sh_rotation_blocks(2 ** 40, np.eye(3))):
        with pytest.raises(ValueError, match="order must be in"):
            call()
    with pytest.raises(ValueError, match="threads must be in"):
        prt.Context(threads=-1)


def test_bounces_only_with_interreflected(bunny):
    for type in ("shadowed", "unshadowed"):
        with pytest.raises(ValueError, match="bounces.*interreflected.*%s" % type):
            bunny.bake(order=1, type=type, bounces=0)
    one = bunny.bake(order=1, samples=8, type="interreflected", bounces=1)
    # Not given, interreflected bakes one bounce, as `prt bake` does.
    assert np.array_equal(bunny.bake(order=1, samples=8, type="interreflected").data, one.data)
    zero = bunny.bake(order=1, samples=8, type="interreflection", bounces=0)
    assert np.array_equal(zero.data, bunny.bake(order=1, samples=8, type="shadowed").data)


@pytest.mark.parametrize("option, value", [
    ("samples", 64), ("sampler", "random"), ("seed", 3), ("estimator", "plain"), ("ray_offset", 1e-3),
    ("precision", "double"),
])
def test_options_the_closed_form_unshadowed_bake_ignores_are_errors(bunny, option, value):
    with pytest.raises(ValueError, match="%s.*unshadowed.*monte_carlo_unshadowed" % option):
        bunny.bake(order=1, type="unshadowed", **{option: value})


def test_monte_carlo_unshadowed_takes_its_sampling_options_only(bunny):
    t = bunny.bake(order=1, type="unshadowed", monte_carlo_unshadowed=True, samples=16, sampler="random", seed=2)
    assert t.vertex_count == bunny.vertex_count
    for option, value in (("estimator", "plain"), ("ray_offset", 1e-3)):  # no rays, no control variate
        with pytest.raises(ValueError, match=option):
            bunny.bake(order=1, type="unshadowed", monte_carlo_unshadowed=True, samples=16, **{option: value})
    with pytest.raises(ValueError, match="monte_carlo_unshadowed.*unshadowed"):
        bunny.bake(order=1, samples=8, type="shadowed", monte_carlo_unshadowed=True)


def test_interreflected_is_the_spelling_with_interreflection_an_alias(ctx):
    hs = prt.read_homework_scene(ctx, os.path.join(REPO, "tests", "data", "games202", "prt.xml"))
    assert hs.type in ("unshadowed", "shadowed", "interreflected")
    for path in ("bindings/python/README.md",):
        text = open(os.path.join(REPO, path), encoding="utf-8").read()
        assert "interreflected" in text and '"interreflection"' in text  # the alias is documented
