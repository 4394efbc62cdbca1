// Seeded pseudo-random streams for the impairment model: one independent stream per
// directed link, derived from (seed, from, to) by splitmix64 and fed to xoshiro256**
// (Blackman & Vigna, 2018). Both are written here from their published definitions so
// a run is reproducible on any standard library.
#pragma once

#include <cstdint>

namespace cefc::netem {

/// splitmix64: advances `state` and returns the next 64-bit output.
inline std::uint64_t splitmix64_next(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// The seed of the stream of directed link from -> to: splitmix64 of the run seed, xor
/// the link id, splitmix64 again, so neighbouring seeds and links give unrelated streams.
inline std::uint64_t link_stream_seed(std::uint64_t seed, int from, int to) {
  std::uint64_t s = seed;
  const std::uint64_t h = splitmix64_next(s);
  std::uint64_t t = h ^ ((static_cast<std::uint64_t>(static_cast<std::uint32_t>(from)) << 32) |
                         static_cast<std::uint32_t>(to));
  return splitmix64_next(t);
}

/// xoshiro256**: 256-bit state, period 2^256 - 1, seeded from splitmix64.
class Xoshiro256ss {
 public:
  explicit Xoshiro256ss(std::uint64_t seed) {
    for (auto& w : s_) w = splitmix64_next(seed);
  }
  std::uint64_t next() {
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
  /// The kernel's prandom_u32 counterpart: the upper 32 bits (the best ones).
  std::uint32_t next_u32() { return static_cast<std::uint32_t>(next() >> 32); }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
};

/// The kernel's correlated generator (sch_netem.c get_crandom): rho = 0 gives a fresh
/// uniform number; otherwise next = (U * (2^32 - (rho+1)) + last * (rho+1)) >> 32.
struct CorrelatedRandom {
  std::uint32_t rho = 0;
  std::uint32_t last = 0;
  std::uint32_t next(Xoshiro256ss& rng) {
    const std::uint64_t value = rng.next_u32();
    if (rho == 0) return static_cast<std::uint32_t>(value);
    const std::uint64_t r = static_cast<std::uint64_t>(rho) + 1;
    const std::uint64_t answer = (value * ((1ULL << 32) - r) + last * r) >> 32;
    last = static_cast<std::uint32_t>(answer);
    return last;
  }
};

}  // namespace cefc::netem
