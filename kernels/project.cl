// Environment projection L_k = sum over texels of L(w) Y_k(w) dOmega (conventions section 2), as a
// two-level reduction: work-item i sums texels [i*per_item, (i+1)*per_item) in order into its
// own slice of `partial`; the host adds the slices in double, in item order. The split depends
// only on the image size and the order, so results do not depend on the thread count.
#ifndef REAL
#define REAL float
#define SUF(name) name##_f
#endif

// Six faces of w x w RGB texels (face-major, in prt_face order), a w x w table of exact texel
// solid angles (the same for every face; REAL, so the double variant gets them in double), and
// per face the axes X, Y, Z of direction = X u + Y v + Z.
__kernel void SUF(project_cube)(__global const float* rgb, __global const REAL* solid_angle,
                                __global const float* axes, int w, int order, long per_item,
                                __global const REAL* rec, __global acc_t* partial) {
  const size_t item = get_global_id(0);
  order = PRT_ORDER(order);
  const int n = (order + 1) * (order + 1);
  PRT_ACC_BEGIN(partial, item, n, 3);

  const long face_texels = (long)w * w;
  const long total = 6 * face_texels;
  const long begin = (long)item * per_item;
  const long end = min(begin + per_item, total);
#ifdef PRT_VECTOR_PATH
  // 8 texels per step; lanes past `end` carry zero radiance. Lane sums are added in lane
  // order at the end, so the result is still independent of the device's thread count.
  double8 acc8[3 * PRT_NCOEF];
  for (int k = 0; k < 3 * PRT_NCOEF; ++k) acc8[k] = (double8)(0);
  // (face, py, px) of texel t, stepped along without divisions.
  int face = (int)(begin / face_texels);
  long rem = begin - face * face_texels;
  int py = (int)(rem / w), px = (int)(rem - (long)py * w);
  for (long t0 = begin; t0 < end; t0 += 8) {
    REAL lx[8], ly[8], lz[8], lr[8], lg[8], lb[8];
    for (int lane = 0; lane < 8; ++lane) {
      const long t = t0 + lane;
      const float live = (t < end) ? 1.0f : 0.0f;
      if (t >= end) face = 5, py = w - 1, px = w - 1;  // a valid texel, weighted by 0
      rem = (long)py * w + px;
      const REAL u = (REAL)2 * ((REAL)px + (REAL)0.5) / (REAL)w - (REAL)1;
      const REAL v = (REAL)2 * ((REAL)py + (REAL)0.5) / (REAL)w - (REAL)1;
      __global const float* a = axes + 9 * face;
      const REAL dx = (REAL)a[0] * u + (REAL)a[3] * v + (REAL)a[6];
      const REAL dy = (REAL)a[1] * u + (REAL)a[4] * v + (REAL)a[7];
      const REAL dz = (REAL)a[2] * u + (REAL)a[5] * v + (REAL)a[8];
      const REAL inv = rsqrt(dx * dx + dy * dy + dz * dz);
      const REAL da = solid_angle[rem] * (REAL)live;
      lx[lane] = dx * inv;
      ly[lane] = dy * inv;
      lz[lane] = dz * inv;
      const long tt = face * face_texels + rem;
      lr[lane] = (REAL)rgb[3 * tt] * da;
      lg[lane] = (REAL)rgb[3 * tt + 1] * da;
      lb[lane] = (REAL)rgb[3 * tt + 2] * da;
      if (++px == w) {
        px = 0;
        if (++py == w) py = 0, ++face;
      }
    }
    SUF(sh_accumulate_rgb8)(vload8(0, lx), vload8(0, ly), vload8(0, lz), vload8(0, lr),
                            vload8(0, lg), vload8(0, lb), rec, acc8);
  }
  for (int k = 0; k < 3 * PRT_NCOEF; ++k) acc[k] = prt_sum8(acc8[k]);
#else
  for (long t = begin; t < end; ++t) {
    const float r = rgb[3 * t], g = rgb[3 * t + 1], b = rgb[3 * t + 2];
    if (r == 0.0f && g == 0.0f && b == 0.0f) continue;  // black texels add nothing
    const int face = (int)(t / face_texels);
    const long rem = t - face * face_texels;
    const int py = (int)(rem / w), px = (int)(rem - (long)py * w);
    const REAL u = (REAL)2 * ((REAL)px + (REAL)0.5) / (REAL)w - (REAL)1;
    const REAL v = (REAL)2 * ((REAL)py + (REAL)0.5) / (REAL)w - (REAL)1;
    __global const float* a = axes + 9 * face;
    REAL dx = (REAL)a[0] * u + (REAL)a[3] * v + (REAL)a[6];
    REAL dy = (REAL)a[1] * u + (REAL)a[4] * v + (REAL)a[7];
    REAL dz = (REAL)a[2] * u + (REAL)a[5] * v + (REAL)a[8];
    const REAL inv = rsqrt(dx * dx + dy * dy + dz * dz);
    dx *= inv;
    dy *= inv;
    dz *= inv;
    const REAL da = solid_angle[rem];
    SUF(sh_accumulate_rgb)(order, dx, dy, dz, (REAL)r * da, (REAL)g * da, (REAL)b * da, rec, acc);
  }
#endif
  PRT_ACC_END(partial, item, n, 3);
}

// A W x H lat-long image (conventions section 2.2) with one solid angle per row.
__kernel void SUF(project_latlong)(__global const float* rgb, __global const REAL* row_solid_angle,
                                   int width, int height, int order, long per_item,
                                   __global const REAL* rec, __global acc_t* partial) {
  const size_t item = get_global_id(0);
  order = PRT_ORDER(order);
  const int n = (order + 1) * (order + 1);
  PRT_ACC_BEGIN(partial, item, n, 3);

  const long total = (long)width * height;
  const long begin = (long)item * per_item;
  const long end = min(begin + per_item, total);
  for (long t = begin; t < end; ++t) {
    const float r = rgb[3 * t], g = rgb[3 * t + 1], b = rgb[3 * t + 2];
    if (r == 0.0f && g == 0.0f && b == 0.0f) continue;
    const int row = (int)(t / width), col = (int)(t - (long)row * width);
    // phi = 2 pi (s - 0.5), elev = pi (0.5 - q): sinpi/cospi keep the poles and seams exact.
    const REAL s2 = (REAL)2 * ((REAL)col + (REAL)0.5) / (REAL)width - (REAL)1;
    const REAL q = ((REAL)row + (REAL)0.5) / (REAL)height;
    const REAL cos_elev = sinpi(q), sin_elev = cospi(q);
    const REAL dx = cos_elev * cospi(s2), dz = cos_elev * sinpi(s2), dy = sin_elev;
    const REAL da = row_solid_angle[row];
    SUF(sh_accumulate_rgb)(order, dx, dy, dz, (REAL)r * da, (REAL)g * da, (REAL)b * da, rec, acc);
  }
  PRT_ACC_END(partial, item, n, 3);
}
