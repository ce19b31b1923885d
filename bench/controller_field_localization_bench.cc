// Time per localization solve (aim: the fast inversion under 10 us; the paper's budget was
// 10 ms at 100 Hz). The paper's EPM; 256 fixed sensor positions over the workspace under it (60-200
// mm deep, up to 120 mm to the side), random sensor orientations, noise-free samples.
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "controller/field_localization.h"
#include "magnetics/cylinder_field.h"
#include "magnetics/field_map.h"

namespace {

using capsim::controller::FieldSample;
using capsim::controller::LocalizationConfig;
using capsim::magnetics::kPaperEpm;

const std::vector<FieldSample>& Samples() {
  static const std::vector<FieldSample> samples = [] {
    std::vector<FieldSample> s;
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> depth(0.06, 0.2), lateral(0.0, 0.12), angle(0, 6.283);
    std::normal_distribution<double> n(0, 1);
    for (int k = 0; k < 256; ++k) {
      const double rho = lateral(rng), phi = angle(rng);
      const Eigen::Vector3d p(rho * std::cos(phi), rho * std::sin(phi), -depth(rng));
      FieldSample f;
      f.R_EC = Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
      f.B_C = f.R_EC.transpose() * capsim::magnetics::CalcCylinderField(kPaperEpm, p);
      s.push_back(f);
    }
    return s;
  }();
  return samples;
}

void BM_DipoleInversionPlusExactNewton(benchmark::State& state) {
  const LocalizationConfig config;
  const auto& samples = Samples();
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        capsim::controller::LocalizeByDipoleInversion(kPaperEpm, config, samples[k]));
    k = (k + 1) & 255;
  }
}
BENCHMARK(BM_DipoleInversionPlusExactNewton);

// Map over [0, 0.25] x [0, 0.25] m at the step given (m), searched exhaustively.
void BM_MapSearchPlusNewton(benchmark::State& state) {
  capsim::magnetics::FieldMap map;
  std::string error;
  const double step = state.range(0) * 1e-4;
  capsim::magnetics::BuildFieldMap(kPaperEpm, {0.25, 0.25, step}, &map, &error);
  const LocalizationConfig config;
  const auto& samples = Samples();
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(capsim::controller::LocalizeOnFieldMap(map, config, samples[k]));
    k = (k + 1) & 255;
  }
}
BENCHMARK(BM_MapSearchPlusNewton)->Arg(20)->Arg(10)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
