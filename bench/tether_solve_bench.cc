// The tether's articulated solve alone (tether/articulated_solve.h), per call, for N links with a
// contact load on every link and the springs' armature, as the physics step uses it: Prepare (the
// pose), PrepareMotion (velocity products, applied wrenches) and one Solve. Medians:
//   tether_solve_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <bullet/BulletCollision/BroadphaseCollision/btDbvtBroadphase.h>
#include <bullet/BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <bullet/BulletCollision/CollisionDispatch/btDefaultCollisionConfiguration.h>
#include <bullet/BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>

#include "tether/articulated_solve.h"
#include "tether/soft_contacts.h"
#include "common/skew.h"
#include "tether/bullet_convert.h"
#include "tether/tether_builder.h"
#include "tether/tether_world.h"

namespace {

using namespace capsim::tether;
using capsim::Skew;  // common/skew.h

struct BentTether {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btMultiBodyConstraintSolver solver;
  std::unique_ptr<TetherDynamicsWorld> world;
  std::unique_ptr<TetherBody> tether;
  std::vector<Eigen::Matrix3d> armature;
  std::vector<BodyLoad> loads;
  std::vector<Eigen::Matrix<double, 6, 1>> velocities, wrenches;
  std::vector<double> tau, x;

  explicit BentTether(int links) {
    world = std::make_unique<TetherDynamicsWorld>(&dispatcher, &broadphase, &solver, &config);
    TetherParams p;
    p.links = links;
    p.length = 0.02 * links;
    TetherBuildOptions o;
    o.soft_contacts = true;
    std::string error;
    CapsuleBody capsule;
    capsule.X_WC = Eigen::Translation3d(p.length + 0.5 * capsule.length, 0, 0) *
                   Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY());
    tether = BuildTether(p, &capsule, Eigen::Isometry3d::Identity(), o, &error);
    if (!tether || !tether->AddToWorld(world.get())) throw std::runtime_error(error);
    btMultiBody* mb = tether->multibody();
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int i = 0; i < mb->getNumLinks(); ++i) {
      btQuaternion q(btVector3(u(rng), u(rng), u(rng)).normalized(), 0.2 * u(rng));
      const btScalar quat[4] = {q.x(), q.y(), q.z(), q.w()};
      mb->setJointPosMultiDof(i, quat);
      const btScalar w[3] = {u(rng), u(rng), u(rng)};
      mb->setJointVelMultiDof(i, w);
    }
    tether->RefreshKinematics();
    const int n = mb->getNumLinks();
    armature.assign(n, Eigen::Vector3d(5e-7, 1e-6, 1e-6).asDiagonal());
    loads.assign(n + 1, BodyLoad{});
    for (int b = 1; b <= n; ++b) {  // a stiff contact point 5 mm off each link's COM
      const Eigen::Vector3d r(0.005 * u(rng), 0.005 * u(rng), 0.003 * u(rng));
      Eigen::Matrix<double, 3, 6> Jp;
      Jp << -Skew(r), Eigen::Matrix3d::Identity();
      loads[b].inertia = Jp.transpose() * (2e-3 * Eigen::Matrix3d::Identity()) * Jp;
      loads[b].force = Jp.transpose() * Eigen::Vector3d(0, 0, 1e-5);
      loads[b].active = true;
    }
    BodyVelocities(*mb, &velocities);
    wrenches.assign(n + 1, Eigen::Matrix<double, 6, 1>::Zero());
    for (int b = 0; b <= n; ++b) wrenches[b][5] = -9.81e-3;
    tau.assign(6 + mb->getNumDofs(), 1e-7);
    x.assign(tau.size(), 0.0);
  }
};

void BM_Prepare(benchmark::State& state) {
  BentTether t(static_cast<int>(state.range(0)));
  ArticulatedSolver solver;
  for (auto _ : state) {
    solver.Prepare(*t.tether->multibody(), t.armature);
    solver.PrepareMotion({&t.velocities, &t.wrenches, 1e-3});
    benchmark::ClobberMemory();
  }
}

void BM_Solve(benchmark::State& state) {
  BentTether t(static_cast<int>(state.range(0)));
  ArticulatedSolver solver;
  solver.Prepare(*t.tether->multibody(), t.armature);
  solver.PrepareMotion({&t.velocities, &t.wrenches, 1e-3});
  for (auto _ : state) {
    solver.Solve(t.tau.data(), t.x.data(), &t.loads);
    benchmark::DoNotOptimize(t.x.data());
    benchmark::ClobberMemory();
  }
}

}  // namespace

BENCHMARK(BM_Prepare)->Arg(10)->Arg(30)->Arg(80)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Solve)->Arg(10)->Arg(30)->Arg(80)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
