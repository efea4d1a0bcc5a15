#pragma once
// Internal: a small, portable, seedable random source so that the same seed gives the same
// bytes on every standard library (std::normal_distribution is implementation-defined).

#include <cmath>
#include <cstdint>

namespace earol::sim::detail {

/// SplitMix64 step (Steele et al. 2014): a full-period 64-bit generator and a good mixer.
inline std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/// Mix several values into one seed (stream separation: seed, purpose, index).
inline std::uint64_t mix_seed(std::uint64_t a, std::uint64_t b, std::uint64_t c = 0) {
  std::uint64_t s = a * 0x9E3779B97F4A7C15ULL + 0x632BE59BD9B4E019ULL;
  std::uint64_t x = splitmix64(s) ^ (b + 0x9E3779B97F4A7C15ULL);
  s = x;
  x = splitmix64(s) ^ (c * 0xD1B54A32D192ED03ULL);
  s = x;
  return splitmix64(s);
}

/// Uniform in [0, 1).
inline double uniform01(std::uint64_t& state) {
  return static_cast<double>(splitmix64(state) >> 11) * (1.0 / 9007199254740992.0);
}

inline double uniform(std::uint64_t& state, double lo, double hi) {
  return lo + (hi - lo) * uniform01(state);
}

/// Standard normal by Box–Muller (one value per call; simple and deterministic).
inline double gaussian(std::uint64_t& state) {
  double u1 = uniform01(state);
  const double u2 = uniform01(state);
  if (u1 < 1e-300) u1 = 1e-300;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

/// Box–Muller with both outputs used: half the transcendental calls per normal value.
class NormalPairs {
 public:
  double operator()(std::uint64_t& state) {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u1 = uniform01(state);
    const double u2 = uniform01(state);
    if (u1 < 1e-300) u1 = 1e-300;
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double a = 6.283185307179586 * u2;
    spare_ = r * std::sin(a);
    has_spare_ = true;
    return r * std::cos(a);
  }

 private:
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace earol::sim::detail
