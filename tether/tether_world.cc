// Implicit joint springs between the unconstrained update and the constraint solve (tether_world.h).
#include "tether/tether_world.h"

#include <algorithm>

#include "tether/joint_springs.h"

namespace capsim::tether {

void TetherDynamicsWorld::AddSprings(JointSprings* springs) {
  if (std::find(springs_.begin(), springs_.end(), springs) == springs_.end()) springs_.push_back(springs);
}

void TetherDynamicsWorld::RemoveSprings(JointSprings* springs) {
  springs_.erase(std::remove(springs_.begin(), springs_.end(), springs), springs_.end());
}

void TetherDynamicsWorld::solveExternalForces(btContactSolverInfo& info) {
  btMultiBodyDynamicsWorld::solveExternalForces(info);
  for (JointSprings* s : springs_) s->ApplyImplicitStep(info.m_timeStep);
}

}  // namespace capsim::tether
