#pragma once
// A btMultiBodyDynamicsWorld that integrates the tether's joint springs implicitly inside the step.
//
// Bullet 3.24's step (btMultiBodyDynamicsWorld::solveConstraints) is: solveExternalForces (forward
// kinematics, gravity, the articulated-body pass that turns the applied forces into the
// unconstrained velocities v_free), then the constraint solve (contacts, rows) on those velocities,
// then position integration. The backward-Euler spring update (joint_springs.h) belongs exactly
// between the first two: it needs v_free and must be seen by the contacts. solveExternalForces is
// virtual, so this world calls every registered JointSprings::ApplyImplicitStep right after it.
// Nothing else differs from the base class.
#include <vector>

#include <bullet/BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>

namespace capsim::tether {

class JointSprings;

class TetherDynamicsWorld : public btMultiBodyDynamicsWorld {
 public:
  using btMultiBodyDynamicsWorld::btMultiBodyDynamicsWorld;

  void AddSprings(JointSprings* springs);
  void RemoveSprings(JointSprings* springs);

  void solveExternalForces(btContactSolverInfo& info) override;

 private:
  std::vector<JointSprings*> springs_;
};

}  // namespace capsim::tether
