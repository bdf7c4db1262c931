// Interreflection gather (conventions section 3): for each vertex of a chunk,
//   out[v][j] = sum over its occluded samples h of w_h * T_prev(x'_h)[j],
// with T_prev at the first hit x'_h interpolated from its triangle's vertices by Embree's
// barycentrics (u, v): T = (1-u-v) T0 + u T1 + v T2. j runs over channels x coefficients.
// Sums in acc_t, hits in their stored order: deterministic. On fp64 devices a double per
// output; without fp64 compensated (Kahan) float sums, as prt.h promises and as project.cl and
// transport.cl do: row i holds PRT_ACC_SLOTS * stride values, the compensations `stride` on.
#ifndef PRT_GATHER_DEFINED
#define PRT_GATHER_DEFINED
__kernel void interreflect_gather(__global const uint* offsets, __global const uint* hit_triangle,
                                  __global const float* hit_u, __global const float* hit_v,
                                  __global const float* hit_w, __global const uint* triangles,
                                  __global const float* prev, int stride, __global acc_t* out) {
  const size_t i = get_global_id(0);
  const uint begin = offsets[i], end = offsets[i + 1];
  __global acc_t* row = out + i * (size_t)(PRT_ACC_SLOTS * stride);
  for (int j = 0; j < stride; ++j) {
    acc_t acc[PRT_ACC_SLOTS];
    for (int s = 0; s < PRT_ACC_SLOTS; ++s) acc[s] = 0;
    for (uint h = begin; h < end; ++h) {
      const uint t = hit_triangle[h];
      const float u = hit_u[h], v = hit_v[h];
      const float t0 = prev[(size_t)triangles[3 * t] * stride + j];
      const float t1 = prev[(size_t)triangles[3 * t + 1] * stride + j];
      const float t2 = prev[(size_t)triangles[3 * t + 2] * stride + j];
      PRT_ACC_ADD(acc, 0, 1, hit_w[h] * ((1.0f - u - v) * t0 + u * t1 + v * t2));
    }
    row[j] = acc[0];
#if PRT_ACC_SLOTS == 2
    row[stride + j] = acc[1];
#endif
  }
}
#endif
