// Rotating real SH coefficient vectors (docs/rotation.md), on the host, in double.
//
// A rotation is a 3x3 matrix R, row-major (R[3*i + j]), acting on column vectors (w' = R w).
// Its SH representation M(R) is the block-diagonal matrix with Y(R w) = M(R) Y(w) for the basis
// of conventions §1 (Condon-Shortley phase). Rotating an environment by R, L'(w) = L(R^-1 w),
// maps its coefficients L to M(R) L.
//
// M(R) is stored as packed band blocks: for l = 0..order the (2l+1) x (2l+1) row-major block of
// band l starts at sh_rotation_offset(l); entry (m, m') of band l is at
// sh_rotation_offset(l) + (m + l)(2l + 1) + (m' + l).
//
// Two implementations:
//  - sh_rotation_ir: the Ivanic-Ruedenberg recurrence (J. Ivanic, K. Ruedenberg, "Rotation
//    matrices for real spherical harmonics. Direct determination by recursion", J. Phys. Chem.
//    100 (1996) 6342-6347, with the corrections of J. Phys. Chem. A 102 (1998) 9099-9100), band
//    l from band 1 and band l-1, at every order. Exact up to rounding.
//  - sh_rotation_band_projection: the GAMES202 homework's projection method for bands 1 and 2,
//    M_l = S A^-1 with A = [Y_l(n_i)], S = [Y_l(R n_i)] for 2l+1 fixed directions n_i. Used by
//    the tests as an independent check of the recurrence.
#pragma once

#include <cstddef>

namespace prt {

// The doubles of the packed blocks of bands 0..order: sum of (2l+1)^2 = (L+1)(2L+1)(2L+3)/3.
inline size_t sh_rotation_size(int order) {
  const size_t n = size_t(order) + 1;
  return n * (2 * n - 1) * (2 * n + 1) / 3;
}
// Where band l's block starts: sh_rotation_size(l - 1) = l(2l-1)(2l+1)/3.
inline size_t sh_rotation_offset(int l) {
  const size_t n = size_t(l);
  return n * (2 * n - 1) * (2 * n + 1) / 3;
}

// max |R R^T - I| over the entries, and det R.
double rotation_orthogonality_error(const double r[9]);
double rotation_determinant(const double r[9]);

// The nearest rotation to r (polar decomposition by the Newton iteration X <- (X + X^-T) / 2),
// for r within ~1e-3 of one; an exact rotation comes back unchanged up to rounding.
void nearest_rotation(const double r[9], double out[9]);

// A caller's rotation (docs/rotation.md): checks rotation[9] (not NULL, finite, orthonormal and
// det +1, each within 1e-6) and writes its nearest rotation to out. PRT_ERROR_INVALID_ARGUMENT
// saying what is wrong otherwise.
void checked_rotation(const double* rotation, double out[9]);

// Right-handed rotation by `degrees` about the unit axis (x, y, z) (Rodrigues' formula), with
// sin and cos exact at multiples of 90 degrees.
void rotation_axis_angle(double x, double y, double z, double degrees, double out[9]);

// M(R) by the Ivanic-Ruedenberg recurrence into sh_rotation_size(order) doubles. r must be a
// rotation (orthonormal, det +1): the recurrence does not check it.
void sh_rotation_ir(int order, const double r[9], double* out);

// Band l's (2l+1)^2 block by the projection method, l = 1 or 2 (throws otherwise).
void sh_rotation_band_projection(int l, const double r[9], double* out);
// The directions n_i (2l+1 unit vectors, x y z each) the projection method uses for band l, and
// the 2-norm condition number of its matrix A.
const double* sh_projection_directions(int l);
double sh_projection_condition(int l);

// out[C*k + c] = sum over k' of band(k) of M[k][k'] in[C*k' + c], C = channels, for
// k < (order+1)^2, with `blocks` as sh_rotation_ir writes them. in == out is allowed (each band
// is read before it is written); other overlaps are not.
void sh_rotate(int order, int channels, const double* blocks, const double* in, double* out);

// sh_rotation_ir then sh_rotate (the same bits), without the whole matrix: each band's block is
// built from the previous one and applied at once, in scratch that is not allocated per call.
// r must be a rotation, as for sh_rotation_ir. in == out is allowed.
void sh_rotate_by(int order, int channels, const double r[9], const double* in, double* out);

}  // namespace prt
