// Field-map lookup against the exact model it replaces (aim: lookup <= 50 ns).
// The paper's EPM, 1 mm map over [0, 0.25] x [0, 0.25] m; 4096 fixed pseudo-random query points in
// the workspace outside the magnet (both hemispheres, all azimuths), cycled so that the cache sees
// a realistic spread of cells rather than one hot cell.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "magnetics/cylinder_field.h"
#include "magnetics/field_map.h"

namespace {

using capsim::magnetics::FieldMap;
using capsim::magnetics::FieldMapStatus;
using capsim::magnetics::kPaperEpm;

const FieldMap& Map() {
  static const FieldMap map = [] {
    FieldMap m;
    std::string error;
    if (!capsim::magnetics::BuildFieldMap(kPaperEpm, {0.25, 0.25, 0.001}, &m, &error)) {
      std::fprintf(stderr, "map build failed: %s\n", error.c_str());
    }
    return m;
  }();
  return map;
}

const std::vector<Eigen::Vector3d>& Points() {
  static const std::vector<Eigen::Vector3d> points = [] {
    std::vector<Eigen::Vector3d> p;
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> u(-0.17, 0.17);
    while (p.size() < 4096) {
      const Eigen::Vector3d q(u(rng), u(rng), u(rng));
      if (q.norm() > 0.07) p.push_back(q);  // clear of the magnet (half-diagonal 0.072 m)
    }
    return p;
  }();
  return points;
}

void BM_MapLookup(benchmark::State& state) {
  const FieldMap& map = Map();
  const auto& points = Points();
  std::size_t k = 0;
  Eigen::Vector3d B;
  for (auto _ : state) {
    const FieldMapStatus s = map.Lookup(points[k], &B);
    benchmark::DoNotOptimize(s);
    benchmark::DoNotOptimize(B);
    k = (k + 1) & 4095;
  }
}
BENCHMARK(BM_MapLookup);

void BM_MapLookupRhoZWithDerivatives(benchmark::State& state) {
  const FieldMap& map = Map();
  const auto& points = Points();
  std::size_t k = 0;
  Eigen::Vector2d b;
  Eigen::Matrix2d db;
  for (auto _ : state) {
    const Eigen::Vector3d& p = points[k];
    const FieldMapStatus s =
        map.LookupRhoZ(std::sqrt(p.x() * p.x() + p.y() * p.y()), p.z(), &b, &db);
    benchmark::DoNotOptimize(s);
    benchmark::DoNotOptimize(b);
    benchmark::DoNotOptimize(db);
    k = (k + 1) & 4095;
  }
}
BENCHMARK(BM_MapLookupRhoZWithDerivatives);

// The exact model at the same points, for the ratio.
void BM_ExactFieldSamePoints(benchmark::State& state) {
  const auto& points = Points();
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(capsim::magnetics::CalcCylinderField(kPaperEpm, points[k]));
    k = (k + 1) & 4095;
  }
}
BENCHMARK(BM_ExactFieldSamePoints);

}  // namespace

BENCHMARK_MAIN();
