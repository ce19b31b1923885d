#pragma once
// A minimal Bullet multibody world for tether tests: no floor unless added, gravity chosen by the
// test, the solver settings the simulator uses (2 friction directions, fixed order), and the
// implicit joint-spring hook of sim/world.cc (TetherDynamicsWorld).
#include <memory>

#include <bullet/BulletCollision/BroadphaseCollision/btDbvtBroadphase.h>
#include <bullet/BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <bullet/BulletCollision/CollisionDispatch/btDefaultCollisionConfiguration.h>
#include <bullet/BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <bullet/BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>

#include "tether/tether_world.h"

namespace capsim::tether::testing {

struct BareWorld {
  explicit BareWorld(const btVector3& gravity, int iterations = 50) {
    world = std::make_unique<TetherDynamicsWorld>(&dispatcher, &broadphase, &solver, &config);
    world->setGravity(gravity);
    world->getSolverInfo().m_numIterations = iterations;
    world->getSolverInfo().m_solverMode |=
        SOLVER_USE_2_FRICTION_DIRECTIONS | SOLVER_USE_ARTICULATED_WARMSTARTING;
    world->getSolverInfo().m_articulatedWarmstartingFactor = 1;
  }
  void Step(double dt) { world->stepSimulation(dt, 0, dt); }

  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btMultiBodyConstraintSolver solver;
  std::unique_ptr<TetherDynamicsWorld> world;
};

}  // namespace capsim::tether::testing
