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
                            __global const REAL* rec, PRT_ACC_SPACE acc_t* acc) {
  order = PRT_ORDER(order);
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

#if defined(PRT_FIXED_ORDER) && defined(PRT_HAS_FP64)
// The same sums for 8 directions at once, lane-parallel (SIMD on CPUs), into double8 sums:
// acc[3k + c] += Y_k(dir_lane) * v_c,lane. Only for a fixed order, where acc is private.
#define PRT_VECTOR_PATH 1
#define REAL8 PRT_CAT(REAL, 8)
#define PRT_CAT(a, b) PRT_CAT2(a, b)
#define PRT_CAT2(a, b) a##b
void SUF(sh_accumulate_rgb8)(REAL8 x, REAL8 y, REAL8 z, REAL8 vr, REAL8 vg, REAL8 vb,
                             __global const REAL* rec, __private double8* acc) {
  const int order = PRT_FIXED_ORDER;
  REAL qmm_s = rec[0];
  REAL8 re = (REAL8)(1), im = (REAL8)(0);
  REAL8 qmm = (REAL8)(1);  // the sin^m-free factor is the scalar qmm_s; lanes share it
  for (int m = 0; m <= order; ++m) {
    if (m > 0) {
      qmm_s *= rec[2 * (m * (m + 1) + m)];
      const REAL8 r = re * x - im * y;
      im = re * y + im * x;
      re = r;
    }
    const REAL8 cm = (m == 0) ? (REAL8)(1) : (REAL)PRT_SQRT2 * re;
    const REAL8 sm = (REAL)PRT_SQRT2 * im;
    REAL8 q2 = (REAL8)(0), q1 = (REAL8)(0);
    for (int l = m; l <= order; ++l) {
      const int k = l * (l + 1) + m;
      REAL8 q;
      if (l == m) {
        q = (REAL8)(qmm_s);
      } else if (l == m + 1) {
        q = rec[2 * k] * z * qmm_s;
      } else {
        q = rec[2 * k] * (z * q1 - rec[2 * k + 1] * q2);
      }
      q2 = q1;
      q1 = q;
      const REAL8 yc = q * cm;
      acc[3 * k + 0] += convert_double8(yc * vr);
      acc[3 * k + 1] += convert_double8(yc * vg);
      acc[3 * k + 2] += convert_double8(yc * vb);
      if (m > 0) {
        const int kn = l * (l + 1) - m;
        const REAL8 ys = q * sm;
        acc[3 * kn + 0] += convert_double8(ys * vr);
        acc[3 * kn + 1] += convert_double8(ys * vg);
        acc[3 * kn + 2] += convert_double8(ys * vb);
      }
    }
  }
  (void)qmm;
}
#endif

// Evaluates all basis functions into out[k] (for tests of the kernel basis against the host).
__kernel void SUF(sh_eval)(int order, __global const REAL* dirs, __global const REAL* rec,
                           __global acc_t* out) {
  const size_t i = get_global_id(0);
  order = PRT_ORDER(order);
  const int n = (order + 1) * (order + 1);
  PRT_ACC_BEGIN(out, i, n);
  REAL x = dirs[3 * i], y = dirs[3 * i + 1], z = dirs[3 * i + 2];
  SUF(sh_accumulate_rgb)(order, x, y, z, (REAL)1, (REAL)0, (REAL)0, rec, acc);
  PRT_ACC_END(out, i, n);
}
