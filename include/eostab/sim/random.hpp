// eostab: seeded random numbers with a fixed, documented algorithm, so that the
// same seed gives bit-identical output on every run, thread count and build
// (std::normal_distribution is implementation-defined; these are not).
//
//  * seeds are mixed with SplitMix64 (Steele, Lea, Flood 2014),
//  * the generator is xoshiro256** (Blackman, Vigna 2018),
//  * uniform doubles take the top 53 bits: u = (x >> 11) * 2^-53, in [0, 1),
//  * normals use the Box-Muller transform, one pair per two draws.
// Real-time safe: no allocation, constant cost.
#pragma once

#include <cmath>
#include <cstdint>

namespace eostab {

/// One SplitMix64 step: a well-mixed 64-bit function of x.
[[nodiscard]] constexpr std::uint64_t splitmix64(std::uint64_t x) noexcept {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

/// Seed of an independent stream `stream` derived from `seed` (e.g. the sweep
/// seed and the run index, or a scenario seed and a sensor id).
[[nodiscard]] constexpr std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream) noexcept {
  return splitmix64(splitmix64(seed) ^ splitmix64(stream + 0x632BE59BD9B4E019ULL));
}

/// Well-known random-stream ids of the simulator (one stream per source, so
/// that turning one source on does not change the numbers of another).
inline constexpr std::uint64_t kStreamGyro = 1;
inline constexpr std::uint64_t kStreamBaseMotion = 2;

class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0) noexcept { reseed(seed); }

  void reseed(std::uint64_t seed) noexcept {
    std::uint64_t x = seed;
    for (std::uint64_t& w : s_) {
      x = splitmix64(x);
      w = x;
    }
    have_spare_ = false;
  }

  /// xoshiro256**: the next 64 random bits.
  std::uint64_t next() noexcept {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  /// Uniform in [0, 1) with 53 random bits.
  double uniform01() noexcept { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) noexcept { return lo + (hi - lo) * uniform01(); }

  /// Standard normal N(0, 1), Box-Muller: r = sqrt(-2 ln u1), z = r cos(2π u2), r sin(2π u2).
  double normal() noexcept {
    if (have_spare_) {
      have_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - uniform01();  // (0, 1]: log is finite
    const double u2 = uniform01();
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double a = 6.283185307179586 * u2;
    spare_ = r * std::sin(a);
    have_spare_ = true;
    return r * std::cos(a);
  }

 private:
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) noexcept { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4]{};
  double spare_{0};
  bool have_spare_{false};
};

}  // namespace eostab
