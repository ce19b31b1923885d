// Time per complementary-filter update (controller/complementary_filter.h): gravity plus the
// paper's mid-plane heading term (the reference formed each update, as the estimator does), and
// the update alone.
#include <benchmark/benchmark.h>

#include "controller/complementary_filter.h"
#include "tests/controller/estimator_test_util.h"

namespace {

using namespace capsim::controller;

void BM_FilterUpdateWithMidPlaneTerm(benchmark::State& state) {
  ComplementaryFilter filter;
  filter.Reset(Eigen::Quaterniond(test::CapsuleOrientation(0.3, 0.1)));
  const Eigen::Isometry3d X_WE = test::EpmPose(Eigen::Vector3d(0.4, 0, 0.12), 0.0);
  const Eigen::Matrix3d R_WC = test::CapsuleOrientation(0.0);
  const Eigen::Vector3d B_C = R_WC.transpose() * Eigen::Vector3d(0.08, 0, 0.001);
  const Eigen::Vector3d f_C = R_WC.transpose() * Eigen::Vector3d(0, 0, 9.81);
  const Eigen::Vector3d w_C(1e-3, -2e-3, 5e-4);
  for (auto _ : state) {
    const HeadingReference h = MidPlaneHeadingReference(B_C, filter.quat_WC(), X_WE.linear(),
                                                        -Eigen::Vector3d::UnitZ(), 1.0, 0.2);
    benchmark::DoNotOptimize(filter.Update(0.01, w_C, f_C, &h));
  }
}
BENCHMARK(BM_FilterUpdateWithMidPlaneTerm);

void BM_FilterUpdateGravityOnly(benchmark::State& state) {
  ComplementaryFilter filter;
  filter.Reset(Eigen::Quaterniond(test::CapsuleOrientation(0.3, 0.1)));
  const Eigen::Vector3d f_C(0.1, 9.7, 0.3), w_C(1e-3, -2e-3, 5e-4);
  for (auto _ : state) benchmark::DoNotOptimize(filter.Update(0.01, w_C, f_C, nullptr));
}
BENCHMARK(BM_FilterUpdateGravityOnly);

}  // namespace

BENCHMARK_MAIN();
