/*
 * prt.h - Precomputed Radiance Transfer baker, C API.
 *
 * Threads: a prt_context, with the scenes made in it, may be used by one thread at a time;
 * create one context per thread for parallel work (contexts share no mutable state).
 * Transports are plain data once baked. Functions that take no context (prt_sh_eval,
 * prt_sh_rotate, prt_version, ...) are reentrant.
 *
 * Conventions (SH basis, index k = l(l+1)+m, cube-map layouts, lat-long mapping, pixel
 * decoding): docs/conventions.md. "Order" L is the highest SH band, as in the GAMES202
 * homework: order L has (L+1)^2 coefficients (Direct3D's "order" is L+1).
 *
 * Every call that can fail returns a prt_status; on failure the context (or, where there is
 * no context, the calling thread) keeps a message with the detail: the OpenCL call and its
 * code, the kernel build log, the file and pixel of a bad input. Read it with
 * prt_last_error(). Descriptor structs start with `size_t size` (set it to sizeof the struct);
 * every other field zero means its default, so `prt_context_desc d = { sizeof d };` is valid.
 *
 * Descriptor sizes: new fields are only ever appended to a struct, so a caller compiled against
 * an older prt.h passes its own, smaller sizeof and still works. Any `size` from sizeof(size_t)
 * up to this header's sizeof that ends on a field boundary (the start or end of a field, or the
 * struct's sizeof) is accepted: the library reads min(size, sizeof) bytes into a zeroed struct,
 * so the fields the caller lacks have their defaults; into out-structs (prt_device_info,
 * prt_scene_data, prt_transport_info, prt_homework_scene) it writes only the fields within
 * `size` and never past `size` bytes. A size below sizeof(size_t), one that cuts a field, or
 * one above this header's sizeof (a caller newer than the library) is
 * PRT_ERROR_INVALID_ARGUMENT naming the struct.
 *
 * Versions: prt_version() and PRT_VERSION_* are CMake's project(VERSION), the one place of the
 * version. "Appended in 0.3" marks what 0.3.0 added to a struct; "appended after 0.3.0" what this
 * tree adds since, which the next release (0.4.0) ships.
 *
 * The homework's files and bake (prt.xml, transport.txt, prt_homework_bake and its jobs) are
 * prt_homework.h's, a client of this header: include it for them (this header does not).
 */
#ifndef PRT_H
#define PRT_H

#include <stddef.h>
#include <stdint.h>

#include "prt_version.h" /* PRT_VERSION_MAJOR, _MINOR, _PATCH (generated from CMakeLists.txt) */

#if defined(_WIN32)
#  if defined(PRT_BUILDING_LIBRARY)
#    define PRT_API __declspec(dllexport)
#  else
#    define PRT_API __declspec(dllimport)
#  endif
#else
#  define PRT_API __attribute__((visibility("default")))
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* The version as one number, major*10000 + minor*100 + patch. */
#define PRT_VERSION_NUMBER (PRT_VERSION_MAJOR * 10000 + PRT_VERSION_MINOR * 100 + PRT_VERSION_PATCH)

/* The highest SH order any call accepts. Chosen from measurement (tests/test_kernel_sh.cpp,
 * tests/test_sh_basis.cpp): up to this order the double recurrence stays within 1e-13 of an
 * independent oracle, and the kernels' float basis within 1.2e-4 absolute of it (6.5e-6 at
 * order 16, 1.8e-5 at order 32); PRT_PRECISION_DOUBLE keeps the kernels within 1e-12. */
#define PRT_MAX_ORDER 64

/* Status codes. The values are stable: new codes are only ever appended. */
typedef enum prt_status {
  PRT_OK = 0,
  PRT_ERROR_INVALID_ARGUMENT = 1, /* NULL where a value is required, a value out of range */
  PRT_ERROR_OUT_OF_MEMORY = 2,    /* host or device allocation failed */
  PRT_ERROR_IO = 3,               /* a file could not be opened, read or written */
  PRT_ERROR_BAD_INPUT = 4,        /* a file or buffer has malformed content (bad pixel, size) */
  PRT_ERROR_UNSUPPORTED = 5,      /* a format, option or device capability that is not supported */
  PRT_ERROR_DEVICE = 6,           /* a compute-device call failed (OpenCL), or no device matched */
  PRT_ERROR_KERNEL_BUILD = 7,     /* the kernel program failed to build; the message has the log */
  PRT_ERROR_EMBREE = 8,           /* Embree reported an error */
  PRT_ERROR_CANCELLED = 9,        /* a progress callback asked to stop */
  PRT_ERROR_OVERFLOW = 10,        /* a size computation would overflow */
  PRT_ERROR_INTERNAL = 11         /* a bug in prt: please report it with the message */
} prt_status;

/* The static name of a status ("PRT_ERROR_IO", ...); "PRT_UNKNOWN_STATUS" for other values. */
PRT_API const char* prt_status_string(prt_status status);

/* The library's version, "major.minor.patch". Static storage. */
PRT_API const char* prt_version(void);

typedef struct prt_context prt_context;

/* ---------------------------------------------------------------------------------------
 * Devices
 * ------------------------------------------------------------------------------------- */

typedef struct prt_device_info {
  size_t size;           /* sizeof(prt_device_info), set by the caller */
  int platform_index;    /* OpenCL platform index; -1 for the host engine */
  int device_index;      /* device index within its platform; -1 for the host engine */
  int is_cpu;            /* 1 for CL_DEVICE_TYPE_CPU and for the host engine */
  int has_fp64;          /* 1 when the device supports cl_khr_fp64 (always for the host engine) */
  int compute_units;
  char platform_name[128];
  char device_name[128];
  char device_version[64];
} prt_device_info;

/* The number of OpenCL devices over all platforms (0 when there is no OpenCL runtime). */
PRT_API prt_status prt_device_count(int* count);

/* Information on device number `index` (0 <= index < count, platforms in order). */
PRT_API prt_status prt_device_get(int index, prt_device_info* info);

/* ---------------------------------------------------------------------------------------
 * Context
 * ------------------------------------------------------------------------------------- */

typedef struct prt_context_desc {
  size_t size;
  /* Which compute device to use. NULL: the PRT_DEVICE environment variable, and when that is
   * unset or empty, the first CPU OpenCL device (PoCL), else the first device of any type.
   * Accepted forms: "cpu", "gpu", "P:D" (platform and device indices, as `prt info` lists
   * them), or a case-insensitive substring of "platform name / device name"; or "host": prt's
   * host reference engine (plain C++ in double, needs no OpenCL; platform "prt", device "host
   * reference engine", indices -1). The host engine is never chosen unless named. */
  const char* device;
  /* Number of host threads for Embree; 0 = all cores. */
  int threads;
} prt_context_desc;

/* Creates a context and its Embree device. desc may be NULL for all defaults. A device named by
 * desc->device or PRT_DEVICE must exist (else PRT_ERROR_DEVICE); otherwise the OpenCL device is
 * looked for, and the kernel program (embedded in the library) built, only when the first call
 * needs them. The calls that need an OpenCL device: the projections (prt_env_project_cube,
 * _latlong, _file), prt_bake of shadowed or interreflected transport (or of unshadowed with
 * monte_carlo_unshadowed), and prt_context_device. Everything else runs without one: unshadowed
 * transport by its closed form, scenes, reading and writing files, rotation. Without a usable
 * device those calls return PRT_ERROR_DEVICE, naming what is missing (an ICD, a writable PoCL
 * kernel cache, the linker PoCL runs) and the package or setting that brings it. On failure *out
 * is NULL and prt_last_error(NULL) says why. */
PRT_API prt_status prt_context_create(const prt_context_desc* desc, prt_context** out);

/* Destroys a context and everything it owns. NULL is a no-op. */
PRT_API void prt_context_destroy(prt_context* ctx);

/* The last error's message for ctx, or for the calling thread when ctx is NULL (errors of
 * calls that had no valid context). "" when the last call succeeded. Valid until the next
 * call on the same context or thread. */
PRT_API const char* prt_last_error(const prt_context* ctx);

/* The selected device, as prt_device_get describes it. */
PRT_API prt_status prt_context_device(const prt_context* ctx, prt_device_info* info);

/* What the last call on ctx found suspicious but not wrong, in order (a lat-long image that is
 * not twice as wide as high: projected as given). Cleared as each call on ctx starts; these
 * two calls do not clear them. The message is owned by ctx, valid until its next call. */
PRT_API prt_status prt_context_warning_count(const prt_context* ctx, size_t* count);
PRT_API prt_status prt_context_warning(const prt_context* ctx, size_t index, const char** message);

/* What a warning is about, so that a caller acts on it without reading its text. The values are
 * stable: new kinds are only ever appended. */
typedef enum prt_warning_kind {
  PRT_WARNING_OTHER = 0,
  PRT_WARNING_RINGING = 1,      /* the light's reconstruction dips below -1% of its maximum (a window
                                   would fix it: prt_project_desc.window) */
  PRT_WARNING_IMAGE = 2,        /* an image projected as given that looks wrong (a lat-long not 2:1) */
  PRT_WARNING_TARGET_ERROR = 3, /* a bake's target_error not reached within its caps */
  PRT_WARNING_PILOT = 4,        /* an adaptive bake's pilot too small to see every occluder */
  PRT_WARNING_RAY_OFFSET = 5,   /* the ray offset is large or small against the scene's size */
  PRT_WARNING_TEXELS = 6        /* a texel bake's atlas: overlapping charts, corners without UVs */
} prt_warning_kind;

/* The kind of warning number `index` (as prt_context_warning). */
PRT_API prt_status prt_context_warning_kind(const prt_context* ctx, size_t index, prt_warning_kind* kind);

/* ---------------------------------------------------------------------------------------
 * Spherical harmonics on the host (double precision)
 * ------------------------------------------------------------------------------------- */

/* (order+1)^2, or 0 when order is outside [0, PRT_MAX_ORDER]. */
PRT_API int prt_sh_count(int order);

/* Evaluates all (order+1)^2 real SH basis functions at direction (x, y, z), which need not be
 * normalised but must be non-zero and finite, into out[k], k = l(l+1)+m. */
PRT_API prt_status prt_sh_eval(int order, double x, double y, double z, double* out);

/* ---------------------------------------------------------------------------------------
 * Environment lighting
 * ------------------------------------------------------------------------------------- */

/* Cube-map face order, for arrays of six faces. */
typedef enum prt_face {
  PRT_FACE_POSX = 0,
  PRT_FACE_NEGX = 1,
  PRT_FACE_POSY = 2,
  PRT_FACE_NEGY = 3,
  PRT_FACE_POSZ = 4,
  PRT_FACE_NEGZ = 5
} prt_face;

/* How face pixels map to directions (docs/conventions.md §2.1). */
typedef enum prt_cube_layout {
  PRT_LAYOUT_GL = 0,      /* OpenGL/Direct3D cube-map table (default) */
  PRT_LAYOUT_GAMES202 = 1 /* the GAMES202 homework skeleton's cubemapFaceDirections */
} prt_cube_layout;

/* How 8-bit (and 16-bit PNG) pixels decode to linear radiance (§2.3). HDR files ignore it. */
typedef enum prt_ldr_decode {
  PRT_LDR_SRGB = 0,    /* the sRGB transfer curve (default) */
  PRT_LDR_GAMMA22 = 1, /* (c/255)^2.2, what the homework's stbi_loadf does */
  PRT_LDR_LINEAR = 2   /* c/255 */
} prt_ldr_decode;

/* The table the library decodes LDR pixels with (PNG and JPEG files, glTF baseColorTextures):
 * out[code] = the linear float of code value `code` under `ldr`, code / (2^bits - 1) through the
 * curve in double, rounded to float. bits 8 gives 256 values, 16 (16-bit PNG) 65536; count is
 * out's size, at least that. A 1-pixel image of a code decodes to exactly out[code]. An unknown
 * ldr, bits other than 8 or 16, a NULL out or a count too small is PRT_ERROR_INVALID_ARGUMENT.
 * No context. */
PRT_API prt_status prt_ldr_decode_table(prt_ldr_decode ldr, int bits, float* out, size_t count);

/* Floating-point type of the SH evaluation inside the kernels. Sums are always accumulated in
 * double when the device has fp64 (compensated float otherwise). The host engine evaluates and
 * sums in double for both. */
typedef enum prt_precision {
  PRT_PRECISION_FLOAT = 0, /* default */
  PRT_PRECISION_DOUBLE = 1 /* needs a device with cl_khr_fp64 */
} prt_precision;

/* A view on caller-owned linear float pixels, row 0 at the top. */
typedef struct prt_image {
  const float* pixels;
  int width;
  int height;
  int channels;      /* 1 (grey), 3 (RGB) or 4 (RGBA; alpha is ignored) */
  size_t row_stride; /* bytes between rows; 0 = width * channels * sizeof(float) */
} prt_image;

/* A band window applied to the projected light, L_lm -> w_l L_lm (docs/lighting.md). w_0 = 1:
 * no window changes L00. */
typedef enum prt_window {
  PRT_WINDOW_NONE = 0,    /* w_l = 1 (default): the plain projection */
  PRT_WINDOW_HANN = 1,    /* w_l = (1 + cos(pi l/(W+1)))/2, l <= W; else 0 */
  PRT_WINDOW_LANCZOS = 2, /* w_l = sin(x)/x, x = pi l/(W+1), l <= W; else 0 */
  PRT_WINDOW_NONNEG = 3   /* w_l = exp(-t l(l+1)) with the smallest t that leaves the light
                             non-negative on the check grid (8(L+1) x 16(L+1) directions, poles
                             included) to within 1e-6 of its maximum, per channel */
} prt_window;

typedef struct prt_project_desc {
  size_t size;
  int order;               /* highest band, 0..PRT_MAX_ORDER; note that 0 is order 0 */
  prt_cube_layout layout;  /* cube maps only */
  prt_ldr_decode ldr;      /* files only */
  prt_precision precision;
  prt_window window;       /* default none. With none, a light whose reconstruction dips below
                              -1% of its maximum (ringing) leaves a context warning */
  double window_width;     /* hann and lanczos: W (0 = the order); must be 0 otherwise */
} prt_project_desc;

/* Projects six cube faces (indexed by prt_face, square and equal) onto SH:
 * out[3*k + c] = integral of L_c(w) Y_k(w) dw, c = 0,1,2 (R,G,B; grey images give three
 * equal channels). out has 3*(order+1)^2 doubles. NaN or Inf pixels are an error naming the
 * face and pixel; negative values count as 0. */
PRT_API prt_status prt_env_project_cube(prt_context* ctx, const prt_image faces[6],
                                        const prt_project_desc* desc, double* out);

/* Projects a lat-long (equirectangular) image (§2.2), as prt_env_project_cube. */
PRT_API prt_status prt_env_project_latlong(prt_context* ctx, const prt_image* image,
                                           const prt_project_desc* desc, double* out);

/* Projects an environment from a file: a folder holding posx negx posy negy posz negz (each
 * .jpg .png .hdr or .exr) as a cube map, or one .exr/.hdr/.png/.jpg file as a lat-long.
 * Errors name the file, and for bad pixels the pixel. */
PRT_API prt_status prt_env_project_file(prt_context* ctx, const char* path,
                                        const prt_project_desc* desc, double* out);

/* Applies a window to light (3*(order+1)^2 values light[3*k + c], in place), as the projections
 * do for prt_project_desc.window. weights (order+1 values, may be NULL) get w_0..w_order;
 * *parameter (may be NULL) gets W (hann, lanczos), t (nonneg) or 0 (none). width as
 * prt_project_desc.window_width. With PRT_WINDOW_NONE the light is left as it is and the ringing
 * warning, if any, is left in ctx's warnings. */
PRT_API prt_status prt_light_window(prt_context* ctx, int order, prt_window window, double width,
                                    double* light, double* weights, double* parameter);

/* The smallest and largest value of the light's reconstruction sum_k L_k Y_k over the window
 * check grid (prt_window), per channel: min[c], max[c]. No context. */
PRT_API prt_status prt_light_range(int order, const double* light, double min[3], double max[3]);

/* The light's energy per band: energy[3*l + c] = sum_m L_lm^2 and, for a diffuse receiver,
 * irradiance[3*l + c] = sum_m (A_l L_lm)^2, A_l the clamped-cosine weights (zero for odd
 * l >= 3); l = 0..order. Either output may be NULL. No context. */
PRT_API prt_status prt_light_bands(int order, const double* light, double* energy, double* irradiance);


/* ---------------------------------------------------------------------------------------
 * Scenes: meshes traced by Embree
 * ------------------------------------------------------------------------------------- */

typedef struct prt_scene prt_scene;

/* Creates an empty scene in ctx. The scene must be destroyed before its context. */
PRT_API prt_status prt_scene_create(prt_context* ctx, prt_scene** out);

/* Destroys a scene. NULL is a no-op. */
PRT_API void prt_scene_destroy(prt_scene* scene);

/* A triangle mesh in caller memory (copied by prt_scene_add_mesh). Strides are in bytes,
 * multiples of 4 and at least 12; 0 means packed (3 floats). */
typedef struct prt_mesh_desc {
  size_t size;
  const float* positions; /* vertex_count x 3, required, finite */
  size_t position_stride;
  const float* normals;   /* vertex_count x 3, non-zero (renormalised unless unit within
                             1e-6); NULL: area-weighted from the triangles */
  size_t normal_stride;
  const float* albedo;    /* vertex_count x 3 linear RGB in [0, 1]; NULL: the bake's albedo */
  size_t albedo_stride;
  size_t vertex_count;
  const uint32_t* indices; /* triangle_count x 3, each < vertex_count */
  size_t triangle_count;
  /* Appended after 0.3.0 (an older caller's smaller size leaves them 0): */
  const float* uv;         /* vertex_count x 2 texture coordinates (u, v), v up (OBJ's; glTF's
                              v is 1 - this), finite: UV set 0 of a texel bake; NULL: none */
  size_t uv_stride;        /* bytes, a multiple of 4, at least 8; 0 = packed (2 floats) */
} prt_mesh_desc;

/* Adds a mesh; its vertices follow those of earlier meshes (*first_vertex, may be NULL, gets
 * the index of its first one). Meshes occlude each other. A triangle is degenerate when two of
 * its indices are equal or its area is <= 1e-12 d^2, d the diagonal of the bounding box of the
 * vertices the triangles use; the rule is the same for mesh files (prt_scene_load_mesh).
 * Degenerate triangles are kept in the corners (prt_scene_data) but never traced, with a scene
 * warning; a mesh with no other triangle is PRT_ERROR_BAD_INPUT. */
PRT_API prt_status prt_scene_add_mesh(prt_scene* scene, const prt_mesh_desc* mesh,
                                      uint32_t* first_vertex);

/* Loads a mesh file (.obj .ply .off .stl .gltf .glb; docs/conventions.md section 5 has the vertex
 * identity rule and the vertex order) and adds it as prt_scene_add_mesh does. The file's
 * vertices come first, in file order: file vertex i is vertex *first_vertex + i, always
 * (vertices on no face included; two file vertices are never merged, even when identical);
 * vertices split off a file vertex (a second normal or albedo) follow, in order of first use in
 * the faces. The files it names are read only inside its own folder (prt_mesh_load_desc). */
PRT_API prt_status prt_scene_load_mesh(prt_scene* scene, const char* path, uint32_t* first_vertex);

/* Options of prt_scene_load_mesh_with. */
typedef struct prt_mesh_load_desc {
  size_t size;
  /* The folder the files a mesh file names (a glTF's buffer and image URIs, an OBJ's mtllib)
   * must resolve inside, after percent-decoding and normalising, through symlinks (absolute
   * paths and schemes other than data: are refused everywhere; docs/reliability.md section 11).
   * NULL or "": the mesh file's own folder. A wider folder is for trusted pipelines; it must
   * exist (else PRT_ERROR_IO). A reference outside is PRT_ERROR_BAD_INPUT naming its URI. */
  const char* asset_root;
} prt_mesh_load_desc;

/* prt_scene_load_mesh with options; desc may be NULL (the defaults: prt_scene_load_mesh). */
PRT_API prt_status prt_scene_load_mesh_with(prt_scene* scene, const char* path, const prt_mesh_load_desc* desc,
                                            uint32_t* first_vertex);

/* Builds the Embree BVH. Call after the last mesh and before baking. */
PRT_API prt_status prt_scene_commit(prt_scene* scene);

/* The number of vertices over all meshes: the rows of a bake. */
PRT_API prt_status prt_scene_vertex_count(const prt_scene* scene, size_t* count);

/* A read-only view of a scene's flattened data, owned by the scene (valid until it is
 * destroyed or a mesh is added): what a renderer needs to draw a bake. */
typedef struct prt_scene_data {
  size_t size;
  size_t vertex_count;
  const float* positions;     /* vertex_count x 3 */
  const float* normals;       /* vertex_count x 3, unit */
  const float* albedo;        /* vertex_count x 3; 0 where has_albedo is 0 */
  const uint8_t* has_albedo;  /* vertex_count: 1 where the mesh gave the vertex an albedo */
  size_t triangle_count;      /* the traced (non-degenerate) triangles */
  const uint32_t* triangles;  /* triangle_count x 3 */
  size_t corner_triangle_count; /* every triangle as given or as in the files, in order */
  const uint32_t* corners;    /* corner_triangle_count x 3 (transport.txt's corner order) */
  /* Appended after 0.3.0: */
  const float* corner_uv0;    /* corner_triangle_count x 3 x 2: each corner's UV set 0 (v up),
                                 NaN for a corner without; NULL when no mesh has set 0 */
  const float* corner_uv1;    /* the same for UV set 1 (glTF TEXCOORD_1) */
} prt_scene_data;

PRT_API prt_status prt_scene_get_data(const prt_scene* scene, prt_scene_data* out);

/* What loading or adding meshes dropped or repaired without failing, in order, each starting
 * with the file path (or "prt_mesh_desc"): a material library not found ("no albedo"), faces
 * without a material colour, degenerate triangles not traced, vertices on no face, normals
 * computed where the file had bad ones. Not errors: the bake goes on; a tool should show them.
 * prt_scene_warning's *message is owned by the scene, valid until it is destroyed or a mesh is
 * added; index >= the count is PRT_ERROR_INVALID_ARGUMENT. */
PRT_API prt_status prt_scene_warning_count(const prt_scene* scene, size_t* count);
PRT_API prt_status prt_scene_warning(const prt_scene* scene, size_t index, const char** message);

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

/* The transports of consecutive vertex ranges of one bake, in order, as one: data and std_error
 * concatenated (the whole bake's bytes when the ranges cover it), the stats added up (vertices,
 * exact_vertices, rays, bake_seconds: the parts' time, not the wall time), samples min, max and
 * mean over them, estimated_error from the joined std_error (the whole bake's to float
 * rounding), bounces and passes the most of any part, bounce_tail -1 for more than one part.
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
  double estimated_error;    /* relative RMS error of the transport, sqrt(sum var)/sqrt(sum T^2);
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

/* Writes the binary transport file (docs/formats.md), by the output rule below. */
PRT_API prt_status prt_transport_write(prt_context* ctx, const prt_transport* t, const char* path);

/* Writes the binary transport file with its error map (docs/formats.md: flags bit 0, then the
 * standard error of each value after the data), by the output rule below, as prt_transport_write
 * does otherwise. prt_transport_read of it gives std_error back (prt_transport_info) and
 * prt_bake_stats.estimated_error recomputed from it. A transport without std_error (NULL in
 * prt_transport_info), or read from a version 1 file, is PRT_ERROR_INVALID_ARGUMENT. */
PRT_API prt_status prt_transport_write_error_map(prt_context* ctx, const prt_transport* t, const char* path);

/* Writes the bake inside a glTF 2.0 asset (docs/formats.md, "glTF output"), by the output rule
 * below: a binary .glb when path ends in .glb (for a temporary of prt_output_set_stage, when its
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

/* Reads a binary transport file; every field is validated. */
PRT_API prt_status prt_transport_read(prt_context* ctx, const char* path, prt_transport** out);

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
 * No traced triangle with UVs is PRT_ERROR_BAD_INPUT. */
PRT_API prt_status prt_bake_texels(prt_scene* scene, const prt_bake_desc* desc, const prt_texel_desc* texels,
                                   prt_transport** out);

/* Writes a texel bake as an OpenEXR image (docs/formats.md, "Texel transport"), by the output
 * rule below: FLOAT channels T0..T{k-1} (one channel) or R.T0.., G.T0.., B.T0.. (three), and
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

/* ---------------------------------------------------------------------------------------
 * Writing outputs (docs/reliability.md section 10)
 *
 * Every call here that writes a file (prt_light_write, prt_transport_write,
 * prt_transport_write_homework) follows one rule. A regular file, or a path that does not exist
 * yet, is replaced atomically: the bytes go to a temporary file beside it (NAME.prt-tmp.PID.N),
 * which is synced and renamed onto it, so readers see the old file or the new one. Symbolic links
 * are followed: the link's final target is replaced and the link stays. This process's own
 * descriptors (/dev/stdout, /dev/stderr, /dev/fd/N, /proc/self/fd/N) are written to directly,
 * and so is anything else that is not a regular file (a character device such as /dev/null, a
 * FIFO). Every write, sync and close is checked (PRT_ERROR_IO naming the path: a full disk,
 * /dev/full). On failure a replaced file is left as it was and the temporary is removed; writers
 * also remove the temporaries of processes that no longer exist from the folder they write in.
 * ------------------------------------------------------------------------------------- */

/* A set of files that replace their old versions together (a bake's light.txt, transport.txt
 * and transport.prtt): write each to the path prt_output_set_stage gives, then commit. */
typedef struct prt_output_set prt_output_set;

/* Prepares the output folder `dir`: creates it when its parent exists (one level, as mkdir),
 * then checks that files can be created and renamed in it, so that a folder that cannot take
 * the outputs fails now, before any work (PRT_ERROR_IO naming the folder and the reason). ctx
 * may be NULL (the calling thread then keeps the message). */
PRT_API prt_status prt_output_set_create(prt_context* ctx, const char* dir, prt_output_set** out);

/* The temporary path to write output `name` (a file name in the folder, no '/') to, owned by the
 * set. At most 64 names. */
PRT_API prt_status prt_output_set_stage(prt_output_set* set, const char* name, const char** path);

/* Moves every staged file onto its name, under an advisory lock on the folder (flock on the
 * folder itself) so that concurrent commits into one folder serialise: the folder then holds the
 * whole set of one run. SIGINT, SIGTERM and SIGHUP are held back until the moves are done. If a
 * move fails, the files this commit already replaced are put back (from hard-link backups) and
 * PRT_ERROR_IO is returned: an existing file is replaced only together with the whole set. */
PRT_API prt_status prt_output_set_commit(prt_output_set* set);

/* Destroys a set; the staged files of a set that was not committed are removed (a failed run
 * replaces nothing). NULL is a no-op. */
PRT_API void prt_output_set_destroy(prt_output_set* set);

/* Removes every temporary file this process's writers and output sets hold at the moment.
 * Async-signal-safe: a SIGINT/SIGTERM handler calls it before _exit, so that an interrupted
 * write leaves nothing behind. (SIGKILL cannot be handled: the next write into that folder
 * removes what a dead process left.) */
PRT_API void prt_remove_temporaries(void);

/* A file written by the rule above, streamed: prt_output_write calls produce(user, stream) once,
 * which writes the bytes with prt_output_stream_write (buffered, in any pieces) and returns
 * PRT_OK, and then the file is synced and moved onto path. Any other status (or a failed
 * stream write, whose message is ctx's) leaves the old file as it was and is returned. */
typedef struct prt_output_stream prt_output_stream;
typedef prt_status (*prt_output_fn)(void* user, prt_output_stream* stream);
PRT_API prt_status prt_output_write(prt_context* ctx, const char* path, prt_output_fn produce, void* user);
PRT_API prt_status prt_output_stream_write(prt_output_stream* stream, const void* bytes, size_t size);

/* ---------------------------------------------------------------------------------------
 * Rotating SH coefficients (docs/rotation.md)
 *
 * A rotation is a 3x3 matrix of doubles, row-major (rotation[3*i + j] = row i, column j),
 * acting on column vectors: w' = R w, world axes (conventions §1). It must be orthonormal with
 * determinant +1 within 1e-6 (max |R R^T - I| <= 1e-6 and |det R - 1| <= 1e-6), else
 * PRT_ERROR_INVALID_ARGUMENT with the deviation in the message; within that tolerance it is
 * replaced by its nearest rotation (polar decomposition), so a float-accurate matrix still gives
 * an orthogonal SH rotation. Rotating an environment by R gives L'(w) = L(R^-1 w): what was seen
 * in direction w is seen in direction R w. Its coefficients are L' = M(R) L, where M(R) is the
 * block-diagonal matrix with Y(R w) = M(R) Y(w), computed exactly (up to rounding) by the
 * Ivanic-Ruedenberg recurrence in double.
 * ------------------------------------------------------------------------------------- */

/* The right-handed rotation by `degrees` about the axis (x, y, z) (any non-zero finite length;
 * counterclockwise seen from the axis' tip), by Rodrigues' formula, into out[9] as above. Sines
 * and cosines are exact at multiples of 90 degrees: 90 about +x maps +z to -y exactly. */
PRT_API prt_status prt_rotation_axis_angle(double x, double y, double z, double degrees, double out[9]);

/* The number of doubles prt_sh_rotation_matrix writes for `order`: sum over l = 0..order of
 * (2l+1)^2 = (order+1)(2 order+1)(2 order+3)/3 (366145 at order 64); 0 when order is outside
 * [0, PRT_MAX_ORDER]. */
PRT_API int prt_sh_rotation_size(int order);

/* M(R) for bands 0..order as packed band blocks: band l's (2l+1) x (2l+1) block, row-major,
 * starts at out[l(2l-1)(2l+1)/3], and its entry (m, m') (m, m' = -l..l) is at
 * out[l(2l-1)(2l+1)/3 + (m+l)(2l+1) + (m'+l)]. Rotated coefficients of band l are
 * L'_lm = sum over m' of M_l[m][m'] L_lm'. out has prt_sh_rotation_size(order) doubles. */
PRT_API prt_status prt_sh_rotation_matrix(int order, const double rotation[9], double* out);

/* Rotates `channels` interleaved coefficient vectors of `order` (in[channels*k + c], k = l(l+1)+m,
 * as the light arrays rgb[3k + c] with channels = 3) by R: out = M(R) in, per channel. in == out
 * is allowed (rotation in place); other overlaps are not. channels >= 1. */
PRT_API prt_status prt_sh_rotate(int order, int channels, const double rotation[9], const double* in,
                                 double* out);

/* Formats the homework's light.txt for coefficients rgb[3k + c] of `order` into buf (NUL
 * terminated). *length (may be NULL) gets the text's length without the NUL; with buf NULL or
 * capacity too small, only *length is set (PRT_ERROR_INVALID_ARGUMENT when buf is too small). */
PRT_API prt_status prt_light_format(const double* rgb, int order, char* buf, size_t capacity,
                                    size_t* length);

/* Writes the homework's light.txt for coefficients rgb[3k + c] of `order`, by the output rule
 * below. */
PRT_API prt_status prt_light_write(prt_context* ctx, const double* rgb, int order, const char* path);

/* Reads the homework's light.txt (conventions §4; what prt_light_write writes): (L+1)^2 lines of
 * "r g b", L <= PRT_MAX_ORDER. *order (required) gets L. rgb gets rgb[3k + c], which needs
 * 3(L+1)^2 doubles: with rgb NULL only *order is set; with capacity (in doubles) too small,
 * *order is set and PRT_ERROR_INVALID_ARGUMENT is returned (3 (PRT_MAX_ORDER+1)^2 always
 * suffices). Errors name the file and line (PRT_ERROR_IO, PRT_ERROR_BAD_INPUT). ctx may be NULL:
 * the message is then the calling thread's, as for every call here that takes a context only
 * for its error message. */
PRT_API prt_status prt_light_read(prt_context* ctx, const char* path, double* rgb, size_t capacity,
                                  int* order);

#ifdef __cplusplus
}
#endif

#endif /* PRT_H */
