// Wrench models and their Jacobians. Aims: dipole wrench <= 30 ns, exact-point wrench
// with J_F <= 1 us, exact at the default grid <= 20 us. Each iteration cycles through 64 fixed
// poses at 60-300 mm so that no branch or cache state is specific to one point.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "magnetics/wrench.h"

namespace capsim::magnetics {
namespace {

struct Pose {
  Eigen::Vector3d p, ma, mc;
};

const std::vector<Pose>& Poses() {
  static const std::vector<Pose> poses = [] {
    std::mt19937_64 rng(7);
    std::normal_distribution<double> g(0, 1);
    std::uniform_real_distribution<double> r(0.06, 0.3);
    auto unit = [&] { return Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized(); };
    std::vector<Pose> out;
    const MagnetPair m{};
    while (out.size() < 64) {
      Pose q{r(rng) * unit(), unit(), unit()};
      if (*ValidateWrenchInput(m, q.p, q.ma, q.mc) == '\0') out.push_back(q);
    }
    return out;
  }();
  return poses;
}

void BM_Wrench(benchmark::State& state, WrenchModel model, int axial, int azimuthal) {
  MagnetPair m{};
  if (axial > 0) {
    m.exact_axial_nodes = axial;
    m.exact_azimuthal_nodes = azimuthal;
  }
  const auto& poses = Poses();
  size_t i = 0;
  for (auto _ : state) {
    const Pose& q = poses[i++ & 63];
    Wrench w = CalcWrench(model, m, q.p, q.ma, q.mc);
    benchmark::DoNotOptimize(w);
  }
}

void BM_WrenchAndJacobian(benchmark::State& state, WrenchModel model) {
  const MagnetPair m{};
  const auto& poses = Poses();
  size_t i = 0;
  for (auto _ : state) {
    const Pose& q = poses[i++ & 63];
    Wrench w;
    WrenchJacobian J;
    benchmark::DoNotOptimize(CalcWrenchAndJacobian(model, m, q.p, q.ma, q.mc, &w, &J));
    benchmark::DoNotOptimize(w);
    benchmark::DoNotOptimize(J);
  }
}

BENCHMARK_CAPTURE(BM_Wrench, dipole, WrenchModel::kDipole, 0, 0);
BENCHMARK_CAPTURE(BM_WrenchAndJacobian, dipole, WrenchModel::kDipole);
BENCHMARK_CAPTURE(BM_Wrench, exact_point, WrenchModel::kExactPoint, 0, 0);
BENCHMARK_CAPTURE(BM_WrenchAndJacobian, exact_point, WrenchModel::kExactPoint);
BENCHMARK_CAPTURE(BM_Wrench, exact_default_3x8, WrenchModel::kExact, 0, 0);
BENCHMARK_CAPTURE(BM_Wrench, exact_8x24, WrenchModel::kExact, 8, 24);

}  // namespace
}  // namespace capsim::magnetics
BENCHMARK_MAIN();
