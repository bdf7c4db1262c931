/*
 * prt/prt_light.h - environment lighting: projection onto SH, band windows, light.txt
 *
 * Part of the C API: include prt.h, which includes every part in order.
 */
#ifndef PRT_LIGHT_H
#define PRT_LIGHT_H

#include "prt/prt_context.h"

#ifdef __cplusplus
extern "C" {
#endif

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
 * The homework's light.txt (conventions section 4), by the output rule (prt/prt_output.h)
 * ------------------------------------------------------------------------------------- */

/* Formats the homework's light.txt for coefficients rgb[3k + c] of `order` into buf (NUL
 * terminated). *length (may be NULL) gets the text's length without the NUL; with buf NULL or
 * capacity too small, only *length is set (PRT_ERROR_INVALID_ARGUMENT when buf is too small). */
PRT_API prt_status prt_light_format(const double* rgb, int order, char* buf, size_t capacity,
                                    size_t* length);

/* Writes the homework's light.txt for coefficients rgb[3k + c] of `order`, by the output rule
 * (prt/prt_output.h). */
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

#endif /* PRT_LIGHT_H */
