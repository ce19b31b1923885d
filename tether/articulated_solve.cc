// Articulated-body solve with joint armature (see articulated_solve.h). At zero velocity and
// without gravity the bias terms vanish, so the three passes of RBDA Table 7.1 reduce to:
//   tip to root: U = IA S, D = S^T U + A, u = tau - S^T pA,
//                parent IA += X^T (IA - U D^-1 U^T) X,  parent pA += X^T (pA + U D^-1 u);
//   root:        a_0 = -IA_0^-1 pA_0 (floating base; its own generalized force enters pA_0 as -tau_0),
//                or a_0 = 0 (fixed base);
//   root to tip: a' = X a_parent, qdd = D^-1 (u - U^T a'), a = a' + S qdd.
#include "tether/articulated_solve.h"
#include "tether/spatial_math.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>  // cross
#include <Eigen/LU>  // 3x3 inverse

namespace capsim::tether {
void ArticulatedSolver::Solve(const btMultiBody& body, const std::vector<Eigen::Matrix3d>& armature,
                              const double* tau, double* x, const std::vector<BodyLoad>* loads) {
  const int n = body.getNumLinks();
  links_.resize(n);
  const bool fixed = body.hasFixedBase();

  // base: inertia about its COM in world axes
  const btTransform X_WB = body.getBaseWorldTransform();
  const Eigen::Vector3d p_base = ToEigenVector(X_WB.getOrigin());
  {
    const Eigen::Matrix3d R = ToEigenRotation(X_WB);
    base_.IA.setZero();
    base_.IA.topLeftCorner<3, 3>() = R * ToEigenVector(body.getBaseInertia()).asDiagonal() * R.transpose();
    base_.IA.bottomRightCorner<3, 3>() = body.getBaseMass() * Eigen::Matrix3d::Identity();
    base_.pA.setZero();
    if (!fixed)
      for (int k = 0; k < 6; ++k) base_.pA[k] = -tau[k];
  }
  // a Cartesian load is part of the body's own inertia and (with a minus sign: pA is the force the
  // body needs, at zero velocity) of its bias force, before the tip-to-root pass folds it in.
  auto add_load = [&](LinkScratch& s, int index) {
    if (!loads || index >= static_cast<int>(loads->size())) return;
    const BodyLoad& load = (*loads)[index];
    if (!load.active) return;
    s.IA += load.inertia;
    s.pA -= load.force;
  };
  add_load(base_, 0);
  for (int i = 0; i < n; ++i) {
    const btMultibodyLink& link = body.getLink(i);
    LinkScratch& s = links_[i];
    const Eigen::Matrix3d R = ToEigenRotation(link.m_cachedWorldTransform);
    const Eigen::Vector3d p = ToEigenVector(link.m_cachedWorldTransform.getOrigin());
    const Eigen::Vector3d p_parent =
        link.m_parent < 0 ? p_base : ToEigenVector(body.getLink(link.m_parent).m_cachedWorldTransform.getOrigin());
    s.r = p - p_parent;
    s.IA.setZero();
    s.IA.topLeftCorner<3, 3>() = R * ToEigenVector(link.m_inertiaLocal).asDiagonal() * R.transpose();
    s.IA.bottomRightCorner<3, 3>() = link.m_mass * Eigen::Matrix3d::Identity();
    s.pA.setZero();
    add_load(s, i + 1);
    s.S.setZero();
    for (int k = 0; k < link.m_dofCount; ++k) {
      s.S.col(k).head<3>() = R * ToEigenVector(link.m_axes[k].m_topVec);
      s.S.col(k).tail<3>() = R * ToEigenVector(link.m_axes[k].m_bottomVec);
    }
  }

  // tip to root (Bullet numbers every parent before its children)
  for (int i = n - 1; i >= 0; --i) {
    const btMultibodyLink& link = body.getLink(i);
    LinkScratch& s = links_[i];
    const int m = link.m_dofCount;
    Mat6 Ia = s.IA;
    Vec6 pa = s.pA;
    if (m > 0) {
      // unused dofs (m < 3) have zero columns in S and U; an identity pad keeps D invertible
      // without coupling them to anything.
      s.U = s.IA * s.S;
      Eigen::Matrix3d D = s.S.transpose() * s.U;
      if (i < static_cast<int>(armature.size())) D.topLeftCorner(m, m) += armature[i].topLeftCorner(m, m);
      for (int k = m; k < 3; ++k) D(k, k) = 1;
      s.Dinv = D.inverse();
      s.u.setZero();
      for (int k = 0; k < m; ++k) s.u[k] = tau[6 + link.m_dofOffset + k] - s.S.col(k).dot(s.pA);
      const Mat63 UDinv = s.U * s.Dinv;
      Ia -= UDinv * s.U.transpose();
      pa += UDinv * s.u;
    }
    // shift from this COM to the parent COM: X^T Ia X, X^T pa
    Mat6 X = Mat6::Identity();
    X.bottomLeftCorner<3, 3>() = -Skew(s.r);
    LinkScratch& parent = link.m_parent < 0 ? base_ : links_[link.m_parent];
    parent.IA += X.transpose() * Ia * X;
    parent.pA += X.transpose() * pa;
  }

  // root
  if (fixed) {
    base_.a.setZero();
    for (int k = 0; k < 6; ++k) x[k] = 0;
  } else {
    base_.a = -base_.IA.ldlt().solve(base_.pA);
    for (int k = 0; k < 6; ++k) x[k] = base_.a[k];
  }

  // root to tip
  for (int i = 0; i < n; ++i) {
    const btMultibodyLink& link = body.getLink(i);
    LinkScratch& s = links_[i];
    const LinkScratch& parent = link.m_parent < 0 ? base_ : links_[link.m_parent];
    Vec6 a = parent.a;
    a.tail<3>() -= s.r.cross(parent.a.head<3>());  // v_C = v_P + omega x r = v_P - r x omega
    const int m = link.m_dofCount;
    if (m > 0) {
      const Eigen::Vector3d qdd = s.Dinv * (s.u - s.U.transpose() * a);
      for (int k = 0; k < m; ++k) x[6 + link.m_dofOffset + k] = qdd[k];
      a += s.S * qdd;
    }
    s.a = a;
  }
}

}  // namespace capsim::tether
