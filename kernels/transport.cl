// Per-vertex transport sums S_k(v) = sum_s w_s Y_k(d_s) (conventions section 3). The host
// casts the rays (Embree) and packs, per vertex, only the samples with a non-zero weight
// (cosine times visibility, or times occlusion for the control variate) into a segment
// [offsets[v], offsets[v+1]), padded with zero weights to a multiple of 8; count[v] says how
// many are used.
#ifndef REAL
#define REAL float
#define SUF(name) name##_f
#endif

__kernel void SUF(transport_sum)(__global const float* dx, __global const float* dy,
                                 __global const float* dz, __global const float* w,
                                 __global const int* count, __global const uint* offsets, int order,
                                 __global const REAL* rec, __global acc_t* sums) {
  const size_t v = get_global_id(0);
  order = PRT_ORDER(order);
  const int n = (order + 1) * (order + 1);
  PRT_ACC_BEGIN(sums, v, n, 1);
  const size_t base = offsets[v];
  const int used = count[v];
#ifdef PRT_VECTOR_PATH
  double8 acc8[PRT_NCOEF];
  for (int k = 0; k < PRT_NCOEF; ++k) acc8[k] = (double8)(0);
  for (int s = 0; s < used; s += 8) {
    const size_t i = base + s;
    SUF(sh_accumulate_1x8)(PRT_CAT(convert_, REAL8)(vload8(0, dx + i)),
                           PRT_CAT(convert_, REAL8)(vload8(0, dy + i)),
                           PRT_CAT(convert_, REAL8)(vload8(0, dz + i)),
                           PRT_CAT(convert_, REAL8)(vload8(0, w + i)), rec, acc8);
  }
  for (int k = 0; k < PRT_NCOEF; ++k) acc[k] = prt_sum8(acc8[k]);
#else
  for (int s = 0; s < used; ++s) {
    const size_t i = base + s;
    SUF(sh_accumulate_1)(order, (REAL)dx[i], (REAL)dy[i], (REAL)dz[i], (REAL)w[i], rec, acc);
  }
#endif
  PRT_ACC_END(sums, v, n, 1);
}
