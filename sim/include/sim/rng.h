// Seeded random numbers for the simulation and the content generators. Never rand(),
// std::random_device or std distributions: their algorithms differ between standard libraries
// (STYLE.md §7). PCG32 (O'Neill 2014, "PCG: A Family of Simple Fast Space-Efficient Statistically
// Good Algorithms for Random Number Generation"), XSH-RR output.
#pragma once

#include <cmath>
#include <cstdint>

namespace sim {

class Rng {
 public:
  explicit Rng(uint64_t seed = 0x853c49e6748fea9bULL, uint64_t stream = 0xda3e39cb94b95bdbULL) {
    inc_ = (stream << 1u) | 1u;
    NextU32();
    state_ += seed;
    NextU32();
  }

  uint32_t NextU32() {
    const uint64_t old = state_;
    state_ = old * 6364136223846793005ULL + inc_;
    const uint32_t xorshifted = static_cast<uint32_t>(((old >> 18u) ^ old) >> 27u);
    const uint32_t rot = static_cast<uint32_t>(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((32u - rot) & 31u));
  }
  /// Uniform in [0, 1): 53 bits from two draws, the first one the high bits.
  double Uniform() {
    // two statements: in one expression the order of the draws would be the compiler's choice
    // (GCC 12 drew the high bits first, so this keeps every generated anatomy as it was)
    const uint64_t hi = NextU32();
    const uint64_t lo = NextU32();
    return (hi << 21 ^ lo) * (1.0 / 9007199254740992.0);
  }
  /// Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  /// Standard normal by Box-Muller (deterministic: only sqrt/log/cos from <cmath>).
  double Normal() {
    double u1 = Uniform();
    if (u1 < 1e-300) u1 = 1e-300;
    const double u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }
  /// Normal with mean and standard deviation, clamped to mean ± 2 sd so generated anatomy stays
  /// inside the published ranges.
  double Normal(double mean, double sd) {
    double z = Normal();
    if (z > 2) z = 2;
    if (z < -2) z = -2;
    return mean + sd * z;
  }
  uint64_t state() const { return state_; }

 private:
  uint64_t state_ = 0;
  uint64_t inc_ = 0;
};

}  // namespace sim
