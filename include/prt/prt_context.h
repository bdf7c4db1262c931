/*
 * prt/prt_context.h - devices, contexts, their errors and warnings
 *
 * Part of the C API: include prt.h, which includes every part in order.
 */
#ifndef PRT_CONTEXT_H
#define PRT_CONTEXT_H

#include "prt/prt_common.h"

#ifdef __cplusplus
extern "C" {
#endif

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

#ifdef __cplusplus
}
#endif

#endif /* PRT_CONTEXT_H */
