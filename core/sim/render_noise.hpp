// Fast, deterministic Gaussian sensor noise for the renderer (internal to core/sim).
//
// xoshiro256** (Blackman & Vigna) seeded through splitmix64; each 64-bit draw gives four 16-bit
// indices into a 65 536-entry table of standard-normal quantiles at (k + ½)/65 536 (Acklam's
// inverse CDF, |relative error| < 1.2·10⁻⁹), so one draw is four N(0, 1) samples truncated at
// ±4.3σ.
#pragma once

#include <cstdint>

namespace omni::sim {

class NoiseStream {
 public:
  explicit NoiseStream(uint64_t seed);
  /// out[u] = round(clamp(in[u]·(gain0 + gain_du·u) + sigma·N(0,1), 0, 255)), u = 0..n−1.
  void fill(const float* in, int n, float sigma, float gain0, float gain_du, unsigned char* out);
  uint64_t next();

 private:
  uint64_t s_[4];
};

}  // namespace omni::sim
