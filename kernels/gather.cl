// Interreflection gather (conventions section 3): for each row i (a vertex, or a replicate of
// one) from `first`, whose hits are [begins[i], ends[i]),
//   out[i][j] = sum over its hits h of w_h * T_prev(x'_h)[j],
// with T_prev at the first hit x'_h interpolated from its triangle's vertices by the hit's
// barycentrics (u, v): T = (1-u-v) T0 + u T1 + v T2. j runs over channels x coefficients.
// Each hit (16 bytes: triangle, u, v, w) is read once per block of PRT_GATHER_BLOCK outputs (once
// per bounce for rows up to the block: order 2 RGB, order 4 grey), its corners' rows together;
// every output's sum runs over the hits in their stored order, in acc_t: deterministic, and the
// same sums term for term as one output at a time. On fp64 devices a double per output; without
// fp64 compensated (Kahan) float sums, as prt.h promises and as project.cl and transport.cl do:
// row i holds PRT_ACC_SLOTS * stride values, the compensations `stride` on.
#ifndef PRT_GATHER_DEFINED
#define PRT_GATHER_DEFINED
#define PRT_GATHER_BLOCK 32
__kernel void interreflect_gather(__global const uint* begins, __global const uint* ends, ulong first,
                                  __global const uint4* hits, __global const uint* triangles,
                                  __global const float* prev, int stride, __global acc_t* out) {
  const size_t i = get_global_id(0);
  const uint begin = begins[first + i], end = ends[first + i];
  __global acc_t* row = out + i * (size_t)(PRT_ACC_SLOTS * stride);
  for (int j0 = 0; j0 < stride; j0 += PRT_GATHER_BLOCK) {
    const int nj = min(PRT_GATHER_BLOCK, stride - j0);
    acc_t acc[PRT_ACC_SLOTS * PRT_GATHER_BLOCK];
    for (int s = 0; s < PRT_ACC_SLOTS * PRT_GATHER_BLOCK; ++s) acc[s] = 0;
    for (uint h = begin; h < end; ++h) {
      const uint4 hit = hits[h];
      const float u = as_float(hit.y), v = as_float(hit.z), w = as_float(hit.w);
      const float a = 1.0f - u - v;
      __global const float* p0 = prev + (size_t)triangles[3 * (size_t)hit.x] * stride + j0;
      __global const float* p1 = prev + (size_t)triangles[3 * (size_t)hit.x + 1] * stride + j0;
      __global const float* p2 = prev + (size_t)triangles[3 * (size_t)hit.x + 2] * stride + j0;
      for (int j = 0; j < nj; ++j) PRT_ACC_ADD(acc, j, PRT_GATHER_BLOCK, w * (a * p0[j] + u * p1[j] + v * p2[j]));
    }
    for (int j = 0; j < nj; ++j) {
      row[j0 + j] = acc[j];
#if PRT_ACC_SLOTS == 2
      row[stride + j0 + j] = acc[PRT_GATHER_BLOCK + j];
#endif
    }
  }
}
#endif
