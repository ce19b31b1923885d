// Deterministic Gaussian noise (see gaussian_noise.h).
#include "sim/gaussian_noise.h"

#include <cmath>

namespace capsim::sim {

double GaussianNoise::Uniform() {
  // top 53 bits -> (0, 1]: never 0, so log() below is finite
  return (static_cast<double>(engine_() >> 11) + 1.0) * 0x1.0p-53;
}

double GaussianNoise::Next() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  const double r = std::sqrt(-2.0 * std::log(Uniform()));
  const double phi = 2.0 * M_PI * Uniform();
  spare_ = r * std::sin(phi);
  has_spare_ = true;
  return r * std::cos(phi);
}

std::uint64_t DeriveSeed(std::uint64_t seed, std::uint64_t stream) {
  // splitmix64 (Steele et al. 2014) over seed + golden-ratio multiples of the stream id
  std::uint64_t z = seed + 0x9e3779b97f4a7c15ULL * (stream + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace capsim::sim
