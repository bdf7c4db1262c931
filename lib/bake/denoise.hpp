// Filtered transport with an honest error (issue 25 section 1; docs/accuracy.md section 7): the
// Monte Carlo part of a per-vertex bake filtered over each vertex's mesh neighbourhood, its
// strength chosen per vertex from the data by split-half cross-validation over the bake's
// independent replicates, and the filtered result's error estimated by the same identity.
#pragma once

#include <cstddef>
#include <cstdint>
#include <thread>
#include <vector>

#include "scene/scene.hpp"

namespace prt::bake_detail {

// The candidates tried (denoise.cpp): bandwidths in units of the vertex's mean incident edge
// length (0 is no filter), each with its range scale kappa^2 (0: linear, a ranged filter's
// weights also fall with the distance between the two values) and its spatial weight's power.
constexpr int kDenoiseCandidates = 8;
extern const double kDenoiseBandwidth[kDenoiseCandidates];
extern const double kDenoiseRange[kDenoiseCandidates];
extern const int kDenoisePower[kDenoiseCandidates];

// The filter's input, per vertex i of the range [0, count): the residual R = T^ - U of the
// geometric transport (U the closed-form unshadowed transport, exact; the residual is the
// Monte Carlo part), as R replicates: rep[(i R + r) coeffs + k]; exact[i] marks a vertex whose
// residual is known exactly (0 variance: it is not filtered, and serves as an exact neighbour);
// weight[i] the output units' factor of its squared error (sum over channels of scale^2).
struct DenoiseInput {
  size_t count = 0, coeffs = 0, replicates = 0;
  const float* rep = nullptr;
  const uint8_t* exact = nullptr;
  const double* weight = nullptr;
  int force = -1;  // tests: this bandwidth index for every vertex instead of the chosen ones
};

struct DenoiseResult {
  std::vector<double> residual;  // [i][k]: the filtered residual of the full estimate
  std::vector<double> error2;    // [i][k]: its estimated squared error (geometric units)
  std::vector<uint8_t> choice;   // [i]: the bandwidth index chosen
  double raw_error2 = 0;         // sum_i weight_i sum_k var_ik: the raw estimate's squared error
  double error2_sum = 0;         // sum_i weight_i sum_k error2_ik: the filtered one's
  double cv_error2 = 0;          // the cross-validated sum before its floor (for tests)
  double variance2 = 0;          // the filtered estimate's variance part alone
};

// The neighbourhoods of the vertices [base, base + count) of a scene: its triangles' edges
// within the range (up to kRings rings, at most kMaxNeighbours nearest), each neighbour's
// distance and normal weight (0 past a normal discontinuity: co-located vertices with other
// normals are other surfaces).
// f(lo, hi) over [0, n) in up to `threads` contiguous parts of at least `grain` each.
template <typename F>
inline void denoise_parallel_for(size_t n, unsigned threads, F f, size_t grain = 256) {
  const size_t t = std::max<size_t>(1, std::min<size_t>(threads, n / grain + 1));
  if (t == 1) {
    f(size_t(0), n);
    return;
  }
  std::vector<std::thread> pool;
  for (size_t k = 0; k < t; ++k) pool.emplace_back([&, k] { f(n * k / t, n * (k + 1) / t); });
  for (auto& th : pool) th.join();
}

class Denoiser {
 public:
  Denoiser(const prt_scene& s, size_t base, size_t count, unsigned threads);
  DenoiseResult apply(const DenoiseInput& in) const;

  static constexpr int kRings = 3;
  static constexpr size_t kMaxNeighbours = 48;

 private:
  struct Neighbour {
    uint32_t j;   // range index
    float g;      // exp(-d^2 / (8 s^2)): the spatial weight at 2 mean edge lengths s of the vertex
    float a;      // normal weight in [0, 1]
  };
  std::vector<size_t> first_;        // CSR into nb_, count + 1
  std::vector<Neighbour> nb_;        // each vertex's neighbours, itself first
  std::vector<float> scale_;         // mean incident edge length
  size_t count_ = 0;
  unsigned threads_ = 1;
  bool range_ = true;  // the range candidates tried: per vertex, not per texel (docs/accuracy.md 7)
};

}  // namespace prt::bake_detail
