/*
 * prt_homework.h - the GAMES202 homework's files and bake policy, a client of prt.h.
 *
 * What is specific to the homework (its nori scene prt.xml, its transport.txt, and the way its
 * skeleton bakes: stratified samples, its cube-map face table, gamma 2.2, the outputs in the
 * cube-map folder) is declared here, apart from the general API, as zstd keeps zdict.h apart:
 * this header includes prt.h, prt.h does not include it. Its implementation (lib/homework) is
 * built on prt.h's public calls only. The conventions of prt.h hold here too (descriptor sizes,
 * zero = default, prt_last_error, the output rule).
 */
#ifndef PRT_HOMEWORK_H
#define PRT_HOMEWORK_H

#include "prt.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Writes the homework's transport.txt (conventions section 4) for a transport baked from
 * `scene` in PRT_UNITS_GEOMETRIC: one line per triangle corner of the scene's meshes in their
 * file order. Streamed (never held whole in memory), by the output rule (prt.h). */
PRT_API prt_status prt_transport_write_homework(prt_context* ctx, const prt_transport* t,
                                               const prt_scene* scene, const char* path);

/* Reads the homework's transport.txt (what prt_transport_write_homework writes) back into a
 * transport of `scene`'s vertices: line 1 the vertex count, which must be the scene's, then one
 * line per triangle corner of the scene (prt_scene_data's corners, in order) of (L+1)^2 numbers,
 * L <= PRT_MAX_ORDER, the same count on every line. Every corner of a vertex must give it the
 * same numbers (bit for bit, as written; a vertex on no corner gets zeros). The result has one
 * channel, PRT_UNITS_GEOMETRIC, and no recorded type or albedo (as a version 1 .prtt). Written
 * with %.9g, every float reads back exactly. A wrong count, a number that is not one (or not a
 * finite float) and corners that disagree are PRT_ERROR_BAD_INPUT naming the file and the line;
 * a file that cannot be read is PRT_ERROR_IO. ctx may be NULL: the message is then the calling
 * thread's. */
PRT_API prt_status prt_transport_read_homework(prt_context* ctx, const char* path, const prt_scene* scene,
                                              prt_transport** out);

/* What a bake needs from the homework's nori scene (prt.xml, conventions section 4). Paths are
 * resolved relative to the xml file. */
typedef struct prt_homework_scene {
  size_t size;
  prt_transport_type type;  /* <string name="type">, default unshadowed */
  int bounce;               /* <integer name="bounce">, default 1 */
  int sample_count;         /* <integer name="PRTSampleCount">, default 100 */
  char cubemap[4096];       /* <string name="cubemap"> folder */
  char mesh[4096];          /* the <mesh type="obj"> filename */
  int has_albedo;           /* <bsdf type="diffuse"><color name="albedo" .../> present */
  float albedo[3];
} prt_homework_scene;

/* Reads prt.xml; errors name the file, the element and the value. */
PRT_API prt_status prt_homework_scene_read(prt_context* ctx, const char* path, prt_homework_scene* out);

/* ---------------------------------------------------------------------------------------
 * The homework's bake, as `prt bake` runs it (and prt.homework.bake in Python)
 * ------------------------------------------------------------------------------------- */

/* Bits of prt_homework_bake_desc.set: the settings the caller gives. A setting whose bit is not
 * set is not read; it takes the xml's value, else the default below. */
#define PRT_HOMEWORK_SET_TYPE 1
#define PRT_HOMEWORK_SET_BOUNCES 2
#define PRT_HOMEWORK_SET_SAMPLES 4
#define PRT_HOMEWORK_SET_SAMPLER 8
#define PRT_HOMEWORK_SET_ESTIMATOR 16
#define PRT_HOMEWORK_SET_SEED 32
#define PRT_HOMEWORK_SET_ALBEDO 64
#define PRT_HOMEWORK_SET_LAYOUT 128
#define PRT_HOMEWORK_SET_LDR 256
#define PRT_HOMEWORK_SET_TARGET_ERROR 512  /* appended in 0.3 */
#define PRT_HOMEWORK_SET_MIN_SAMPLES 1024

/* prt_homework_bake_desc.order: the smallest order whose truncation leaves the exit radiance
 * within target_error (PRT_HOMEWORK_SET_TARGET_ERROR required), measured against max_order over
 * a sample of vertices (docs/lighting.md section 4). */
#define PRT_ORDER_AUTO (-1)

/* Bits of prt_homework_bake_result.files: the files written (into output_dir, as one set). */
#define PRT_HOMEWORK_FILE_LIGHT 1         /* light.txt */
#define PRT_HOMEWORK_FILE_TRANSPORT_TXT 2 /* transport.txt (one channel only) */
#define PRT_HOMEWORK_FILE_PRTT 4          /* transport.prtt (radiance units: albedo/pi applied) */
#define PRT_HOMEWORK_FILE_ERROR_MAP 8     /* transport.prtt holds the error map (desc error_map) */
#define PRT_HOMEWORK_FILE_TEXELS_EXR 16   /* transport_texels.exr (a texel bake: desc texel_width) */

/* What prt_homework_bake reports as it goes, to prt_homework_bake_desc.message. */
typedef enum prt_homework_message {
  PRT_HOMEWORK_MESSAGE_STAGE = 0,   /* a stage begins: "projecting ENV", "loading MESH", "building
                                       the BVH (N vertices)", "baking", "writing DIR" */
  PRT_HOMEWORK_MESSAGE_WARNING = 1, /* a context or scene warning (prt_context_warning,
                                       prt_scene_warning), or "DIR/transport.txt is left from
                                       another run" when a three-channel bake writes none */
  PRT_HOMEWORK_MESSAGE_NOTE = 2     /* "no transport.txt (...)": a three-channel bake */
} prt_homework_message;

/* Called on the calling thread, in order, with a message owned by the library (valid during the
 * call). It must not call into the same context. */
typedef void (*prt_homework_message_fn)(void* user, prt_homework_message kind, const char* text);

/* The stages of prt_homework_bake, in order (prt_homework_bake_result.stage). */
typedef enum prt_homework_stage {
  PRT_HOMEWORK_STAGE_SETTINGS = 0,   /* the descriptor and prt.xml */
  PRT_HOMEWORK_STAGE_OUTPUT_DIR = 1, /* prt_output_set_create on the output folder */
  PRT_HOMEWORK_STAGE_PROJECT = 2,    /* the light, prt_env_project_file */
  PRT_HOMEWORK_STAGE_LOAD = 3,       /* the mesh, prt_scene_load_mesh and prt_scene_commit */
  PRT_HOMEWORK_STAGE_BAKE = 4,       /* prt_bake and prt_transport_apply_albedo */
  PRT_HOMEWORK_STAGE_WRITE = 5,      /* the files, and the set's commit */
  PRT_HOMEWORK_STAGE_DONE = 6
} prt_homework_stage;

struct prt_homework_bake_result;

/* Called at PRT_HOMEWORK_STAGE_WRITE, after the bake's files are staged into `set` and before the
 * set is committed, so that a caller's own outputs (a report) join the set: stage each with
 * prt_output_set_stage(set, ...) under a name other than the bake's three (a name staged twice
 * lands as its last staging) and write it there; they replace their old versions together
 * with light.txt, transport.txt and transport.prtt, or none does. `result` is the result so far
 * (type, vertex_count, bake_seconds, stats, output_dir, order, and in files the files staged;
 * its scene is the committed scene, borrowed for the call); `transport` is the bake in
 * PRT_UNITS_GEOMETRIC, `radiance` with the albedo applied (prt_transport_stats,
 * prt_transport_get); desc->light, when given, holds the light already. Return PRT_OK to go on;
 * any other status fails prt_homework_bake with it (and nothing is replaced): with the message a
 * failed call left in the context, else one that names the callback. It may call
 * prt_output_set_stage, the writers prt_transport_write, prt_transport_write_error_map,
 * prt_transport_write_gltf and prt_light_write (on the same context too: a failure's message is
 * the one reported) and the calls that take no context; not others on the same context. */
typedef prt_status (*prt_homework_outputs_fn)(void* user, prt_output_set* set,
                                              const struct prt_homework_bake_result* result,
                                              const prt_transport* transport, const prt_transport* radiance);

/* Bakes in place of prt_bake (prt_homework_bake_desc.bake): must leave in *out the transport
 * prt_bake(scene, desc, out) would make, of every vertex of the scene (prt.distributed bakes
 * its vertex ranges on a cluster and joins them, prt_bake_shard_create). It may call the calls
 * that take no context and prt_bake, prt_bake_shard_* on `scene`. Returns a prt_status as the
 * outputs callback does. */
typedef prt_status (*prt_homework_bake_fn)(void* user, prt_scene* scene, const prt_bake_desc* desc,
                                           prt_transport** out);

/* Bakes in place of prt_bake_texels (prt_homework_bake_desc.bake_texels): must leave in *out the
 * texel transport prt_bake_texels(scene, desc, texels, out) would make (prt.distributed bakes
 * the atlas's points on a cluster: prt_texel_atlas_*). It may call the calls that take no
 * context and prt_bake_texels, prt_texel_atlas_* (and prt_bake, prt_bake_shard_* on the atlas's
 * scene) on `scene`. Returns a prt_status as the outputs callback does. */
typedef prt_status (*prt_homework_bake_texels_fn)(void* user, prt_scene* scene, const prt_bake_desc* desc,
                                                  const prt_texel_desc* texels, prt_transport** out);

typedef struct prt_homework_bake_desc {
  size_t size;
  /* The scene: the homework's prt.xml, or (scene_xml NULL) a mesh file and an environment (a
   * cube-map folder or a lat-long file), as prt_scene_load_mesh and prt_env_project_file read
   * them. One of the two forms, not both. */
  const char* scene_xml;
  const char* mesh;
  const char* env;
  /* The output folder, created when its parent exists (prt_output_set_create). NULL: the
   * cube-map folder for scene_xml (as the homework), else ".". */
  const char* output_dir;
  uint32_t set;               /* PRT_HOMEWORK_SET_* bits: which of the settings below are given */
  int order;                  /* highest band, 0..PRT_MAX_ORDER (always read; 0 is order 0), or
                                 PRT_ORDER_AUTO */
  /* Default: the xml's type; shadowed for mesh and env. */
  prt_transport_type type;
  /* Interreflected only (0..64; set for another type: PRT_ERROR_INVALID_ARGUMENT). Default: the
   * xml's bounce, else 1. */
  int bounces;
  /* Not for unshadowed, as sampler, estimator and seed (set for unshadowed:
   * PRT_ERROR_INVALID_ARGUMENT: its closed form casts no rays). Default: the xml's
   * PRTSampleCount, else prt_bake's 1024. */
  uint32_t samples;
  prt_sampler sampler;        /* default: the homework's stratified for the xml, else prt_bake's */
  prt_estimator estimator;    /* default: prt_bake's */
  uint64_t seed;              /* default 0 */
  float albedo[3];            /* default: the xml's <bsdf> albedo, else 1, 1, 1; each in [0, 1] */
  prt_cube_layout layout;     /* default: PRT_LAYOUT_GAMES202 for the xml, else PRT_LAYOUT_GL */
  prt_ldr_decode ldr;         /* default: PRT_LDR_GAMMA22 for the xml, else PRT_LDR_SRGB */
  prt_precision precision;    /* the light's projection (always read) */
  prt_precision transport_precision; /* the transport kernel's (always read) */
  prt_progress_fn progress;   /* as prt_bake_desc.progress (the bake stage) */
  void* progress_user;
  prt_homework_message_fn message; /* NULL: no messages */
  void* message_user;
  /* NULL, or 3 (order+1)^2 doubles: get the light's coefficients rgb[3k + c] (light.txt's). */
  double* light;
  /* 1: on success, the result's scene, transport and radiance are the bake's, handed to the
   * caller (who destroys them, the scene before its context). 0: they are destroyed. */
  int keep;
  /* Appended in 0.3 (an older caller's smaller size leaves them 0): */
  /* PRT_HOMEWORK_SET_TARGET_ERROR: prt_bake_desc.target_error, finite and > 0; not for
   * unshadowed, unless order is PRT_ORDER_AUTO (it then chooses the order only). With it, samples
   * is the per-vertex cap: when samples is not given, prt_bake's (not the xml's PRTSampleCount).
   * With PRT_ORDER_AUTO it also bounds the truncation error; the two are checked apart, each in
   * its own metric (docs/lighting.md section 4). */
  double target_error;
  /* PRT_HOMEWORK_SET_MIN_SAMPLES: prt_bake_desc.min_samples (>= 1), with target_error only (else
   * PRT_ERROR_INVALID_ARGUMENT, rejected = PRT_HOMEWORK_SET_MIN_SAMPLES). */
  uint32_t min_samples;
  /* 1: transport.prtt holds its error map (prt_transport_write_error_map); a bake that estimated
   * no standard errors is then PRT_ERROR_INVALID_ARGUMENT at PRT_HOMEWORK_STAGE_WRITE. 0: none,
   * the file as prt_transport_write writes it. */
  int error_map;
  prt_homework_outputs_fn outputs; /* NULL: no outputs of the caller's */
  void* outputs_user;
  /* The light's band window, as prt_project_desc.window and window_width (always read; default
   * none, the homework's numbers). With none, a light that rings below -1% of its maximum is a
   * PRT_HOMEWORK_MESSAGE_WARNING naming the window that would fix it. */
  prt_window window;
  double window_width;
  /* The reference order of the truncation error (1..PRT_MAX_ORDER): with PRT_ORDER_AUTO the
   * highest order chosen (0 = 16); with a fixed order below it, the error of that order is
   * measured too (prt_homework_bake_result.truncation_error; 0 = not measured). With
   * PRT_ORDER_AUTO, light (when not NULL) needs 3 (max_order+1)^2 doubles, of which the first
   * 3 (order+1)^2 are written. */
  int max_order;
  /* Appended after 0.3.0: */
  /* Non-zero: a texel bake (prt_bake_texels) of width x height with UV set uv_set and gutter
   * (prt_texel_desc's fields and defaults) instead of the per-vertex one: the files are then
   * light.txt and transport_texels.exr (radiance units, albedo applied;
   * prt_transport_write_exr); the outputs callback gets that texel transport as `radiance` and
   * NULL as `transport`. Order PRT_ORDER_AUTO samples the scene's vertices for its error. */
  uint32_t texel_width, texel_height;
  int uv_set;
  int gutter;
  /* The bake stage's prt_bake, replaced (NULL: prt_bake itself; not with texel_width unless
   * bake_texels is given, which then replaces prt_bake_texels and bake is unused). The
   * truncation sample (max_order) is still baked by prt_bake. */
  prt_homework_bake_fn bake;
  void* bake_user;
  /* The mesh's asset root, as prt_mesh_load_desc.asset_root (NULL: the mesh file's folder). */
  const char* asset_root;
  /* Appended after 0.3.0 (issue 25): prt_bake_desc.denoise (always read; PRT_DENOISE_OFF, 0, the default).
   * PRT_DENOISE_AUTO needs a shadowed bake with a sampler of independent replicates:
   * for scene_xml, whose default sampler is stratified, give sampler too. */
  prt_denoise denoise;
  /* Appended after 0.3.0 (issue 28): the bake stage's prt_bake_texels, replaced (NULL:
   * prt_bake_texels itself); unused without texel_width (so that one caller may give both
   * hooks). */
  prt_homework_bake_texels_fn bake_texels;
  void* bake_texels_user;
} prt_homework_bake_desc;

typedef struct prt_homework_bake_result {
  size_t size;                /* sizeof(prt_homework_bake_result), set by the caller */
  prt_homework_stage stage;   /* the stage reached; on failure, the one that failed */
  /* On PRT_ERROR_INVALID_ARGUMENT for a setting the type does not use: its PRT_HOMEWORK_SET_ bit
   * (bounces first, then samples, sampler, estimator, seed, target_error, min_samples; then
   * min_samples without target_error), so that a tool can name its own option; else 0. */
  uint32_t rejected;
  prt_transport_type type;    /* the type baked (known from PRT_HOMEWORK_STAGE_OUTPUT_DIR on) */
  int channels;               /* of the geometric transport: 1, or 3 (a coloured interreflection) */
  size_t vertex_count;        /* the scene's (from PRT_HOMEWORK_STAGE_BAKE on) */
  double bake_seconds;        /* the time prt_bake took */
  uint32_t files;             /* PRT_HOMEWORK_FILE_* bits of the files written */
  size_t warning_count;       /* the PRT_HOMEWORK_MESSAGE_WARNING messages (with or without a callback) */
  char output_dir[4096];      /* the folder written (from PRT_HOMEWORK_STAGE_OUTPUT_DIR on) */
  prt_scene* scene;           /* with desc->keep, on success: the committed scene; else NULL */
  prt_transport* transport;   /* ... the transport in PRT_UNITS_GEOMETRIC, as transport.txt */
  prt_transport* radiance;    /* ... with albedo applied, as transport.prtt */
  /* Appended in 0.3: */
  prt_bake_stats stats;       /* the bake's (prt_transport_stats of the geometric transport), from
                                 PRT_HOMEWORK_STAGE_BAKE's end on; zero before */
  int order;                  /* the order baked: desc->order, or the one PRT_ORDER_AUTO chose */
  /* The relative RMS error of the exit radiance sum_k L_k T_k of the sample's vertices at
   * `order` against max_order (light unwindowed, albedo 1; docs/lighting.md section 4); -1 when
   * not measured (a fixed order without a max_order above it). */
  double truncation_error;
  size_t truncation_vertices; /* the sample's vertices (0 when not measured) */
  double window_parameter;    /* the window's W (hann, lanczos), t (nonneg) or 0 (none) */
} prt_homework_bake_result;

/* Bakes the homework's way, all of what `prt bake` does: reads prt.xml (or takes mesh and env),
 * applies the settings given over the xml's and the defaults above, prepares the output folder
 * (before any work), projects the light, loads the mesh and commits it, bakes in
 * PRT_UNITS_GEOMETRIC, applies the albedo, and writes light.txt, transport.txt (one channel
 * only: a coloured interreflection has three, and the homework's format one) and transport.prtt
 * (radiance units; with its error map when desc->error_map is 1), and what desc->outputs stages,
 * into the folder as one set (prt_output_set): either all of them replace the old files or none
 * does. result (may be NULL) is always written, on failure too (zero but for
 * stage, rejected and what was known by then). ctx is required. */
PRT_API prt_status prt_homework_bake(prt_context* ctx, const prt_homework_bake_desc* desc,
                                     prt_homework_bake_result* result);

/* ---------------------------------------------------------------------------------------
 * The homework's bake as a job of named options: what `prt bake`, prt.homework.bake and
 * `python -m prt.distributed bake` run, so that each front end is only its spelling of the
 * options, and all print the same summary and report
 * ------------------------------------------------------------------------------------- */

/* How a job's messages name its options. */
typedef enum prt_homework_spelling {
  PRT_HOMEWORK_SPELLING_FIELDS = 0,  /* prt_homework_bake_desc.target_error (prt_homework_bake's) */
  PRT_HOMEWORK_SPELLING_FLAGS = 1,   /* --target-error, and SCENE.xml for the scene (`prt bake`) */
  PRT_HOMEWORK_SPELLING_KEYWORDS = 2 /* target_error (Python's keyword arguments) */
} prt_homework_spelling;

/* One option of the homework's bake (the table every front end builds its options from). */
typedef struct prt_homework_option_info {
  size_t size;
  const char* name;       /* "target_error": the keyword; the flag is "--target-error" */
  const char* field;      /* the prt_homework_bake_desc field(s) it corresponds to */
  char short_name;        /* a one-letter flag ('o', 'l'), or 0 */
  int positional;         /* 1: the CLI takes it as its positional argument (the scene) */
  const char* value_name; /* "N", "FILE", "L|auto", ...; NULL: a flag, which takes no value */
  const char* help;       /* one paragraph, as `prt bake --help` shows it */
} prt_homework_option_info;

/* The number of options, and option `index` (0 <= index < count). Static strings. */
PRT_API int prt_homework_option_count(void);
PRT_API prt_status prt_homework_option_get(int index, prt_homework_option_info* info);

typedef struct prt_homework_job prt_homework_job;

/* A job in ctx (which it borrows: destroy the job first). Its clock starts here: the report's
 * "seconds" is the time from here to writing the report. */
PRT_API prt_status prt_homework_job_create(prt_context* ctx, prt_homework_spelling spelling, prt_homework_job** out);
PRT_API void prt_homework_job_destroy(prt_homework_job* job);

/* Sets option `name` ("target_error" or "target-error") from its text: value NULL (or "true")
 * for a flag; numbers as in C; "auto" for order and bounces; "WxH" for texels; "R" or "R,G,B" for
 * albedo; enums by their names (type unshadowed|shadowed|interreflected, sampler, estimator
 * default|plain|cv, window, layout gl|games202, ldr srgb|gamma2.2|linear, precision float|double).
 * A bad value is PRT_ERROR_INVALID_ARGUMENT naming the option in the job's spelling
 * (prt_homework_job_rejected gives its name). Each option given overrides prt.xml's value and
 * the default, as PRT_HOMEWORK_SET_ bits do. */
PRT_API prt_status prt_homework_job_set(prt_homework_job* job, const char* name, const char* value);

/* The caller's hooks into a job's run: as prt_homework_bake_desc's progress, message, bake, keep
 * and bake_texels fields (zero: none). A job's bake hook is unused by a texel bake (option
 * texels) when bake_texels is given. */
typedef struct prt_homework_job_hooks {
  size_t size;
  prt_progress_fn progress;
  void* progress_user;
  prt_homework_message_fn message;
  void* message_user;
  prt_homework_bake_fn bake;
  void* bake_user;
  int keep;
  /* Appended after 0.3.0 (issue 28), as prt_homework_bake_desc.bake_texels: */
  prt_homework_bake_texels_fn bake_texels;
  void* bake_texels_user;
} prt_homework_job_hooks;

PRT_API prt_status prt_homework_job_set_hooks(prt_homework_job* job, const prt_homework_job_hooks* hooks);

/* Runs the bake as prt_homework_bake does, with the options set, and also writes the report
 * (option report: prt_homework_job_text's PRT_HOMEWORK_TEXT_REPORT) and the glTF asset (option
 * gltf: prt_transport_write_gltf) with the other outputs: into the same set when they are in the
 * output folder, else each into a set of its own (prepared before any work, committed right after
 * the bake's). result (may be NULL) as prt_homework_bake's. A job runs once. */
PRT_API prt_status prt_homework_job_run(prt_homework_job* job, prt_homework_bake_result* result);

/* The option the job's last failure names ("bounces", ...; the one whose value was refused, or
 * that the bake would not use), or NULL when it names none. Owned by the job. */
PRT_API const char* prt_homework_job_rejected(const prt_homework_job* job);

/* The light written (light.txt's rgb[3k + c]) after a successful run: *rgb (owned by the job) and
 * *order. */
PRT_API prt_status prt_homework_job_light(const prt_homework_job* job, const double** rgb, int* order);

/* The texts every front end prints after a run. */
typedef enum prt_homework_text {
  PRT_HOMEWORK_TEXT_SUMMARY = 0, /* "prt: shadowed order 2: estimated error 3.1e-03, 1.23 M rays, ..." */
  PRT_HOMEWORK_TEXT_WRITTEN = 1, /* "prt: wrote DIR/light.txt, DIR/transport.txt, DIR/transport.prtt" */
  PRT_HOMEWORK_TEXT_REPORT = 2   /* the report's JSON (docs/formats.md, "Bake report"), measured now */
} prt_homework_text;

/* Formats text `which` into buf (NUL terminated, no newline but the report's own), as
 * prt_light_format does: *length (may be NULL) gets the length; with buf NULL or capacity too
 * small only *length is set (PRT_ERROR_INVALID_ARGUMENT when buf is too small). */
PRT_API prt_status prt_homework_job_text(const prt_homework_job* job, prt_homework_text which, char* buf,
                                         size_t capacity, size_t* length);

#ifdef __cplusplus
}
#endif

#endif /* PRT_HOMEWORK_H */
