// hrssm::Rng — the one random-number source of the project.
//
// Every random draw (task resets, distraction streams, replay sampling, masks, network
// initialisation seeds) comes from an Rng derived from the run seed, so a run is reproducible
// bit for bit. The generator is xoshiro256** seeded through splitmix64; the distributions are
// written here (not std::*_distribution) so that results do not depend on the C++ library.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

namespace hrssm {

class Rng {
 public:
  explicit Rng(uint64_t seed = 0) { reseed(seed); }

  void reseed(uint64_t seed);

  // An independent stream for a named purpose: Rng(seed).fork("replay") always gives the
  // same stream, and streams with different names (or indices) do not overlap in practice.
  Rng fork(std::string_view purpose, uint64_t index = 0) const;

  uint64_t next_u64();
  // Uniform in [0, 1) with 53 random bits.
  double uniform();
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Uniform integer in [0, n). n must be > 0.
  uint64_t randint(uint64_t n);
  // Standard normal (Marsaglia polar method; the spare value is cached).
  double normal();
  double normal(double mean, double std) { return mean + std * normal(); }

  uint64_t seed() const { return seed_; }

  // The complete generator state, for checkpoints: set_state(state()) resumes the exact stream.
  struct State {
    std::array<uint64_t, 4> s{};
    uint64_t seed = 0;
    bool has_spare = false;
    double spare = 0.0;
    bool operator==(const State& o) const {
      return s == o.s && seed == o.seed && has_spare == o.has_spare && spare == o.spare;
    }
  };
  State state() const;
  void set_state(const State& state);

 private:
  uint64_t s_[4];
  uint64_t seed_ = 0;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

// splitmix64 step: mixes a 64-bit value into a well-distributed one.
uint64_t mix64(uint64_t x);

}  // namespace hrssm
