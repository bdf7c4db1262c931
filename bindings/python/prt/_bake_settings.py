"""A bake's settings: `bake_desc`, the prt_bake_desc of Scene.bake's options, each checked
(ranges, and an option the chosen type does not read is a ValueError); the same settings as a
dict of plain values (`bake_fields`, BAKE_FIELDS), which prt.distributed ships to its workers and
prt_homework_bake_desc.bake is given, and back (`bake_desc_of_fields`, with a vertex range).
"""
import numpy as np

from ._ffi import _desc, _enum, _enum_name, _index, _order, _real, lib


def _bounces(bounces):
    """bounces= of a bake: 0 .. 64, or "auto" (PRT_BOUNCES_AUTO, with target_error)."""
    if isinstance(bounces, str):
        if bounces != "auto":
            raise ValueError("bounces %r is neither 0 .. 64 nor 'auto'" % bounces)
        return lib.PRT_BOUNCES_AUTO
    return _index("bounces", 1 if bounces is None else bounces, 0, 64)


def bake_desc(order=2, type="shadowed", samples=None, sampler=None, estimator=None, seed=None, albedo=None,
              units="radiance", precision=None, bounces=None, monte_carlo_unshadowed=None, ray_offset=None,
              target_error=None, min_samples=None, denoise=None):
    """The prt_bake_desc (cdata) of Scene.bake's settings, checked as Scene.bake checks them
    (prt.distributed ships it to its workers as bake_fields)."""
    kind = _enum("type", type)
    given = {k: v for k, v in (("samples", samples), ("sampler", sampler), ("estimator", estimator),
                               ("seed", seed), ("precision", precision), ("bounces", bounces),
                               ("monte_carlo_unshadowed", monte_carlo_unshadowed),
                               ("ray_offset", ray_offset), ("target_error", target_error),
                               ("min_samples", min_samples), ("denoise", denoise)) if v is not None}
    name = _enum_name("type", kind)
    unused = {}  # option -> why the library would not read it for this type
    if kind != lib.PRT_TRANSPORT_INTERREFLECTED:
        unused["bounces"] = "applies to type 'interreflected' only, not %r" % name
    if kind != lib.PRT_TRANSPORT_UNSHADOWED:
        unused["monte_carlo_unshadowed"] = "applies to type 'unshadowed' only, not %r" % name
    else:
        unused["target_error"] = unused["min_samples"] = (
            "applies to types 'shadowed' and 'interreflected' only (the unshadowed closed form is exact)")
        for k in ("estimator", "ray_offset"):
            unused[k] = ("does not apply to type 'unshadowed', with or without "
                         "monte_carlo_unshadowed (no rays are traced)")
        if not given.get("monte_carlo_unshadowed"):
            for k in ("samples", "sampler", "seed", "precision"):
                unused[k] = ("does not apply to type 'unshadowed' without monte_carlo_unshadowed=True "
                             "(the closed form samples nothing)")
    if kind == lib.PRT_TRANSPORT_INTERREFLECTED:
        unused["denoise"] = "applies to type 'shadowed' (and 'unshadowed' with monte_carlo_unshadowed=True) only"
    elif kind == lib.PRT_TRANSPORT_UNSHADOWED and not given.get("monte_carlo_unshadowed"):
        unused["denoise"] = "does not apply to the unshadowed closed form (it has no noise)"
    if "min_samples" in given and "target_error" not in given:
        unused.setdefault("min_samples", "applies with target_error only (the pilot's samples per vertex)")
    for k in given:
        if k in unused:
            raise ValueError("%s %s: leave it out" % (k, unused[k]))
    if target_error is not None:
        target_error = float(target_error)
        if not (np.isfinite(target_error) and target_error > 0):
            raise ValueError("target_error must be a finite number > 0, got %r" % (target_error,))
    if albedo is None:
        rho = (0.0, 0.0, 0.0)
    else:
        rho = np.broadcast_to(_real(albedo, "albedo", np.float32), (3,)).tolist()
    desc = _desc("prt_bake_desc", order=_order(order), type=kind,
                 bounces=_bounces(bounces)
                 if kind == lib.PRT_TRANSPORT_INTERREFLECTED else 0,
                 samples=0 if samples is None else _index("samples", samples, 1, 2 ** 26, "uint32"),
                 sampler=_enum("sampler", sampler or "default"),
                 estimator=_enum("estimator", estimator or "default"),
                 seed=_index("seed", 0 if seed is None else seed, ctype="uint64"),
                 monte_carlo_unshadowed=int(bool(monte_carlo_unshadowed)),
                 albedo=rho, units=_enum("units", units), ray_offset=float(ray_offset or 0.0),
                 precision=_enum("precision", precision or "float"),
                 target_error=0.0 if target_error is None else target_error,
                 denoise=_enum("denoise", denoise or "off"),
                 min_samples=0 if min_samples is None else _index("min_samples", min_samples, 1, 2 ** 26,
                                                                  "uint32"))
    return desc


# The prt_bake_desc fields a bake's settings are (no range, no callback): what prt.distributed
# ships to its workers, and what prt_homework_bake_desc.bake is given.
BAKE_FIELDS = ("order", "type", "bounces", "samples", "sampler", "estimator", "seed", "monte_carlo_unshadowed",
               "albedo", "units", "ray_offset", "precision", "target_error", "min_samples", "denoise")


def bake_fields(desc):
    """The settings of a prt_bake_desc (cdata) as a dict of plain values (BAKE_FIELDS)."""
    out = {k: getattr(desc, k) for k in BAKE_FIELDS}
    out["albedo"] = [float(a) for a in desc.albedo]
    return out


def bake_desc_of_fields(fields, first_vertex=0, vertex_count=0):
    """A prt_bake_desc of bake_fields' dict and a vertex range."""
    unknown = set(fields) - set(BAKE_FIELDS)
    if unknown:
        raise ValueError("not prt_bake_desc settings: %s" % ", ".join(sorted(unknown)))
    return _desc("prt_bake_desc", first_vertex=_index("first_vertex", first_vertex, 0, ctype="uint64"),
                 vertex_count=_index("vertex_count", vertex_count, 0, ctype="uint64"), **fields)
