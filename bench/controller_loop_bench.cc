// Time per ControlLoop::Step (filter, FK + J_R, wrench + J_F, J_FA, weighted DLS by SVD, posture
// task, limits) at the nominal working pose of the paper-like set-up, for the dipole and the
// exact-point wrench models. The capsule follows the paper's sine so every step sees new input.
// Run: build/bench/controller_loop_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <memory>
#include <string>

#include <benchmark/benchmark.h>

#include "controller/control_loop.h"
#include "controller/dh_table.h"
#include "controller/inverse_kinematics.h"

namespace capsim::controller {
namespace {

void BM_ControlLoopStep(benchmark::State& state, magnetics::WrenchModel model) {
  const KinematicChain chain = MakeChainFromDh(Rv6sdlDhTable(), DefaultEpmMount());
  const Eigen::Vector3d p_c(0.45, 0, 0.05);
  EpmTarget target;
  target.p_WEo = p_c + Eigen::Vector3d(0, 0, 0.12);
  target.ez_W = -Eigen::Vector3d::UnitX();
  IkOptions ik_options;
  ik_options.restarts = 8;
  Eigen::VectorXd seed(6);
  seed << 0, 0.3, 1.2, 0, 1.2, 0;
  const IkResult ik = SolveEpmIk(chain, target, seed, ik_options);
  if (ik.status != IkStatus::kConverged) {
    state.SkipWithError("IK for the nominal pose did not converge");
    return;
  }
  ControlParams params;
  params.model = model;
  params.k_p = 20;
  params.k_o = 0.05;
  params.w_x << 1, 1, 1, 100, 100, 100;
  params.damping.lambda = 0.05;
  params.damping.variable = true;
  params.damping.epsilon = 1.0;
  params.damping.lambda_max = 0.2;
  params.max_joint_speed = Eigen::VectorXd::Constant(6, 0.5);
  params.posture.k_null = 0.2;
  params.posture.w_J = Eigen::VectorXd::Ones(6);
  params.posture.q_des = ik.q;
  params.filter.position_time_constant = 0.05;
  params.filter.heading_time_constant = 0.05;
  ControlLoop loop(params, chain, magnetics::MagnetPair());
  if (!loop.ok()) {
    state.SkipWithError(loop.error().c_str());
    return;
  }
  SineParams sine;
  sine.start = p_c;
  sine.amplitude = 0.055;
  sine.wavelength = 0.2;
  sine.along_track_length = 0.2;
  sine.speed = 0.005;
  std::string error;
  const std::unique_ptr<Trajectory> traj = MakeSineTrajectory(sine, &error);
  Eigen::VectorXd q = ik.q;
  double t = 0;
  long full_steps = 0, steps = 0;  // steps that ran the whole law (not a hold)
  for (auto _ : state) {
    const TrajectorySample desired = traj->Sample(t);
    PoseMeasurement pose;
    pose.time = t;
    pose.p_c = desired.p_des;
    pose.h_c = desired.h_des;
    const ControlOutput& out = loop.Step(pose, q, desired);
    benchmark::DoNotOptimize(out.q_cmd.data());
    q = out.q_cmd;  // an ideal servo
    ++steps;
    if (out.status != ControlStatus::kWeakCoupling && out.status != ControlStatus::kInvalidInput)
      ++full_steps;
    t += loop.dt();
    if (t > 10) {  // stay near the nominal pose: restart the path and the loop
      t = 0;
      loop.Reset();
      q = ik.q;
    }
  }
  state.counters["full_law_fraction"] = steps ? static_cast<double>(full_steps) / steps : 0.0;
}

BENCHMARK_CAPTURE(BM_ControlLoopStep, dipole, magnetics::WrenchModel::kDipole);
BENCHMARK_CAPTURE(BM_ControlLoopStep, exact_point, magnetics::WrenchModel::kExactPoint);

}  // namespace
}  // namespace capsim::controller

BENCHMARK_MAIN();
