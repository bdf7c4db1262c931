/*
 * prt/prt_common.h - what every part of the C API shares: the export macro, the version,
 * PRT_MAX_ORDER, the status codes and the context handle.
 *
 * Part of the C API: include prt.h, which includes every part in order.
 */
#ifndef PRT_COMMON_H
#define PRT_COMMON_H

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

#ifdef __cplusplus
}
#endif

#endif /* PRT_COMMON_H */
