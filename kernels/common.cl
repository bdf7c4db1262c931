// Shared preamble of every prt kernel. The host compiles the program once per context with
// -DPRT_HAS_FP64=1 when the device has cl_khr_fp64, and instantiates each REAL-generic file
// (sh.cl, project.cl, transport.cl) once for float (suffix _f) and, with fp64, once for double
// (_d); gather.cl is not REAL-generic and comes once, last. The host side of every kernel is
// lib/compute/opencl/engine.cpp, which decodes the acc_t sums below in one place.
// OpenCL C contracts a * b + c into a fused multiply-add by default, wherever the device has
// one: PoCL compiles for the host CPU, so an AVX2 or AVX-512 machine would fuse what an SSE4.2
// one rounds twice. Off, every x86-64 target rounds each operation as written (the same bytes
// on any CPU, docs/reliability.md).
#pragma OPENCL FP_CONTRACT OFF

#ifdef PRT_HAS_FP64
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
// Sums over millions of texels or samples accumulate in double: a float sum of 6 x 1024^2
// terms loses ~1e-4 (the google/spherical-harmonics library's error).
typedef double acc_t;
#define PRT_ACC_SLOTS 1
#define PRT_ACC_ADD(acc, i, stride, value) ((acc)[i] += (acc_t)(value))
#else
// Without fp64: compensated (Kahan) float sums; the compensation term lives `stride` slots on.
// The locals' names must not be those of any caller's `value` expression (sh.cl's emitters pass
// `y_ * vr`: a local y_ here would read itself uninitialised).
typedef float acc_t;
#define PRT_ACC_SLOTS 2
#define PRT_ACC_ADD(acc, i, stride, value)                              \
  do {                                                                  \
    const float prt_kahan_y_ = (float)(value) - (acc)[(i) + (stride)];  \
    const float prt_kahan_t_ = (acc)[i] + prt_kahan_y_;                 \
    (acc)[(i) + (stride)] = (prt_kahan_t_ - (acc)[i]) - prt_kahan_y_;   \
    (acc)[i] = prt_kahan_t_;                                            \
  } while (0)
#endif

#define PRT_SQRT2 1.41421356237309504880

// Built with -DPRT_FIXED_ORDER=L, the program is specialised for one SH order: loop bounds are
// constants and the sums live in private memory (registers for small L). Without it, any order
// works and each work-item sums into its slice of global memory.
#ifdef PRT_FIXED_ORDER
#define PRT_ORDER(order) PRT_FIXED_ORDER
#define PRT_ACC_SPACE __private
#define PRT_NCOEF ((PRT_FIXED_ORDER + 1) * (PRT_FIXED_ORDER + 1))
#else
#define PRT_ORDER(order) (order)
#define PRT_ACC_SPACE __global
#endif

// Declares `acc`, the work-item's sums of `width` channels (1 or 3, a literal) times n
// coefficients (PRT_ACC_SLOTS * width * n values), zeroed; PRT_ACC_END stores them into the
// item's slice of `partial`.
#ifdef PRT_FIXED_ORDER
#define PRT_ACC_BEGIN(partial, item, n, width)        \
  acc_t acc[PRT_ACC_SLOTS * (width) * PRT_NCOEF];     \
  for (int k_ = 0; k_ < PRT_ACC_SLOTS * (width) * PRT_NCOEF; ++k_) acc[k_] = 0
#define PRT_ACC_END(partial, item, n, width)                                                  \
  do {                                                                                        \
    __global acc_t* out_ = (partial) + (item) * (size_t)(PRT_ACC_SLOTS * (width) * PRT_NCOEF); \
    for (int k_ = 0; k_ < PRT_ACC_SLOTS * (width) * PRT_NCOEF; ++k_) out_[k_] = acc[k_];      \
  } while (0)
#else
#define PRT_ACC_BEGIN(partial, item, n, width)                                       \
  __global acc_t* acc = (partial) + (item) * (size_t)(PRT_ACC_SLOTS * (width) * (n)); \
  for (int k_ = 0; k_ < PRT_ACC_SLOTS * (width) * (n); ++k_) acc[k_] = 0
#define PRT_ACC_END(partial, item, n, width) ((void)0)
#endif
