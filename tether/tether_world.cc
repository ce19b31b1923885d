// Implicit joint springs between the unconstrained update and the constraint solve, or the whole
// velocity update of a tether in one solve (tether_world.h).
#include "tether/tether_world.h"

#include <algorithm>

#include "tether/collision_groups.h"
#include "tether/joint_springs.h"

namespace capsim::tether {

void TetherDynamicsWorld::AddSprings(JointSprings* springs) {
  if (std::find(springs_.begin(), springs_.end(), springs) == springs_.end()) springs_.push_back(springs);
}

void TetherDynamicsWorld::RemoveSprings(JointSprings* springs) {
  springs_.erase(std::remove(springs_.begin(), springs_.end(), springs), springs_.end());
  ForgetPose(springs->getMultiBodyA());
}

void TetherDynamicsWorld::ForgetPose(const btMultiBody* body) {
  posed_.erase(std::remove_if(posed_.begin(), posed_.end(), [&](const Posed& p) { return p.body == body; }),
               posed_.end());
}

void TetherDynamicsWorld::removeMultiBody(btMultiBody* body) {
  ForgetPose(body);
  btMultiBodyDynamicsWorld::removeMultiBody(body);
}

void TetherDynamicsWorld::PoseOf(const btMultiBody& body, std::vector<double>* q) {
  q->clear();
  const btVector3& p = body.getBasePos();
  const btQuaternion& r = body.getWorldToBaseRot();
  q->insert(q->end(), {p.x(), p.y(), p.z(), r.x(), r.y(), r.z(), r.w()});
  for (int i = 0; i < body.getNumLinks(); ++i) {
    const btMultibodyLink& link = body.getLink(i);
    q->insert(q->end(), link.m_jointPos, link.m_jointPos + link.m_posVarCount);
  }
  if (body.getNumLinks() == 0) return;
  // every joint moves the last link of a chain: a forward-kinematics pass at another pose shows here
  const btTransform& T = body.getLink(body.getNumLinks() - 1).m_cachedWorldTransform;
  const btVector3& o = T.getOrigin();
  q->insert(q->end(), {o.x(), o.y(), o.z()});
  for (int r = 0; r < 3; ++r) q->insert(q->end(), {T.getBasis()[r].x(), T.getBasis()[r].y(), T.getBasis()[r].z()});
}

TetherDynamicsWorld::Posed* TetherDynamicsWorld::FindPosed(btMultiBody* body) {
  for (Posed& p : posed_)
    if (p.body == body) return &p;
  return nullptr;
}

void TetherDynamicsWorld::ForwardKinematics(btMultiBody* body) {
  body->forwardKinematics(m_scratch_world_to_local, m_scratch_local_origin);
  Posed* p = FindPosed(body);
  if (!p) {
    posed_.push_back({body, {}});
    p = &posed_.back();
  }
  PoseOf(*body, &p->q);
}

void TetherDynamicsWorld::FindWholeStepBodies() {
  whole_.clear();
  if (!whole_step_) return;
  for (JointSprings* s : springs_) {
    if (!s->CanApplyWholeStep()) continue;
    // a multibody constraint on the body (other than its springs) makes solver rows, which need
    // Bullet's own articulated pass of it; and one spring set per body takes its whole step (two
    // would each apply the body's forces)
    btMultiBody* body = s->getMultiBodyA();
    bool alone = true;
    for (int c = 0; c < m_multiBodyConstraints.size(); ++c) {
      btMultiBodyConstraint* k = m_multiBodyConstraints[c];
      alone = alone && !(k != s && (k->getMultiBodyA() == body || k->getMultiBodyB() == body));
    }
    for (JointSprings* other : springs_) alone = alone && (other == s || other->getMultiBodyA() != body);
    if (alone) whole_.push_back(s);
  }
}

void TetherDynamicsWorld::ExcludeWholeStepBodies() {
  all_bodies_ = m_multiBodies;
  m_multiBodies.resize(0);
  for (int i = 0; i < all_bodies_.size(); ++i) {
    btMultiBody* body = all_bodies_[i];
    const bool whole = std::any_of(whole_.begin(), whole_.end(),
                                   [&](JointSprings* s) { return s->getMultiBodyA() == body; });
    if (!whole) m_multiBodies.push_back(body);
  }
}

void TetherDynamicsWorld::RestoreBodies() { m_multiBodies = all_bodies_; }

void TetherDynamicsWorld::updateAabbs() {
  for (int i = 0; i < m_collisionObjects.size(); ++i) {
    btCollisionObject* o = m_collisionObjects[i];
    if (o->getBroadphaseHandle()->m_collisionFilterGroup & kGroupChain) continue;
    if (m_forceUpdateAllAabbs || o->isActive()) updateSingleAabb(o);
  }
}

void TetherDynamicsWorld::predictUnconstraintMotion(btScalar timeStep) {
  FindWholeStepBodies();
  found_this_step_ = true;  // nothing between here and solveExternalForces changes the choice
  ExcludeWholeStepBodies();
  btMultiBodyDynamicsWorld::predictUnconstraintMotion(timeStep);
  RestoreBodies();
}

void TetherDynamicsWorld::solveExternalForces(btContactSolverInfo& info) {
  if (!found_this_step_) FindWholeStepBodies();
  found_this_step_ = false;
  ExcludeWholeStepBodies();
  btMultiBodyDynamicsWorld::solveExternalForces(info);
  RestoreBodies();
  for (JointSprings* s : springs_) {
    if (std::find(whole_.begin(), whole_.end(), s) == whole_.end()) {
      s->ApplyImplicitStep(info.m_timeStep);
      continue;
    }
    // what Bullet's pass would have done first: the link poses at this configuration (unless
    // they are already of it)
    btMultiBody* body = s->getMultiBodyA();
    const Posed* p = FindPosed(body);
    PoseOf(*body, &pose_scratch_);
    if (!p || p->q != pose_scratch_) ForwardKinematics(body);
    s->ApplyWholeStep(info.m_timeStep);
  }
}

}  // namespace capsim::tether
