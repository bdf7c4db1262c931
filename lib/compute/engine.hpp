// The compute seam (after OIDN's core/engine.h): the sums the algorithms need, behind one
// interface. lib/env (projection) and lib/bake (transport, interreflection) include only this
// header; they fill plain host arrays and get sums back in double. Two engines implement it:
//
//  - lib/compute/opencl/: the kernels in kernels/*.cl on an OpenCL device (PoCL on the CPU by
//    default). All OpenCL code of prt lives in that folder.
//  - lib/compute/host/: a plain C++ reference in double (PRT_DEVICE=host, or
//    prt_context_desc.device = "host"). It is the oracle the kernels are tested against
//    (tests/test_engine.cpp), and it lets small jobs run where no OpenCL device exists. It is
//    never chosen silently: the default stays OpenCL.
//
// What is summed, and in which order (both engines; the host engine does every product and sum
// in double, the OpenCL engine in the kernel's REAL with acc_t sums, see kernels/common.cl):
//
//  project_cube / project_latlong: L_k = sum over texels t of L(t) Y_k(d_t) dOmega_t (RGB,
//    out[3k + c]). The texels, in order (cube: face-major in prt_face order, then rows, then
//    columns; lat-long: rows then columns), are split by projection_split() into `items` runs of
//    `per_item` texels; each run is summed into its own partial sums, and the partials are added
//    in double in item order. Within a run, for order <= kMaxLaneOrder on an fp64 engine,
//    texel i of the run goes to lane i % 8 (cube only: the kernel's 8-wide vector path), and
//    the 8 lane sums are added as ((l0+l1)+(l2+l3))+((l4+l5)+(l6+l7)); otherwise (lat-long,
//    higher orders) the run is summed in order, skipping black texels. Y_k is the recurrence of
//    lib/sh/sh.hpp on the table sh_recurrence(order), evaluated at the texel's direction.
//  transport_sums: S_k(v) = sum over the packed samples s < used[v] of row v (slots
//    [offsets[v], offsets[v+1]), a multiple of 8) of w_s Y_k(d_s), in sample order; for order <= kMaxLaneOrder on an fp64 engine, sample s goes to lane s % 8 (the
//    segment's zero-weight padding up to a multiple of 8 included) and the lanes are added as
//    above.
//  gather: out[v][j] = sum over the hits h of v, in stored order, of
//    w_h ((1-u_h-v_h) P[t0][j] + u_h P[t1][j] + v_h P[t2][j]), (t0, t1, t2) the corners of the
//    hit triangle and P the resident per-vertex rows. The kernel forms each term in float and
//    sums it in acc_t; the host engine forms and sums it in double.
//
// Sums are in double on fp64 engines; an OpenCL device without fp64 keeps compensated (Kahan)
// float sums, which the OpenCL engine decodes (sum - compensation) before returning.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "prt.h"

namespace prt::compute {

// The kernels specialise (and the host engine uses 8 lanes) up to this SH order.
constexpr int kMaxLaneOrder = 16;
constexpr int kLanes = 8;

// The projection's split of `texels` into work items: it depends on the sizes only (never on
// the device's threads), so results do not depend on the machine. `fp64` says whether the
// engine's partial sums are double (one slot per coefficient) or compensated float (two).
struct Split {
  size_t items;
  size_t per_item;
};
Split projection_split(size_t texels, int order, bool fp64);

// Six faces of w x w RGB texels (face-major, prt_face order); the w x w texel solid angles (the
// same for every face); per face the axes X, Y, Z of direction = X u + Y v + Z.
struct CubeInput {
  const float* rgb;
  const double* solid_angle;
  const float* axes;  // 6 x 9
  int width;
};

// A width x height lat-long image and one solid angle per row.
struct LatLongInput {
  const float* rgb;
  const double* row_solid_angle;
  int width, height;
};

// Per row (a vertex, or one replicate of a vertex), sample slots [offsets[v], offsets[v+1]):
// directions and weights, used[v] of them used, padded with zero weights (direction
// (0, 0, 1)) to a multiple of 8; every offset is a multiple of 8.
struct TransportInput {
  const float *x, *y, *z, *w;  // offsets[count] each
  const int* used;             // count
  const uint32_t* offsets;     // count + 1
  size_t count;
};

// One stored first hit, 16 bytes, read whole by the gather: the hit triangle (a global index),
// its barycentrics (P = (1-u-v) P0 + u P1 + v P2) and the sample's weight.
struct GatherHit {
  uint32_t triangle;
  float u, v, w;
};
static_assert(sizeof(GatherHit) == 16, "a gather hit is 16 bytes (the kernel reads it as a uint4)");

// First hits in CSR form: row i (a vertex, or one replicate of a vertex) has hits
// [offsets[i], offsets[i+1]).
struct GatherInput {
  const uint32_t* offsets;  // count + 1
  const GatherHit* hits;    // offsets[count]
  size_t count;             // rows
};

// Read-only data kept on the engine across calls (the scene's triangles, the previous bounce).
class Resident {
 public:
  virtual ~Resident() = default;
};

class Engine {
 public:
  virtual ~Engine() = default;

  // What prt_context_device reports.
  virtual const prt_device_info& info() const = 0;
  // Whether the double variants (dbl = true below) run, and sums are in double.
  bool has_fp64() const { return info().has_fp64 != 0; }

  // 3 * (order+1)^2 sums, out[3k + c]. dbl: the SH evaluation in double (needs has_fp64()).
  virtual std::vector<double> project_cube(const CubeInput& in, int order, bool dbl) const = 0;
  virtual std::vector<double> project_latlong(const LatLongInput& in, int order, bool dbl) const = 0;

  // (order+1)^2 sums per vertex, out[v * coeffs + k].
  virtual std::vector<double> transport_sums(const TransportInput& in, int order, bool dbl) const = 0;

  // Copies data onto the engine for gather(): the scene's triangles, the previous bounce, and the
  // hits (uploaded once, read by every bounce).
  virtual std::unique_ptr<Resident> resident(const uint32_t* data, size_t n) const = 0;
  virtual std::unique_ptr<Resident> resident(const float* data, size_t n) const = 0;
  virtual std::unique_ptr<Resident> resident(const GatherInput& hits) const = 0;
  // The same, written in place: fill(begin, end, hits) writes each of the `rows` rows' hit range
  // [begin[i], end[i]) and the `hits` hits into the engine's own memory (mapped on an OpenCL
  // device), so that no second copy is made; rows need not be in the hits' order.
  using FillHits = std::function<void(uint32_t* begin, uint32_t* end, GatherHit* hits)>;
  virtual std::unique_ptr<Resident> resident(size_t rows, size_t hits, const FillHits& fill) const = 0;

  // `row` sums for each of the `count` rows from row `first` of the resident hits,
  // out[(i - first) * row + j]; `triangles` holds 3 vertex indices per triangle, `prev` `row`
  // values per vertex (all three made by resident()). Each hit is read once: every channel and
  // coefficient of its row together.
  virtual std::vector<double> gather(const Resident& hits, size_t first, size_t count, const Resident& triangles,
                                     const Resident& prev, int row) const = 0;

  // The basis Y_k at each unit direction (dirs: 3 per direction), out[i * coeffs + k], as the
  // projection and transport evaluate it: for the tests of the kernels' basis.
  virtual std::vector<double> sh_basis(int order, const std::vector<double>& dirs, bool dbl) const = 0;
};

// A chosen backend before anything is built: its description, and the engine made on demand
// (the OpenCL context, queue and program are made by make()).
class Backend {
 public:
  virtual ~Backend() = default;
  virtual const prt_device_info& info() const = 0;
  virtual std::unique_ptr<Engine> make(int threads) const = 0;
};

// The rules of prt_context_desc::device / PRT_DEVICE: "host" (any case) is the host engine,
// anything else (NULL or "" = the default) an OpenCL device. `source` names where the spec came
// from, for the error message. Throws PRT_ERROR_DEVICE when nothing matches.
std::unique_ptr<Backend> select_backend(const std::string& spec, const std::string& source);

// The host engine, always available. threads: 0 = all cores (results do not depend on it).
std::unique_ptr<Engine> make_host_engine(int threads = 0);

// The OpenCL devices of every platform (what prt_device_count / prt_device_get list).
int opencl_device_count();
void opencl_device_info(int index, prt_device_info* info);

}  // namespace prt::compute
