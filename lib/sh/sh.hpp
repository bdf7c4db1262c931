// Real spherical harmonics (conventions §1) by a stable recurrence on the host, in double.
//
// Y_lm = sqrt2 * Q_l^|m|(z) * Re/Im((x + i y)^|m|), where Q_l^m = P~_l^m / sin^m(theta) is the
// normalised associated Legendre function (Condon-Shortley phase and K(l,m) included) without
// its sin^m factor: a polynomial in z. (x + i y)^m = sin^m(theta) e^{i m phi} supplies the
// azimuth without trigonometry, and the poles need no special case.
// Recurrences (upward in l, stable for all orders):
//   Q_0^0 = 1/sqrt(4 pi);  Q_m^m = -sqrt((2m+1)/(2m)) Q_{m-1}^{m-1}
//   Q_{m+1}^m = sqrt(2m+3) z Q_m^m
//   Q_l^m = a_lm (z Q_{l-1}^m - b_lm Q_{l-2}^m),
//   a_lm = sqrt((4l^2-1)/(l^2-m^2)),  b_lm = sqrt(((l-1)^2-m^2)/(4(l-1)^2-1))
// The OpenCL kernels (kernels/sh.cl) run the same recurrence on the table from sh_recurrence().
#pragma once

#include <vector>

namespace prt {

inline int sh_count(int order) { return (order + 1) * (order + 1); }
inline int sh_index(int l, int m) { return l * (l + 1) + m; }

// Evaluates all (order+1)^2 basis functions at the unit direction (x, y, z) into out.
void sh_eval_unit(int order, double x, double y, double z, double* out);

// The recurrence constants for kernels/sh.cl, per coefficient index k = l(l+1)+m with m >= 0:
// table[2k] = a_lm, table[2k+1] = b_lm; for l == m, table[2k] = -sqrt((2m+1)/(2m)) (m > 0),
// table[0] = Q_0^0 = 1/sqrt(4 pi)
// and for l == m+1, table[2k] = sqrt(2m+3). Entries for m < 0 are unused (0).
std::vector<double> sh_recurrence(int order);

// Zonal (m = 0) convolution weights of the clamped cosine: A_l with
// integral max(n.w, 0) Y_lm(w) dw = A_l Y_lm(n) (conventions §3). l >= 0.
double clamped_cosine_band(int l);

}  // namespace prt
