#pragma once
// Deterministic Gaussian noise for the simulator (localization noise, sensor models).
#include <cstdint>
#include <random>

namespace capsim::sim {

// Standard normal variates from std::mt19937_64 (its output is fixed by the standard) by the
// Box-Muller transform written out here, so a seed gives the same stream on every platform
// (std::normal_distribution's algorithm is implementation-defined).
class GaussianNoise {
 public:
  explicit GaussianNoise(std::uint64_t seed) : engine_(seed) {}
  double Next();

 private:
  double Uniform();  // in (0, 1]: 53 random bits
  std::mt19937_64 engine_;
  double spare_ = 0;
  bool has_spare_ = false;
};

// An independent stream's seed derived from a run seed and a stream id (splitmix64 of both), so
// that adding a noise source never shifts the draws of another.
std::uint64_t DeriveSeed(std::uint64_t seed, std::uint64_t stream);

}  // namespace capsim::sim
