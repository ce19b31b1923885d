#pragma once
// A btMultiBodyDynamicsWorld that integrates the tether's joint springs implicitly inside the step.
//
// Bullet 3.24's step (btMultiBodyDynamicsWorld::solveConstraints) is: solveExternalForces (forward
// kinematics, gravity, the articulated-body pass that turns the applied forces into the
// unconstrained velocities v_free), then the constraint solve (contacts, rows) on those velocities,
// then position integration. The backward-Euler spring update (joint_springs.h) belongs exactly
// between the first two: it needs v_free and must be seen by the contacts. solveExternalForces is
// virtual, so this world calls every registered JointSprings::ApplyImplicitStep right after it.
//
// Whole step (the default where it applies: JointSprings::CanApplyWholeStep, a tether without
// Bullet colliders, i.e. on the soft contacts or touching nothing, and no multibody constraint
// other than its springs): Bullet's pass for v_free is
// then redundant work, ~0.3 us per link (a third of a 20-link step), so the body leaves Bullet's
// per-body loops of solveExternalForces and predictUnconstraintMotion (the prediction only feeds
// colliders) and JointSprings::ApplyWholeStep does its velocity update in the one solve. The
// position integration stays Bullet's.
#include <vector>

#include <bullet/BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>

namespace capsim::tether {

class JointSprings;

class TetherDynamicsWorld : public btMultiBodyDynamicsWorld {
 public:
  using btMultiBodyDynamicsWorld::btMultiBodyDynamicsWorld;

  void AddSprings(JointSprings* springs);
  void RemoveSprings(JointSprings* springs);

  // false: every tether takes Bullet's pass and then ApplyImplicitStep (the two-stage update; for
  // comparisons and tests). Default true.
  void SetWholeStep(bool on) { whole_step_ = on; }
  // bodies that took the whole step in the last step
  int WholeStepBodies() const { return static_cast<int>(whole_.size()); }
  // body->forwardKinematics, remembering the pose it was done at: the whole step does not redo it
  // while the body's base pose, joint positions and last link's cached transform are unchanged
  // (TetherBody::RefreshKinematics after a step, then this step's pass at the same pose; the
  // cached transform catches a forwardKinematics at another pose by someone else).
  void ForwardKinematics(btMultiBody* body);
  void removeMultiBody(btMultiBody* body) override;

  void solveExternalForces(btContactSolverInfo& info) override;
  void predictUnconstraintMotion(btScalar timeStep) override;
  // Bullet's, but for the chain's bodies (kGroupChain): ChainColliders::Update poses them and sets
  // their bounds, tighter than Bullet's (grown by its 2 cm breaking threshold), which would pair
  // every link with the three next on either side.
  void updateAabbs() override;

 private:
  // the registered springs whose bodies take the whole step, into whole_
  void FindWholeStepBodies();
  // m_multiBodies without the whole-step bodies (same order otherwise) until RestoreBodies
  void ExcludeWholeStepBodies();
  void RestoreBodies();

  std::vector<JointSprings*> springs_;
  std::vector<JointSprings*> whole_;
  bool whole_step_ = true;
  bool found_this_step_ = false;  // whole_ from this step's predictUnconstraintMotion
  struct Posed {
    btMultiBody* body = nullptr;
    std::vector<double> q;  // base position, base quaternion, joint positions
  };
  // base position and quaternion, joint positions, the last link's cached origin and basis
  static void PoseOf(const btMultiBody& body, std::vector<double>* q);
  void ForgetPose(const btMultiBody* body);
  Posed* FindPosed(btMultiBody* body);
  std::vector<Posed> posed_;
  std::vector<double> pose_scratch_;
  btAlignedObjectArray<btMultiBody*> all_bodies_;
};

}  // namespace capsim::tether
