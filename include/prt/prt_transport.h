/*
 * prt/prt_transport.h - transports: what a bake made, its statistics, its files
 *
 * Part of the C API: include prt.h, which includes every part in order.
 */
#ifndef PRT_TRANSPORT_H
#define PRT_TRANSPORT_H

#include "prt/prt_bake.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---------------------------------------------------------------------------------------
 * Transports: their data, statistics, joins and files
 * ------------------------------------------------------------------------------------- */

/* The transports of consecutive vertex ranges of one bake, in order, as one: data and std_error
 * concatenated (the whole bake's bytes when the ranges cover it), the stats added up (vertices,
 * exact_vertices, rays, bake_seconds: the parts' time, not the wall time), samples min, max and
 * mean over them, estimated_error from the joined data and std_error (the whole bake's, to
 * the bit: a bake computes its own from them too), bounces and passes the most of any part,
 * bounce_tail, direct_error and bounce_error -1 for more than one part.
 * Parts of another order, channel count, units, type, albedo or target_error are
 * PRT_ERROR_INVALID_ARGUMENT naming the part. */
PRT_API prt_status prt_transport_join(const prt_transport* const* parts, size_t count, prt_transport** out);

/* A transport as bytes and back, for moving it between processes of one prt build: everything it
 * holds (data, std_error, type, albedo, stats). The bytes are the stats as this build lays them
 * out, then the .prtt file (with its error map when std_error is known). prt_transport_encode
 * writes them into buf as prt_light_format does: *length gets their number; with buf NULL or
 * capacity too small only *length is set (PRT_ERROR_INVALID_ARGUMENT when buf is too small).
 * prt_transport_decode checks them as prt_transport_read checks a file (PRT_ERROR_BAD_INPUT). */
PRT_API prt_status prt_transport_encode(const prt_transport* t, void* buf, size_t capacity, size_t* length);
PRT_API prt_status prt_transport_decode(const void* bytes, size_t length, prt_transport** out);

typedef struct prt_transport_info {
  size_t size;
  int order;
  int channels;          /* 1 (grey) or 3 (RGB) */
  prt_units units;
  size_t vertex_count;
  const float* data;     /* [vertex][channel][k], vertex_count*channels*(order+1)^2 floats,
                            owned by the transport */
  /* Appended in 0.3: */
  const float* std_error;/* the estimated standard error of each value of data, same layout
                            (0 where exact): unbiased for the hemisphere samplers, 1.5-4x too
                            large for the sphere ones (docs/accuracy.md); NULL when not known
                            (read from a file without an error map) */
  /* Appended after 0.3.0: */
  uint32_t texel_width;  /* a texel bake (prt_bake_texels): its atlas, vertex_count = width x */
  uint32_t texel_height; /* height rows, row y * width + x; 0 and 0 for a per-vertex transport */
  const float* coverage; /* a texel bake: per texel, 1 baked, 0.5 filled by the gutter, 0 empty;
                            else NULL */
  int uv_set;            /* a texel bake: the UV set it was baked over (prt_texel_desc.uv_set) */
  int gutter;            /* a texel bake: the gutter's rings (0: none); 0 for a per-vertex one */
} prt_transport_info;

PRT_API prt_status prt_transport_get(const prt_transport* t, prt_transport_info* info);

/* A transport made from the caller's values (copied), as a version 1 .prtt reads: no recorded
 * type, albedo, statistics or error map. */
typedef struct prt_transport_data {
  size_t size;
  int order;          /* 0..PRT_MAX_ORDER */
  int channels;       /* 1 or 3 */
  prt_units units;
  size_t vertex_count;
  const float* data;  /* as prt_transport_info.data: vertex_count*channels*(order+1)^2 finite floats
                         (may be NULL when vertex_count is 0) */
} prt_transport_data;

/* Creates a transport of desc's values; a value that is not finite is PRT_ERROR_INVALID_ARGUMENT
 * naming its vertex. No context: the message is the calling thread's. */
PRT_API prt_status prt_transport_create(const prt_transport_data* desc, prt_transport** out);

/* What a bake did and the error it left (docs/accuracy.md). */
typedef struct prt_bake_stats {
  size_t size;
  prt_transport_type type;
  int order;
  size_t vertices;
  size_t exact_vertices;     /* solved without rays: the closed form, or no geometry in the
                                normal's half-space */
  uint64_t rays;             /* rays cast, all passes and bounces */
  uint32_t samples_min;      /* directions per vertex over the vertices that drew any (0 when */
  uint32_t samples_max;      /* none did) */
  double samples_mean;
  double estimated_error;    /* relative RMS error of the transport, sqrt(sum se^2)/sqrt(sum T^2)
                                over the stored float values and standard errors;
                                0 when every vertex is exact; -1 when not known (read from file) */
  double target_error;       /* prt_bake_desc.target_error; 0 = none */
  int bounces;
  int passes;                /* sampling passes (1 without target_error) */
  double bake_seconds;       /* prt_bake's own time; 0 when read from a file */
  /* Appended in 0.3 after the fields above: */
  double bounce_tail;        /* interreflection: the estimated relative RMS of the bounces not
                                done, extrapolated geometrically from the last two; 0 when the
                                series is done (no albedo, or nothing occluded); -1 when fewer
                                than 2 bounces were done or not known */
  /* Appended after 0.3.0: the two terms of an interreflected bake. With target_error the direct
   * term (occlusion rays) and the bounces (their own closest-hit rays) have budgets of their
   * own; otherwise the direct pass's closest-hit rays are the direct rays and serve the bounces,
   * whose bounce_rays are those traced again (the kept hits over their memory budget). The
   * errors are relative to the whole transport (direct_error^2 + bounce_error^2 =
   * estimated_error^2); 0 when not known (read from a file), -1 for joined parts. */
  uint64_t direct_rays;
  uint64_t bounce_rays;
  double direct_error;
  double bounce_error;
  double direct_seconds;
  double bounce_seconds;
  /* Appended after 0.3.0 (issue 28): a texel bake's texels whose point was inside or behind
   * geometry (docs/conventions.md section 6): moved out within the texel, or dropped (coverage 0,
   * left to the gutter). 0 for a per-vertex bake and when read from a file. */
  size_t texels_moved;
  size_t texels_invalid;
  /* A texel bake's UV seams (docs/conventions.md section 6): the edges two charts share, and the
   * largest difference of a DC coefficient (T0 of a channel, the transport's units) between the
   * two sides' bilinear samples along them, before and after they are stitched. 0 otherwise. */
  size_t seams;
  double seam_jump_before;
  double seam_jump_after;
  /* Appended after 0.3.0 (issue 25): the unfiltered estimate's estimated relative RMS error. With
   * prt_bake_desc.denoise PRT_DENOISE_AUTO estimated_error is the filtered transport's; without,
   * the two are equal. 0 when not known (read from a file); joined parts: estimated_error when
   * no part was filtered, else -1. */
  double estimated_error_raw;
} prt_bake_stats;

PRT_API prt_status prt_transport_stats(const prt_transport* t, prt_bake_stats* stats);

/* Destroys a transport. NULL is a no-op. */
PRT_API void prt_transport_destroy(prt_transport* t);

/* Applies albedo to a PRT_UNITS_GEOMETRIC transport baked from `scene`: T = rho/pi * G per
 * vertex and channel, with each vertex's own albedo, else `albedo` (NULL or all 0 = 1, 1, 1).
 * One channel when every albedo is grey, three otherwise. Unshadowed and shadowed G do not
 * depend on albedo, so any albedo may be applied; an interreflected G does (its bounces saw the
 * bake's albedo), so pass the albedo it was baked with. */
PRT_API prt_status prt_transport_apply_albedo(const prt_transport* geometric, const prt_scene* scene,
                                             const float albedo[3], prt_transport** out);

/* Writes the binary transport file (docs/formats.md), by the output rule (prt/prt_output.h). */
PRT_API prt_status prt_transport_write(prt_context* ctx, const prt_transport* t, const char* path);

/* Writes the binary transport file with its error map (docs/formats.md: flags bit 0, then the
 * standard error of each value after the data), by the output rule (prt/prt_output.h), as prt_transport_write
 * does otherwise. prt_transport_read of it gives std_error back (prt_transport_info) and
 * prt_bake_stats.estimated_error recomputed from it. A transport without std_error (NULL in
 * prt_transport_info), or read from a version 1 file, is PRT_ERROR_INVALID_ARGUMENT. */
PRT_API prt_status prt_transport_write_error_map(prt_context* ctx, const prt_transport* t, const char* path);

/* Writes the bake inside a glTF 2.0 asset (docs/formats.md, "glTF output"), by the output rule
 * (prt/prt_output.h): a binary .glb when path ends in .glb (for a temporary of prt_output_set_stage, when its
 * target does), else a .gltf with its buffer as a data URI. The
 * primitive holds scene's geometry (POSITION, NORMAL; COLOR_0, linear, when some vertex's own
 * albedo is not grey; the triangles as given, degenerate ones included) and the transport as
 * vertex attributes _PRT_T0, _PRT_T1, ..., each VEC4 FLOAT: a vertex's (order+1)^2 coefficients
 * of channel 0 in index order, then channel 1's, then 2's, the last attribute zero-padded. The
 * primitive's extras.prt says order, channels, units, type, coefficients_per_channel and
 * attributes, and with light (may be NULL: 3 (light_order+1)^2 coefficients rgb[3k + c]) the
 * light's coefficients. t must be a whole bake of scene (its vertex count). */
PRT_API prt_status prt_transport_write_gltf(prt_context* ctx, const prt_transport* t, const prt_scene* scene,
                                           const double* light, int light_order, const char* path);

/* A texel bake (prt_bake_texels) inside a glTF 2.0 asset (docs/formats.md, "glTF output"), as
 * prt_transport_write_gltf writes a per-vertex one: the scene's geometry with its UV set as
 * TEXCOORD_<uv_set> (a vertex split where its corners' UVs differ) and the diffuse material,
 * or a glTF input's own asset kept; no _PRT_T attributes: extras.prt names the light map,
 * `image` (its URI relative to the asset, e.g. "transport_texels.exr"), with its size, UV set,
 * gutter, what its channels hold and the light. */
PRT_API prt_status prt_transport_write_gltf_texels(prt_context* ctx, const prt_transport* t, const prt_scene* scene,
                                                  const double* light, int light_order, const char* image,
                                                  const char* path);

/* Reads a binary transport file; every field is validated. */
PRT_API prt_status prt_transport_read(prt_context* ctx, const char* path, prt_transport** out);

/* Writes a texel bake as an OpenEXR image (docs/formats.md, "Texel transport"), by the output
 * rule (prt/prt_output.h): FLOAT channels T0..T{k-1} (one channel) or R.T0.., G.T0.., B.T0.. (three), and
 * coverage; header attributes prt.order, prt.channels, prt.units, prt.type, prt.uv_set,
 * prt.gutter. A per-vertex transport is PRT_ERROR_INVALID_ARGUMENT. */
PRT_API prt_status prt_transport_write_exr(prt_context* ctx, const prt_transport* t, const char* path);

/* Reads the OpenEXR image prt_transport_write_exr writes back into a texel transport as
 * prt_bake_texels makes it (texel_width x texel_height rows, coverage; its uv_set, gutter, type
 * and units; no std_error, stats of the file: type, order, vertices = the texels baked), its
 * float bits unchanged. Every attribute (present, of its type, in range: prt.order,
 * prt.channels, prt.coefficients_per_channel = (order+1)^2, prt.units, prt.type, prt.uv_set,
 * prt.gutter) and every channel (exactly the transport's and coverage, FLOAT, full resolution,
 * finite; coverage 0, 0.5 or 1) is validated, and the data window (as prt_texel_desc's atlas):
 * PRT_ERROR_BAD_INPUT naming the file and the field; PRT_ERROR_IO when it cannot be read. */
PRT_API prt_status prt_transport_read_exr(prt_context* ctx, const char* path, prt_transport** out);

#ifdef __cplusplus
}
#endif

#endif /* PRT_TRANSPORT_H */
