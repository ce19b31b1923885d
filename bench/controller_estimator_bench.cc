// Time per capsule-estimator step (controller/capsule_estimator.h) in the tracking regime: two
// Hall triplets localized each (dipole inversion + exact Newton, or the paper's map search), the
// joint Gauss-Newton over both, the covariance test and the filter update; 0.1 mT noise on the
// field, the capsule at rest 100 mm under the EPM, a few mm off its axis (the line/sine geometry).
// Also the acquisition step (no yaw locked: eight yaw seeds) as the worst case.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "controller/capsule_estimator.h"
#include "tests/controller/estimator_test_util.h"

namespace {

using namespace capsim::controller;

std::vector<SensorFrame> NoisyFrames(const CapsuleEstimatorParams& p, const Eigen::Isometry3d& X_WE,
                                     const Eigen::Matrix3d& R_WC, int n) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0, 1e-4);
  std::vector<SensorFrame> frames;
  for (int i = 0; i < n; ++i) {
    SensorFrame f = test::SynthesizeFrame(p, 0.01 * i, Eigen::Vector3d(0.4, 0, 0.02), R_WC, X_WE);
    for (auto& b : f.B_Hk) b += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    frames.push_back(f);
  }
  return frames;
}

void Run(benchmark::State& state, LocalizationMethod method, bool acquisition) {
  CapsuleEstimatorParams p = test::MakeEstimatorParams(method);
  p.localization.field_noise = 1e-4;
  // acquisition: a yaw std bound nothing meets, so every step searches all seeds
  if (acquisition) p.max_yaw_std = 1e-12;
  CapsuleEstimator est(p);
  const Eigen::Isometry3d X_WE = test::EpmPose(Eigen::Vector3d(0.403, 0.002, 0.12), 0.0);
  const std::vector<SensorFrame> frames = NoisyFrames(p, X_WE, test::CapsuleOrientation(0.05), 1024);
  for (int i = 0; i < 100; ++i) est.Step(frames[i], X_WE);  // settle
  double t = frames.back().time;
  std::size_t k = 0;
  for (auto _ : state) {
    SensorFrame f = frames[k];
    f.time = (t += 0.01);
    benchmark::DoNotOptimize(est.Step(f, X_WE).status);
    k = (k + 1) & 1023;
  }
}

void BM_EstimatorStepDipoleInversion(benchmark::State& s) {
  Run(s, LocalizationMethod::kDipoleInversion, false);
}
void BM_EstimatorStepFieldMap(benchmark::State& s) { Run(s, LocalizationMethod::kFieldMap, false); }
void BM_EstimatorAcquisitionDipoleInversion(benchmark::State& s) {
  Run(s, LocalizationMethod::kDipoleInversion, true);
}
BENCHMARK(BM_EstimatorStepDipoleInversion)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_EstimatorStepFieldMap)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_EstimatorAcquisitionDipoleInversion)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
