// Real SH (conventions section 1) by the recurrence of lib/sh/sh.hpp, generic over REAL
// (float or double). `rec` is the table from prt::sh_recurrence(): per index k = l(l+1)+m
// (m >= 0) the constants a_lm, b_lm, so the loop has no trigonometry, no factorials and no
// division.
#ifndef REAL
#define REAL float
#define SUF(name) name##_f
#endif

#ifndef PRT_SH_FOR_EACH
// Runs the recurrence at the unit direction (x, y, z) of type T (REAL, or REAL8 for eight
// directions at once) and does EMIT(k, Y_k) for every coefficient k of `order`.
#define PRT_SH_FOR_EACH(T, order, x, y, z, rec, EMIT)                                 \
  do {                                                                                \
    T qmm_ = (T)(rec[0]);                                                             \
    T re_ = (T)(1), im_ = (T)(0); /* (x + i y)^m = sin^m(theta) e^{i m phi} */       \
    for (int m_ = 0; m_ <= (order); ++m_) {                                           \
      if (m_ > 0) {                                                                   \
        qmm_ *= rec[2 * (m_ * (m_ + 1) + m_)];                                        \
        const T r_ = re_ * (x) - im_ * (y);                                           \
        im_ = re_ * (y) + im_ * (x);                                                  \
        re_ = r_;                                                                     \
      }                                                                               \
      const T cm_ = (m_ == 0) ? (T)(1) : (T)(PRT_SQRT2) * re_;                        \
      const T sm_ = (T)(PRT_SQRT2) * im_;                                             \
      T q2_ = (T)(0), q1_ = (T)(0);                                                   \
      for (int l_ = m_; l_ <= (order); ++l_) {                                        \
        const int k_ = l_ * (l_ + 1) + m_;                                            \
        T q_;                                                                         \
        if (l_ == m_) q_ = qmm_;                                                      \
        else if (l_ == m_ + 1) q_ = rec[2 * k_] * (z) * qmm_;                         \
        else q_ = rec[2 * k_] * ((z) * q1_ - rec[2 * k_ + 1] * q2_);                  \
        q2_ = q1_;                                                                    \
        q1_ = q_;                                                                     \
        EMIT(k_, q_ * cm_);                                                           \
        if (m_ > 0) EMIT(l_ * (l_ + 1) - m_, q_ * sm_);                               \
      }                                                                               \
    }                                                                                 \
  } while (0)
#endif

// acc[3k + c] += Y_k(x, y, z) * v_c for every k of `order`; (x, y, z) is a unit vector.
// acc has PRT_ACC_SLOTS * 3 * (order+1)^2 entries (see common.cl).
void SUF(sh_accumulate_rgb)(int order, REAL x, REAL y, REAL z, REAL vr, REAL vg, REAL vb,
                            __global const REAL* rec, PRT_ACC_SPACE acc_t* acc) {
  order = PRT_ORDER(order);
  const int stride = 3 * (order + 1) * (order + 1);
#define PRT_EMIT_RGB(k, yk)                         \
  do {                                              \
    const REAL y_ = (yk);                           \
    PRT_ACC_ADD(acc, 3 * (k) + 0, stride, y_ * vr); \
    PRT_ACC_ADD(acc, 3 * (k) + 1, stride, y_ * vg); \
    PRT_ACC_ADD(acc, 3 * (k) + 2, stride, y_ * vb); \
  } while (0)
  PRT_SH_FOR_EACH(REAL, order, x, y, z, rec, PRT_EMIT_RGB);
#undef PRT_EMIT_RGB
}

// acc[k] += Y_k(x, y, z) * v: one channel (transport).
void SUF(sh_accumulate_1)(int order, REAL x, REAL y, REAL z, REAL v, __global const REAL* rec,
                          PRT_ACC_SPACE acc_t* acc) {
  order = PRT_ORDER(order);
  const int stride = (order + 1) * (order + 1);
#define PRT_EMIT_1(k, yk) PRT_ACC_ADD(acc, (k), stride, (yk) * v)
  PRT_SH_FOR_EACH(REAL, order, x, y, z, rec, PRT_EMIT_1);
#undef PRT_EMIT_1
}

#if defined(PRT_FIXED_ORDER) && defined(PRT_HAS_FP64)
// Eight directions at once, lane-parallel (SIMD on CPUs), into private double8 sums. Only
// for a fixed order, where the sums fit in private memory.
#define PRT_VECTOR_PATH 1
#define PRT_CAT2(a, b) a##b
#define PRT_CAT(a, b) PRT_CAT2(a, b)
#define REAL8 PRT_CAT(REAL, 8)

// acc[3k + c] += Y_k(dir) * v_c, per lane.
void SUF(sh_accumulate_rgb8)(REAL8 x, REAL8 y, REAL8 z, REAL8 vr, REAL8 vg, REAL8 vb,
                             __global const REAL* rec, __private double8* acc) {
#define PRT_EMIT_RGB8(k, yk)                          \
  do {                                                \
    const REAL8 y_ = (yk);                            \
    acc[3 * (k) + 0] += convert_double8(y_ * vr);     \
    acc[3 * (k) + 1] += convert_double8(y_ * vg);     \
    acc[3 * (k) + 2] += convert_double8(y_ * vb);     \
  } while (0)
  PRT_SH_FOR_EACH(REAL8, PRT_FIXED_ORDER, x, y, z, rec, PRT_EMIT_RGB8);
#undef PRT_EMIT_RGB8
}

// acc[k] += Y_k(dir) * v, per lane.
void SUF(sh_accumulate_1x8)(REAL8 x, REAL8 y, REAL8 z, REAL8 v, __global const REAL* rec,
                            __private double8* acc) {
#define PRT_EMIT_18(k, yk) acc[(k)] += convert_double8((yk) * v)
  PRT_SH_FOR_EACH(REAL8, PRT_FIXED_ORDER, x, y, z, rec, PRT_EMIT_18);
#undef PRT_EMIT_18
}

#ifndef PRT_SUM8_DEFINED
#define PRT_SUM8_DEFINED
// The lanes' sums in a fixed order.
inline double prt_sum8(double8 a) {
  return ((a.s0 + a.s1) + (a.s2 + a.s3)) + ((a.s4 + a.s5) + (a.s6 + a.s7));
}
#endif
#endif

// Evaluates all basis functions into out (for tests of the kernel basis against the host).
__kernel void SUF(sh_eval)(int order, __global const REAL* dirs, __global const REAL* rec,
                           __global acc_t* out) {
  const size_t i = get_global_id(0);
  order = PRT_ORDER(order);
  const int n = (order + 1) * (order + 1);
  PRT_ACC_BEGIN(out, i, n, 3);
  REAL x = dirs[3 * i], y = dirs[3 * i + 1], z = dirs[3 * i + 2];
  SUF(sh_accumulate_rgb)(order, x, y, z, (REAL)1, (REAL)0, (REAL)0, rec, acc);
  PRT_ACC_END(out, i, n, 3);
}
