// Articulated-body solve with joint armature (see articulated_solve.h). At zero velocity and
// without gravity the bias terms vanish, so the three passes of RBDA Table 7.1 reduce to:
//   tip to root: U = IA S, D = S^T U + A, u = tau - S^T pA,
//                parent IA += X^T (IA - U D^-1 U^T) X,  parent pA += X^T (pA + U D^-1 u);
//   root:        a_0 = -IA_0^-1 pA_0 (floating base; its own generalized force enters pA_0 as -tau_0),
//                or a_0 = 0 (fixed base);
//   root to tip: a' = X a_parent, qdd = D^-1 (u - U^T a'), a = a' + S qdd.
// Spherical joints (every tether joint) use the same recursion written about the joint's pivot P,
// where S = [R; 0] (R: the joint axes in world) and the joint absorbs all rotation. With the
// child's articulated inertia about P, [Irr Irt; Itr Itt], the armature in world axes
// Abar = R A R^T and G = (Irr + Abar)^-1, the projected inertia and bias are
//   Ia = [Abar G Irr, Abar G Irt; Itr G Abar, Itt - Itr G Irt],
//   pa = (Abar G p_r + Irr G tau_W, p_t + Itr G (tau_W - p_r)),
// and the child's angular acceleration is omega_C' = G (Abar omega' + tau_W - p_r - Irt v'_P).
// These are the textbook IA - U D^-1 U^T, pA + U D^-1 u and a' + S qdd with the cancellations
// done by hand: in the COM form the rotational blocks come out of subtracting nearly equal
// numbers. When stiff contact loads hold every link (h D ~ 6x the link's mass) the COM form with
// dense 6x6 shifts loses ~4x per link: against a dense solve of a 30-link chain
// (tests/tether/articulated_solve_test.cc, LongLoadedChainMatchesADenseSolve; |x - x_dense| /
// |x_dense|, free root / clamped) it is off by 4.5e-2 / 1.1e-4, enough to blow light tethers up.
// Either change alone removes most of it: the COM form with the block shifts below 3.9e-9 /
// 4.9e-11, the pivot form with dense shifts 1.4e-11 / 6.9e-13; both (this file) 1.4e-11 / 6.9e-13.
// The shift of an inertia by X = [1 0; -[r]x 1] is done in 3x3 blocks: with I = [A B; B^T C],
//   X^T I X = [A - B [r]x + [r]x B^T - [r]x C [r]x, B + [r]x C; ., C],  X^T p = (p_r + r x p_t, p_t).
#include "tether/articulated_solve.h"
#include "common/skew.h"
#include "tether/bullet_convert.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>  // cross
#include <Eigen/LU>  // 3x3 inverse

#include <stdexcept>
#include <string>

namespace capsim::tether {
namespace {

using Mat6 = ArticulatedSolver::Mat6;
using Vec6 = ArticulatedSolver::Vec6;

// out += X^T I X for X = [1 0; -[r]x 1] (see the top of the file).
void AddShiftedInertia(const Mat6& I, const Eigen::Vector3d& r, Mat6* out) {
  const Eigen::Matrix3d R = Skew(r);
  const Eigen::Matrix3d A = I.topLeftCorner<3, 3>(), B = I.topRightCorner<3, 3>(), C = I.bottomRightCorner<3, 3>();
  const Eigen::Matrix3d RC = R * C;
  const Eigen::Matrix3d BR = B * R;
  const Eigen::Matrix3d Bp = B + RC;
  out->topLeftCorner<3, 3>() += A - BR - BR.transpose() - RC * R;  // R B^T = -(B R)^T
  out->topRightCorner<3, 3>() += Bp;
  out->bottomLeftCorner<3, 3>() += Bp.transpose();
  out->bottomRightCorner<3, 3>() += C;
}

Mat6 ShiftedInertia(const Mat6& I, const Eigen::Vector3d& r) {
  Mat6 out = Mat6::Zero();
  AddShiftedInertia(I, r, &out);
  return out;
}

// X^T p
Vec6 ShiftedForce(const Vec6& p, const Eigen::Vector3d& r) {
  Vec6 out = p;
  out.head<3>() += r.cross(p.tail<3>());
  return out;
}

// The pivot form needs S = [R_J; 0] about the pivot with orthonormal joint axes R_J (Bullet's
// setupSpherical: the child's unit axes, bottom = top x d); other layouts take the general path.
bool PivotLayout(const btMultibodyLink& link, Eigen::Matrix3d* axes, Eigen::Vector3d* d_local) {
  if (link.m_dofCount != 3 || link.m_jointType != btMultibodyLink::eSpherical) return false;
  *d_local = ToEigen(link.m_dVector);  // pivot -> COM, child frame
  bool bottoms_match = true;
  for (int k = 0; k < 3; ++k) {
    axes->col(k) = ToEigen(link.m_axes[k].m_topVec);
    bottoms_match = bottoms_match && (ToEigen(link.m_axes[k].m_bottomVec) - axes->col(k).cross(*d_local)).norm() <=
                                         1e-12 * (1 + d_local->norm());
  }
  return bottoms_match && (axes->transpose() * *axes - Eigen::Matrix3d::Identity()).norm() <= 1e-12;
}

}  // namespace

void ArticulatedSolver::CacheJointLayout(const btMultiBody& body) {
  // constant for a body: checked once, not every step
  layout_body_ = &body;
  layout_.assign(body.getNumLinks(), JointLayout{});
  for (int i = 0; i < body.getNumLinks(); ++i)
    layout_[i].pivot = PivotLayout(body.getLink(i), &layout_[i].axes, &layout_[i].d_local);
}

bool ArticulatedSolver::CanSolveMotion(const btMultiBody& body) {
  Eigen::Matrix3d axes;
  Eigen::Vector3d d;
  for (int i = 0; i < body.getNumLinks(); ++i)
    if (body.getLink(i).m_dofCount != 0 && !PivotLayout(body.getLink(i), &axes, &d)) return false;
  return true;
}

void ArticulatedSolver::PrepareMotion(const Motion& motion) {
  const double h = motion.h;
  const std::vector<Vec6>& v = *motion.velocities;
  const std::vector<Vec6>& w = *motion.wrenches;
  if (v.size() != links_.size() + 1 || w.size() != links_.size() + 1)
    throw std::logic_error("ArticulatedSolver::PrepareMotion: expected a velocity and a wrench per body (links + 1)");
  auto bias_force = [&](const LinkScratch& s, int index) {
    const Eigen::Vector3d omega = v[index].head<3>();
    Vec6 p;
    p.head<3>() = omega.cross(s.I.topLeftCorner<3, 3>() * omega) - w[index].head<3>();
    p.tail<3>() = -w[index].tail<3>();
    return Vec6(h * p);
  };
  base_.p_motion = fixed_ ? Vec6::Zero() : bias_force(base_, 0);
  base_.kappa.setZero();  // the base's own velocity is J_0 v: no Jdot
  for (int i = 0; i < static_cast<int>(links_.size()); ++i) {
    LinkScratch& s = links_[i];
    s.p_motion = bias_force(s, i + 1);
    const Eigen::Vector3d omega_parent = v[s.parent + 1].head<3>(), omega = v[i + 1].head<3>();
    if (s.pivot) {
      // the rigid-body accelerations at zero joint acceleration: the pivot as a point of the
      // parent, the child's rotation (d/dt (R u) = R u' + omega x R u, and omega x omega_rel =
      // omega_parent x omega_rel) and its COM as a point of the child
      const Eigen::Vector3d r_pivot = s.r - s.d;
      s.c_r = h * omega_parent.cross(omega_parent.cross(r_pivot));
      s.c_w = h * omega_parent.cross(omega - omega_parent);
      s.c_d = h * omega.cross(omega.cross(s.d));
    } else {
      if (s.dofs != 0)
        throw std::logic_error("ArticulatedSolver::PrepareMotion: link " + std::to_string(i) +
                               ": expected a spherical joint in Bullet's layout or a fixed one (CanSolveMotion)");
      s.c_r = h * omega_parent.cross(omega_parent.cross(s.r));  // a fixed joint
      s.c_w.setZero();
      s.c_d.setZero();
    }
    // kappa = h Jdot v, the forward pass below at x = 0 (parents come first)
    const Vec6& kp = s.parent < 0 ? base_.kappa : links_[s.parent].kappa;
    if (s.pivot) {
      const Eigen::Vector3d k_pivot = kp.tail<3>() - (s.r - s.d).cross(kp.head<3>()) + s.c_r;
      s.kappa.head<3>() = kp.head<3>() + s.c_w;
      s.kappa.tail<3>() = k_pivot + s.kappa.head<3>().cross(s.d) + s.c_d;
    } else {
      s.kappa.head<3>() = kp.head<3>();
      s.kappa.tail<3>() = kp.tail<3>() - s.r.cross(kp.head<3>()) + s.c_r;
    }
  }
  motion_ = true;
}

void ArticulatedSolver::Prepare(const btMultiBody& body, const std::vector<Eigen::Matrix3d>& armature) {
  const int n = body.getNumLinks();
  links_.resize(n);
  fixed_ = body.hasFixedBase();
  motion_ = false;
  if (layout_body_ != &body || static_cast<int>(layout_.size()) != n) CacheJointLayout(body);

  // base: inertia about its COM in world axes
  const btTransform X_WB = body.getBaseWorldTransform();
  const Eigen::Vector3d p_base = ToEigen(X_WB.getOrigin());
  {
    const Eigen::Matrix3d R = ToEigenRotation(X_WB);
    base_.I.setZero();
    base_.I.topLeftCorner<3, 3>() = R * ToEigen(body.getBaseInertia()).asDiagonal() * R.transpose();
    base_.I.bottomRightCorner<3, 3>() = body.getBaseMass() * Eigen::Matrix3d::Identity();
  }
  for (int i = 0; i < n; ++i) {
    const btMultibodyLink& link = body.getLink(i);
    LinkScratch& s = links_[i];
    const Eigen::Matrix3d R = ToEigenRotation(link.m_cachedWorldTransform);
    const Eigen::Vector3d p = ToEigen(link.m_cachedWorldTransform.getOrigin());
    const Eigen::Vector3d p_parent =
        link.m_parent < 0 ? p_base : ToEigen(body.getLink(link.m_parent).m_cachedWorldTransform.getOrigin());
    s.parent = link.m_parent;
    s.dofs = link.m_dofCount;
    s.dof_offset = 6 + link.m_dofOffset;
    s.r = p - p_parent;
    s.I.setZero();
    s.I.topLeftCorner<3, 3>() = R * ToEigen(link.m_inertiaLocal).asDiagonal() * R.transpose();
    s.I.bottomRightCorner<3, 3>() = link.m_mass * Eigen::Matrix3d::Identity();
    s.pivot = layout_[i].pivot;
    if (s.pivot) {
      s.R = R * layout_[i].axes;
      s.d = R * layout_[i].d_local;
    }
    const bool has_armature = i < static_cast<int>(armature.size());
    if (s.pivot) {
      s.Abar = has_armature ? Eigen::Matrix3d(s.R * armature[i] * s.R.transpose()) : Eigen::Matrix3d::Zero();
    } else {
      s.S.setZero();
      for (int k = 0; k < s.dofs; ++k) {
        s.S.col(k).head<3>() = R * ToEigen(link.m_axes[k].m_topVec);
        s.S.col(k).tail<3>() = R * ToEigen(link.m_axes[k].m_bottomVec);
      }
      s.armature = has_armature ? armature[i] : Eigen::Matrix3d::Zero();
    }
  }
}

void ArticulatedSolver::Solve(const double* tau, double* x, const std::vector<BodyLoad>* loads) {
  const int n = static_cast<int>(links_.size());
  // a Cartesian load is part of the body's own inertia and (with a minus sign: pA is the force the
  // body needs, at zero velocity) of its bias force, before the tip-to-root pass folds it in.
  auto start = [&](LinkScratch& s, int index) {
    s.IA = s.I;
    if (motion_)
      s.pA = s.p_motion;
    else
      s.pA.setZero();
    if (!loads || index >= static_cast<int>(loads->size())) return;
    const BodyLoad& load = (*loads)[index];
    if (!load.active) return;
    s.IA += load.inertia;
    s.pA -= load.force;
    // the load's impedance acts on J_b x = a - kappa (BodyDelta), not on the acceleration a
    if (motion_) s.pA -= load.inertia * s.kappa;
  };
  start(base_, 0);
  if (!fixed_)
    for (int k = 0; k < 6; ++k) base_.pA[k] -= tau[k];
  for (int i = 0; i < n; ++i) start(links_[i], i + 1);

  // tip to root (Bullet numbers every parent before its children)
  for (int i = n - 1; i >= 0; --i) {
    LinkScratch& s = links_[i];
    const int m = s.dofs;
    LinkScratch& parent = s.parent < 0 ? base_ : links_[s.parent];
    if (s.pivot) {
      const Mat6 IP = ShiftedInertia(s.IA, s.d);  // about the pivot
      // with motion: the COM's centripetal acceleration about the pivot as a bias, and the
      // rotation's velocity product c_w as an armature force (both enter only as IA c, A c)
      const Vec6 pP = ShiftedForce(motion_ ? Vec6(s.pA + s.IA.rightCols<3>() * s.c_d) : s.pA, s.d);
      const Eigen::Matrix3d Irr = IP.topLeftCorner<3, 3>();
      s.Irt = IP.topRightCorner<3, 3>();
      s.G = (Irr + s.Abar).inverse();
      s.tau_W = s.R * Eigen::Vector3d(tau[s.dof_offset], tau[s.dof_offset + 1], tau[s.dof_offset + 2]);
      if (motion_) s.tau_W += s.Abar * s.c_w;
      s.p_rot = pP.head<3>();
      const Eigen::Matrix3d AG = s.Abar * s.G;
      const Eigen::Matrix3d Arr = AG * Irr;
      const Eigen::Matrix3d Art = AG * s.Irt;
      const Eigen::Matrix3d Att = IP.bottomRightCorner<3, 3>() - s.Irt.transpose() * s.G * s.Irt;
      Mat6 Ia;
      Ia.topLeftCorner<3, 3>() = 0.5 * (Arr + Arr.transpose());
      Ia.topRightCorner<3, 3>() = Art;
      Ia.bottomLeftCorner<3, 3>() = Art.transpose();
      Ia.bottomRightCorner<3, 3>() = 0.5 * (Att + Att.transpose());
      Vec6 pa;
      pa.head<3>() = AG * s.p_rot + Irr * (s.G * s.tau_W);
      pa.tail<3>() = pP.tail<3>() + s.Irt.transpose() * (s.G * (s.tau_W - s.p_rot));
      if (motion_) pa += Ia.rightCols<3>() * s.c_r;
      const Eigen::Vector3d r_pivot = s.r - s.d;  // parent COM -> pivot
      AddShiftedInertia(Ia, r_pivot, &parent.IA);
      parent.pA += ShiftedForce(pa, r_pivot);
      continue;
    }
    Mat6 Ia = s.IA;
    Vec6 pa = s.pA;
    if (m > 0) {
      // unused dofs (m < 3) have zero columns in S and U; an identity pad keeps D invertible
      // without coupling them to anything.
      s.U = s.IA * s.S;
      Eigen::Matrix3d D = s.S.transpose() * s.U;
      D.topLeftCorner(m, m) += s.armature.topLeftCorner(m, m);
      for (int k = m; k < 3; ++k) D(k, k) = 1;
      s.Dinv = D.inverse();
      s.u.setZero();
      for (int k = 0; k < m; ++k) s.u[k] = tau[s.dof_offset + k] - s.S.col(k).dot(s.pA);
      const Mat63 UDinv = s.U * s.Dinv;
      Ia -= UDinv * s.U.transpose();
      pa += UDinv * s.u;
    }
    if (motion_) pa += Ia.rightCols<3>() * s.c_r;  // fixed joints only (CanSolveMotion)
    AddShiftedInertia(Ia, s.r, &parent.IA);
    parent.pA += ShiftedForce(pa, s.r);
  }

  // root
  if (fixed_) {
    base_.a.setZero();
    for (int k = 0; k < 6; ++k) x[k] = 0;
  } else {
    base_.a = -base_.IA.ldlt().solve(base_.pA);
    for (int k = 0; k < 6; ++k) x[k] = base_.a[k];
  }

  // root to tip
  for (int i = 0; i < n; ++i) {
    LinkScratch& s = links_[i];
    const LinkScratch& parent = s.parent < 0 ? base_ : links_[s.parent];
    const int m = s.dofs;
    if (s.pivot) {
      const Eigen::Vector3d w_parent = parent.a.head<3>();
      // the pivot's acceleration (from the parent's COM: v_P = v_parent + omega x (s.r - d))
      Eigen::Vector3d v_pivot = parent.a.tail<3>() - (s.r - s.d).cross(w_parent);
      if (motion_) v_pivot += s.c_r;
      const Eigen::Vector3d w = s.G * (s.Abar * w_parent + s.tau_W - s.p_rot - s.Irt * v_pivot);
      const Eigen::Vector3d qdd = s.R.transpose() * (motion_ ? Eigen::Vector3d(w - w_parent - s.c_w) : Eigen::Vector3d(w - w_parent));
      for (int k = 0; k < 3; ++k) x[s.dof_offset + k] = qdd[k];
      s.a.head<3>() = w;
      s.a.tail<3>() = v_pivot + w.cross(s.d);
      if (motion_) s.a.tail<3>() += s.c_d;
      continue;
    }
    Vec6 a = parent.a;
    a.tail<3>() -= s.r.cross(parent.a.head<3>());  // v_C = v_P + omega x r = v_P - r x omega
    if (motion_) a.tail<3>() += s.c_r;
    if (m > 0) {
      const Eigen::Vector3d qdd = s.Dinv * (s.u - s.U.transpose() * a);
      for (int k = 0; k < m; ++k) x[s.dof_offset + k] = qdd[k];
      a += s.S * qdd;
    }
    s.a = a;
  }
  if (motion_) {  // BodyDelta: J_b x
    base_.a -= base_.kappa;
    for (LinkScratch& s : links_) s.a -= s.kappa;
  }
}

}  // namespace capsim::tether
