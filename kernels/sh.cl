// Real SH (conventions section 1) by the recurrence of lib/sh/sh.hpp, generic over REAL (float or
// double). `rec` is the table from prt::sh_recurrence(): per index k = l(l+1)+m (m >= 0) the
// constants a_lm, b_lm, so the loop has no trigonometry, no factorials and no division.
#ifndef REAL
#define REAL float
#define SUF(name) name##_f
#endif

// acc[3k + c] += Y_k(x, y, z) * v_c for every k of `order`; (x, y, z) is a unit vector.
// acc has PRT_ACC_SLOTS * 3 * (order+1)^2 entries (see common.cl).
void SUF(sh_accumulate_rgb)(int order, REAL x, REAL y, REAL z, REAL vr, REAL vg, REAL vb,
                            __global const REAL* rec, __global acc_t* acc) {
  const int stride = 3 * (order + 1) * (order + 1);
  REAL qmm = rec[0];
  REAL re = (REAL)1, im = (REAL)0;  // (x + i y)^m
  for (int m = 0; m <= order; ++m) {
    if (m > 0) {
      qmm *= rec[2 * (m * (m + 1) + m)];
      const REAL r = re * x - im * y;
      im = re * y + im * x;
      re = r;
    }
    const REAL cm = (m == 0) ? (REAL)1 : (REAL)PRT_SQRT2 * re;
    const REAL sm = (REAL)PRT_SQRT2 * im;
    REAL q2 = (REAL)0, q1 = (REAL)0;
    for (int l = m; l <= order; ++l) {
      const int k = l * (l + 1) + m;
      REAL q;
      if (l == m) {
        q = qmm;
      } else if (l == m + 1) {
        q = rec[2 * k] * z * qmm;
      } else {
        q = rec[2 * k] * (z * q1 - rec[2 * k + 1] * q2);
      }
      q2 = q1;
      q1 = q;
      const REAL yc = q * cm;
      PRT_ACC_ADD(acc, 3 * k + 0, stride, yc * vr);
      PRT_ACC_ADD(acc, 3 * k + 1, stride, yc * vg);
      PRT_ACC_ADD(acc, 3 * k + 2, stride, yc * vb);
      if (m > 0) {
        const int kn = l * (l + 1) - m;
        const REAL ys = q * sm;
        PRT_ACC_ADD(acc, 3 * kn + 0, stride, ys * vr);
        PRT_ACC_ADD(acc, 3 * kn + 1, stride, ys * vg);
        PRT_ACC_ADD(acc, 3 * kn + 2, stride, ys * vb);
      }
    }
  }
}

// Evaluates all basis functions into out[k] (for tests of the kernel basis against the host).
__kernel void SUF(sh_eval)(int order, __global const REAL* dirs, __global const REAL* rec,
                           __global acc_t* out) {
  const size_t i = get_global_id(0);
  const int n = (order + 1) * (order + 1);
  __global acc_t* acc = out + i * (size_t)(PRT_ACC_SLOTS * 3 * n);
  for (int k = 0; k < PRT_ACC_SLOTS * 3 * n; ++k) acc[k] = 0;
  REAL x = dirs[3 * i], y = dirs[3 * i + 1], z = dirs[3 * i + 2];
  SUF(sh_accumulate_rgb)(order, x, y, z, (REAL)1, (REAL)0, (REAL)0, rec, acc);
}
