// Cost of the field evaluations: exact cylinder field, field + gradient, Hessian (which also fills
// field and gradient), and the point dipole, each over a fixed spread of points around the
// paper's EPM (axis, mid-plane, inside, near the wall, 60-300 mm out). Report medians:
//   magnetics_field_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <array>
#include <vector>

#include <benchmark/benchmark.h>

#include "magnetics/cylinder_field.h"
#include "magnetics/dipole_field.h"

namespace capsim::magnetics {
namespace {

// Deterministic spread of 64 points: a few singular corners plus a pseudo-random cloud in
// 0.02 m < r < 0.3 m (a fixed linear congruential sequence, no <random> state in the loop).
std::vector<Eigen::Vector3d> Points() {
  std::vector<Eigen::Vector3d> pts = {
      {0, 0, 0.06},      {0.06, 0, 0},       {0.0, 0.0, 0.0},    {0.02, 0.01, 0.03},
      {0.0508, 0, 0.02}, {0.051, 0.0, 0.06}, {0.1, 0.05, -0.08}, {1e-6, 0, 0.1}};
  unsigned state = 12345u;
  auto next = [&state]() {
    state = state * 1664525u + 1013904223u;
    return (state >> 8) / 16777216.0;  // [0, 1)
  };
  while (pts.size() < 64) {
    const Eigen::Vector3d dir(2 * next() - 1, 2 * next() - 1, 2 * next() - 1);
    if (dir.norm() < 0.1 || dir.norm() > 1) continue;
    pts.push_back(dir.normalized() * (0.02 + 0.28 * next()));
  }
  return pts;
}

const std::vector<Eigen::Vector3d>& BenchPoints() {
  static const std::vector<Eigen::Vector3d> pts = Points();
  return pts;
}

void BM_CylinderField(benchmark::State& state) {
  const auto& pts = BenchPoints();
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(CalcCylinderField(kPaperEpm, pts[i]));
    i = (i + 1) % pts.size();
  }
}
BENCHMARK(BM_CylinderField);

void BM_CylinderFieldAndGradient(benchmark::State& state) {
  const auto& pts = BenchPoints();
  size_t i = 0;
  Eigen::Vector3d B;
  Eigen::Matrix3d gradB;
  for (auto _ : state) {
    CalcCylinderFieldAndGradient(kPaperEpm, pts[i], &B, &gradB);
    benchmark::DoNotOptimize(B);
    benchmark::DoNotOptimize(gradB);
    i = (i + 1) % pts.size();
  }
}
BENCHMARK(BM_CylinderFieldAndGradient);

void BM_CylinderFieldHessian(benchmark::State& state) {
  const auto& pts = BenchPoints();
  size_t i = 0;
  Eigen::Vector3d B;
  Eigen::Matrix3d gradB;
  std::array<Eigen::Matrix3d, 3> hessB;
  for (auto _ : state) {
    CalcCylinderFieldHessian(kPaperEpm, pts[i], &B, &gradB, &hessB);
    benchmark::DoNotOptimize(B);
    benchmark::DoNotOptimize(gradB);
    benchmark::DoNotOptimize(hessB);
    i = (i + 1) % pts.size();
  }
}
BENCHMARK(BM_CylinderFieldHessian);

// The 64 points 100 x farther out: the multipole branch.
void BM_CylinderFieldHessianFar(benchmark::State& state) {
  const auto& pts = BenchPoints();
  size_t i = 0;
  Eigen::Vector3d B;
  Eigen::Matrix3d gradB;
  std::array<Eigen::Matrix3d, 3> hessB;
  for (auto _ : state) {
    CalcCylinderFieldHessian(kPaperEpm, 100.0 * pts[i], &B, &gradB, &hessB);
    benchmark::DoNotOptimize(hessB);
    i = (i + 1) % pts.size();
  }
}
BENCHMARK(BM_CylinderFieldHessianFar);

const Eigen::Vector3d kDipoleMoment(0, 0, 970.114189);  // the paper's EPM, A m^2

void BM_DipoleField(benchmark::State& state) {
  const auto& pts = BenchPoints();
  size_t i = 1;
  for (auto _ : state) {
    benchmark::DoNotOptimize(CalcDipoleField(kDipoleMoment, pts[i]));
    i = i % (pts.size() - 1) + 1;  // skip the origin
  }
}
BENCHMARK(BM_DipoleField);

void BM_DipoleFieldGradient(benchmark::State& state) {
  const auto& pts = BenchPoints();
  size_t i = 1;
  for (auto _ : state) {
    benchmark::DoNotOptimize(CalcDipoleFieldGradient(kDipoleMoment, pts[i]));
    i = i % (pts.size() - 1) + 1;
  }
}
BENCHMARK(BM_DipoleFieldGradient);

void BM_DipoleFieldHessian(benchmark::State& state) {
  const auto& pts = BenchPoints();
  size_t i = 1;
  for (auto _ : state) {
    benchmark::DoNotOptimize(CalcDipoleFieldHessian(kDipoleMoment, pts[i]));
    i = i % (pts.size() - 1) + 1;
  }
}
BENCHMARK(BM_DipoleFieldHessian);

}  // namespace
}  // namespace capsim::magnetics

BENCHMARK_MAIN();
