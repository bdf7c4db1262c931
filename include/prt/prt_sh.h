/*
 * prt/prt_sh.h - spherical harmonics on the host: evaluation and rotation
 *
 * Part of the C API: include prt.h, which includes every part in order.
 */
#ifndef PRT_SH_H
#define PRT_SH_H

#include "prt/prt_common.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---------------------------------------------------------------------------------------
 * Spherical harmonics on the host (double precision)
 * ------------------------------------------------------------------------------------- */

/* (order+1)^2, or 0 when order is outside [0, PRT_MAX_ORDER]. */
PRT_API int prt_sh_count(int order);

/* Evaluates all (order+1)^2 real SH basis functions at direction (x, y, z), which need not be
 * normalised but must be non-zero and finite, into out[k], k = l(l+1)+m. */
PRT_API prt_status prt_sh_eval(int order, double x, double y, double z, double* out);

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

#ifdef __cplusplus
}
#endif

#endif /* PRT_SH_H */
