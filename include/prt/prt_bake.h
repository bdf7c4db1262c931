/*
 * prt/prt_bake.h - baking transport: per vertex, in shards, per texel
 *
 * Part of the C API: include prt.h, which includes every part in order.
 */
#ifndef PRT_BAKE_H
#define PRT_BAKE_H

#include "prt/prt_light.h" /* prt_precision */
#include "prt/prt_scene.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---------------------------------------------------------------------------------------
 * Baking per-vertex transport (docs/conventions.md section 3)
 * ------------------------------------------------------------------------------------- */

typedef enum prt_transport_type {
  PRT_TRANSPORT_UNSHADOWED = 0,
  PRT_TRANSPORT_SHADOWED = 1,
  PRT_TRANSPORT_INTERREFLECTED = 2
} prt_transport_type;

typedef enum prt_sampler {
  PRT_SAMPLER_DEFAULT = 0,    /* the one with the lowest error per second (bench/results/adaptive.md) */
  PRT_SAMPLER_RANDOM = 1,     /* uniform on the sphere */
  PRT_SAMPLER_STRATIFIED = 2, /* the homework's floor(sqrt N)^2 jittered cells in (cos t, phi) */
  PRT_SAMPLER_FIBONACCI = 3,  /* spherical Fibonacci over the sphere, randomly rotated per vertex */
  PRT_SAMPLER_HEMISPHERE = 4, /* spherical Fibonacci over the normal's hemisphere, uniform in
                                 solid angle, 4 independent random shifts (randomised QMC) */
  PRT_SAMPLER_COSINE = 5      /* the same, cosine-weighted */
} prt_sampler;

typedef enum prt_estimator {
  PRT_ESTIMATOR_DEFAULT = 0,         /* control variate (lower error on every mesh measured) */
  PRT_ESTIMATOR_PLAIN = 1,           /* (rho/pi) 4pi/N sum V max(n.w,0) Y */
  PRT_ESTIMATOR_CONTROL_VARIATE = 2  /* closed-form unshadowed minus the estimated occluded part */
} prt_estimator;

typedef enum prt_units {
  PRT_UNITS_RADIANCE = 0, /* T includes rho/pi: outgoing radiance = sum_k L_k T_k */
  PRT_UNITS_GEOMETRIC = 1 /* T * pi / rho: what the homework's transport.txt holds; one channel,
                             but three for an interreflection with a coloured albedo */
} prt_units;

/* Progress: called on the thread that called prt_bake, with the fraction done in [0, 1]
 * (between chunks of vertices). Return non-zero to cancel the bake (it then returns
 * PRT_ERROR_CANCELLED and no result). It must not call into the same context. */
typedef int (*prt_progress_fn)(void* user, double fraction);

/* prt_bake_desc.denoise. */
typedef enum prt_denoise {
  PRT_DENOISE_OFF = 0,  /* the Monte Carlo estimate as sampled */
  PRT_DENOISE_AUTO = 1  /* filtered, with a cross-validated error (docs/accuracy.md section 7) */
} prt_denoise;

/* prt_bake_desc.bounces: add bounces until the estimated tail of the series plus the sampling
 * error is within target_error (docs/accuracy.md). */
#define PRT_BOUNCES_AUTO (-1)

typedef struct prt_bake_desc {
  size_t size;
  int order;                 /* highest band, 0..PRT_MAX_ORDER */
  prt_transport_type type;
  int bounces;               /* interreflection only, 0..64, or PRT_BOUNCES_AUTO with
                                target_error: as many as the target needs, up to 64 */
  uint32_t samples;          /* directions per vertex (over the sphere for the sphere samplers,
                                the hemisphere for the hemisphere ones); 0 = 1024; with
                                target_error, the per-vertex cap (0 = 65536) */
  prt_sampler sampler;
  prt_estimator estimator;
  uint64_t seed;             /* same seed, same bytes; another seed, another estimate */
  int monte_carlo_unshadowed;/* 1: estimate unshadowed by sampling instead of the closed form */
  float albedo[3];           /* for vertices without their own; all 0 = (1, 1, 1) */
  prt_units units;
  float ray_offset;          /* self-hit offset as a fraction of the scene's bounding-box
                                diagonal; 0 = the default 1e-5 (bench/results/bake.md). A
                                shadowed or interreflected bake leaves a context warning when
                                the offset is under 2 float spacings of the scene's largest
                                |coordinate| (rays may hit their own surface) or the diagonal
                                is outside [1e-12, 1e12] (docs/reliability.md section 8) */
  prt_precision precision;   /* SH evaluation in the transport kernel (sums are double) */
  prt_progress_fn progress;
  void* progress_user;
  /* Appended in 0.3 (older callers' smaller `size` leaves them 0): */
  double target_error;       /* > 0 (shadowed, interreflected): the cheapest bake whose estimated
                                relative RMS error (prt_bake_stats) is <= this; a pilot of
                                min_samples per vertex, then more where the error is. 0 = none */
  uint32_t min_samples;      /* the pilot's samples per vertex with target_error; 0 = 64 */
  size_t first_vertex;       /* bake only vertices [first_vertex, first_vertex + vertex_count): */
  size_t vertex_count;       /* the rows equal those of the whole bake; 0 = to the last vertex */
  /* Appended after 0.3.0 (issue 25) (docs/accuracy.md section 7): */
  prt_denoise denoise;       /* PRT_DENOISE_AUTO: the transport filtered over each vertex's mesh
                                neighbourhood, the strength chosen per vertex from the data, and
                                estimated_error the filtered result's (estimated_error_raw the
                                unfiltered one's); with target_error the passes stop on the
                                filtered estimate. Shadowed bakes (and unshadowed with
                                monte_carlo_unshadowed), per vertex (over the mesh) or per texel
                                (prt_bake_texels: over the atlas, not across a chart's seam);
                                samplers with independent replicates (hemisphere, cosine,
                                random). Default PRT_DENOISE_OFF */
} prt_bake_desc;

typedef struct prt_transport prt_transport;

/* Bakes the committed scene. *out receives a new transport (prt_transport_destroy it). */
PRT_API prt_status prt_bake(prt_scene* scene, const prt_bake_desc* desc, prt_transport** out);

/* Sharded bakes (docs/distributed.md): a bake split by vertex ranges over processes or machines,
 * each holding the whole scene, whose joined result is the whole bake's, byte for byte.
 *
 * A range of a shadowed (or unshadowed) bake is prt_bake with first_vertex and vertex_count:
 * every sample is seeded per vertex, so its rows are the whole bake's for any sampler and
 * estimator. With target_error the pilot and the allocation are the range's own (its budget is
 * the range's sum of T^2): the range meets the target by itself, and so do the joined ranges,
 * but its rows equal the whole bake's only where no pass after the pilot ran (the allocation
 * over all vertices would need every range's variances after each pass).
 *
 * Interreflection needs every vertex's previous bounce, so its shards exchange it:
 * prt_bake_shard_create bakes the direct part of desc's range and keeps its first hits;
 * prt_bake_shard_source gives the range's bounce source (T_0, rho/pi applied); the caller joins
 * every shard's source in vertex order and gives it to prt_bake_shard_bounce of each shard,
 * which gathers one bounce for the range and leaves T_1 as its source; and so on for
 * desc->bounces bounces. prt_bake_shard_finish then gives the range's transport: its data and
 * std_error are prt_bake's rows of the whole scene, bit for bit. Per bounce a shard takes in
 * vertices x channels x (order+1)^2 floats and gives out its range's share of them.
 * bounces must be a number: PRT_BOUNCES_AUTO is PRT_ERROR_INVALID_ARGUMENT (its stop is decided
 * from sums over every vertex). A shard of any other bake (bounces 0) is prt_bake of its range,
 * done at create, with no source. The scene must outlive its shards; a shard is used by one
 * thread at a time, as its context, which keeps the message of a failed shard call. */
typedef struct prt_bake_shard prt_bake_shard;

PRT_API prt_status prt_bake_shard_create(prt_scene* scene, const prt_bake_desc* desc, prt_bake_shard** out);

/* The range's bounce source: *rows (owned by the shard, valid until its next call) gets
 * vertex_count x channels x (order+1)^2 floats, [vertex][channel][k], channels 1 when every
 * albedo is grey and else 3; *floats (may be NULL) their number. Interreflected shards with
 * bounces > 0 only. */
PRT_API prt_status prt_bake_shard_source(const prt_bake_shard* shard, const float** rows, size_t* floats);

/* One bounce of the range from `prev`: every shard's source joined in vertex order, the scene's
 * vertex count x channels x (order+1)^2 floats (`floats` says how many: another number is
 * PRT_ERROR_INVALID_ARGUMENT). At most desc->bounces calls. */
PRT_API prt_status prt_bake_shard_bounce(prt_bake_shard* shard, const float* prev, size_t floats);

/* The range's transport, after every bounce (else PRT_ERROR_INVALID_ARGUMENT), once. Its stats
 * are the range's (bake_seconds: the shard's calls; bounce_tail -1: it is extrapolated from sums
 * over every vertex). */
PRT_API prt_status prt_bake_shard_finish(prt_bake_shard* shard, prt_transport** out);

/* Destroys a shard. NULL is a no-op. */
PRT_API void prt_bake_shard_destroy(prt_bake_shard* shard);

/* ---------------------------------------------------------------------------------------
 * Baking per texel (docs/conventions.md section 6, docs/formats.md "Texel transport")
 * ------------------------------------------------------------------------------------- */

/* prt_texel_desc.gutter: no dilation. */
#define PRT_GUTTER_NONE (-1)

typedef struct prt_texel_desc {
  size_t size;
  uint32_t width, height; /* the atlas in texels, 1..16384 each */
  int uv_set;             /* 0 or 1: the meshes' UV set (OBJ vt and prt_mesh_desc.uv are set 0,
                             glTF TEXCOORD_n is set n) */
  int gutter;             /* texels of dilation around the charts, 1..64; 0 = 4;
                             PRT_GUTTER_NONE = none */
} prt_texel_desc;

/* Bakes transport at texel centres of a UV atlas instead of at vertices: every traced triangle
 * with UVs in set uv_set is rasterised into width x height texels (texel (x, y), y = 0 the top
 * row, has its centre at u = (x + 0.5) / width, v = 1 - (y + 0.5) / height); a texel whose
 * centre is inside a triangle takes the surface point there, a texel the triangle only partly
 * covers takes the triangle's surface point nearest its centre; position, normal and albedo are
 * interpolated from the corners' vertices, and the point is baked as a vertex is (every type,
 * sampler and target_error; desc's first_vertex and vertex_count must be 0). Then the gutter:
 * `gutter` rings of empty texels around the baked ones take the mean of their baked or filled
 * 8-neighbours, so bilinear filtering does not bleed black. *out has width x height rows
 * (prt_transport_info.texel_width/height and coverage); empty texels are 0. Meshes without the
 * UV set are occluders only. Context warnings: texels whose centre two triangles cover
 * (overlapping charts, with the count), triangles with a corner without UVs or of zero UV area.
 * No traced triangle with UVs is PRT_ERROR_BAD_INPUT. It is prt_texel_atlas_create, prt_bake of
 * the atlas's points and prt_texel_atlas_finish (below): those steps with the points baked in
 * parts give its bytes. */
PRT_API prt_status prt_bake_texels(prt_scene* scene, const prt_bake_desc* desc, const prt_texel_desc* texels,
                                   prt_transport** out);

/* A texel bake in parts (docs/distributed.md, "Texel bakes"): prt_bake_texels is
 * prt_texel_atlas_create, prt_bake of the atlas's points, prt_texel_atlas_finish, and any split
 * of the middle step gives the same bytes.
 *
 * prt_texel_atlas_create validates desc and texels as prt_bake_texels does (the same errors),
 * rasterises the atlas and moves its points out of geometry (deterministic: every process that
 * creates the atlas of the same scene and settings has the same points). Its scene
 * (prt_texel_atlas_scene) is the scene's vertices followed by the points, as vertices on no
 * triangle, tracing with the scene's BVH (shared, not copied): the points are its vertices
 * [first_point, first_point + points). prt_bake or prt_bake_shard_create on that scene, with
 * desc's settings and first_vertex/vertex_count a range of the points, bake that range's rows
 * as prt_bake_texels does, bit for bit (per-vertex seeding). An interreflected bake's bounces
 * gather at the scene's vertices, so its shards cover all the atlas scene's vertices (scene
 * vertices and points; with a shard boundary at first_point) and exchange their sources as any
 * sharded bake's do; the shards after first_point then give the rows to finish. With
 * target_error the rows equal prt_bake_texels's only as the shards' do (see above).
 *
 * prt_texel_atlas_finish takes the rows of all the points in order (the parts' transports
 * joined, prt_transport_join: `points` rows of desc's order, type and units; NULL when points is
 * 0) and gives prt_bake_texels's transport: the image, coverage, gutter and seams as
 * prt_bake_texels makes them, its data and std_error bit for bit, its stats the rows' (as
 * joined) with the atlas's vertices (points), texels_moved, texels_invalid and seams; the
 * rasteriser's context warnings. It may be called again. Another number of rows, order, type or
 * units, or a texel transport, is PRT_ERROR_INVALID_ARGUMENT naming it.
 *
 * The atlas needs nothing of the scene after create (the scene may be destroyed first; the
 * context must outlive the atlas). The atlas's scene is owned by the atlas (never
 * prt_scene_destroy it) and shares the scene's context: one thread at a time, as the context. */
typedef struct prt_texel_atlas prt_texel_atlas;

PRT_API prt_status prt_texel_atlas_create(prt_scene* scene, const prt_bake_desc* desc, const prt_texel_desc* texels,
                                          prt_texel_atlas** out);

/* The atlas's scene (committed; owned by the atlas, valid while it lives), and where its points
 * are among its vertices: *first_point (the scene's vertex count) and *points (the baked
 * texels). Each pointer may be NULL. */
PRT_API prt_status prt_texel_atlas_scene(prt_texel_atlas* atlas, prt_scene** scene, size_t* first_point,
                                         size_t* points);

/* The texel transport from the points' rows (see above). *out: a new transport. */
PRT_API prt_status prt_texel_atlas_finish(prt_texel_atlas* atlas, const prt_transport* point_rows,
                                          prt_transport** out);

/* Destroys an atlas and its scene. NULL is a no-op. */
PRT_API void prt_texel_atlas_destroy(prt_texel_atlas* atlas);

#ifdef __cplusplus
}
#endif

#endif /* PRT_BAKE_H */
