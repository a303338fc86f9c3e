#pragma once
// The project's one random generator: xoshiro256** seeded through splitmix64, with its own
// normal and uniform draws, so that a seed gives the same numbers on every platform and
// standard library (std::normal_distribution does not promise that). Its state is four
// integers, which a checkpoint can store.
#include <array>
#include <cmath>
#include <cstdint>
#include <initializer_list>

namespace quadtune {

/// splitmix64 step: a good mixer for deriving independent seeds.
constexpr std::uint64_t splitmix64(std::uint64_t& s) {
  std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/// A seed for one (run seed, stream, index...) tuple: streams never overlap in practice.
inline std::uint64_t derive_seed(std::uint64_t base, std::initializer_list<std::uint64_t> keys) {
  std::uint64_t s = base;
  std::uint64_t out = splitmix64(s);
  for (std::uint64_t k : keys) {
    s = out ^ (k + 0x632BE59BD9B4E019ull);
    out = splitmix64(s);
  }
  return out;
}

class Rng {
 public:
  using State = std::array<std::uint64_t, 4>;

  explicit Rng(std::uint64_t seed = 0) { reseed(seed); }

  void reseed(std::uint64_t seed) {
    std::uint64_t s = seed;
    for (auto& w : s_) w = splitmix64(s);
  }

  std::uint64_t next_u64() {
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

  /// Uniform on [0, 1), 53 random bits.
  double uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }

  /// Uniform on (0, 1]: safe under a logarithm.
  double uniform_open0() { return (static_cast<double>(next_u64() >> 11) + 1.0) * 0x1.0p-53; }

  /// Uniform integer in [0, n), n > 0: rejection of the low values that would bias the modulo.
  std::uint64_t below(std::uint64_t n) {
    const std::uint64_t threshold = (0 - n) % n;
    std::uint64_t r = next_u64();
    while (r < threshold) r = next_u64();
    return r % n;
  }

  /// Standard normal by Box–Muller; each call consumes two uniforms and uses one, so the
  /// stream position never depends on a cached value. Out of line (core/rng.cpp): the lane
  /// kernels, compiled per instruction set, call it and must not emit their own copy.
  double normal();

  const State& state() const { return s_; }
  void set_state(const State& s) { s_ = s; }

 private:
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  State s_{};
};

}  // namespace quadtune
