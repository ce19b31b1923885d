#pragma once
// x = (M(q) + A)^-1 tau for a btMultiBody in O(links): the articulated-body algorithm (Featherstone,
// Rigid Body Dynamics Algorithms, Table 7.1) at zero velocity and without gravity, with a
// symmetric joint-space "armature" block A_i added to each joint's D_i = S_i^T I^A_i S_i + A_i.
// With A = 0 it is Bullet's calcAccelerationDeltasMultiDof (checked in
// tests/tether/articulated_solve_test.cc); with A != 0 it is the operator that backward Euler
// needs for joint-diagonal (per-joint block) springs and dampers, which Bullet lacks.
//
// Spatial convention (ours, independent of Bullet's internals): motion vectors (omega, v) and force
// vectors (torque, force) in world axes, each link's quantities about its own centre of mass. The
// shift from the parent COM P to the child COM C by r = C - P is, for motion,
//   X = [I 0; -[r]x I]   (v_C = v_P + omega x r),   and for force X^T = [I [r]x; 0 I].
// A link's inertia about its COM is diag(R I_body R^T, m I3). Joint dof k of link i moves it by
// S_k = (R_i top_k, R_i bottom_k), from Bullet's m_axes (child frame, linear part at the COM);
// spherical joints with orthonormal axes (Bullet's) are solved about their pivot instead, where
// S = [R_i axes; 0] (articulated_solve.cc: the same algebra, better conditioned).
// Generalized coordinates follow Bullet's velocity vector: base (omega_W, v_W of the base COM),
// then each link's dofs.
//
// Uses the link poses cached by btMultiBody::forwardKinematics (m_cachedWorldTransform) and the
// base pose: call it at the configuration the caller means.
#include <vector>

#include <Eigen/Core>
#include <bullet/BulletDynamics/Featherstone/btMultiBody.h>

namespace capsim::tether {

// A Cartesian load on one body (link or base) for Solve: an added spatial inertia B (symmetric,
// positive semi-definite) and an applied spatial force f, both about the body's COM in world axes,
// (omega, v) / (torque, force) order. Solve then returns x with (M + A + sum J_b^T B_b J_b) x =
// tau + sum J_b^T f_b, J_b the body's spatial (COM) Jacobian. B = h J_p^T D J_p is how backward Euler
// sees a point spring-damper of impedance D at a contact point p on the body (tether/soft_contacts.h).
struct BodyLoad {
  Eigen::Matrix<double, 6, 6> inertia = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> force = Eigen::Matrix<double, 6, 1>::Zero();
  bool active = false;  // false: ignored (no load on this body)
};

class ArticulatedSolver {
 public:
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  using Mat6 = Eigen::Matrix<double, 6, 6>;

  // armature: per multibody link, a dofCount x dofCount symmetric block in the joint's axes
  // (links at index >= armature.size(): zero).
  // tau and x: 6 + body.getNumDofs() entries (Bullet's ordering). Base entries of a fixed-base body
  // are ignored in tau and zero in x. loads (may be null): per body, index multibody link + 1
  // (0 = the base), size getNumLinks() + 1.
  void Solve(const btMultiBody& body, const std::vector<Eigen::Matrix3d>& armature,
             const double* tau, double* x, const std::vector<BodyLoad>* loads = nullptr) {
    Prepare(body, armature);
    Solve(tau, x, loads);
  }
  // The same in two parts, for several solves at one pose (the soft contacts' passes): the body's
  // geometry, inertias and armature at its cached pose, then any number of solves with it.
  void Prepare(const btMultiBody& body, const std::vector<Eigen::Matrix3d>& armature);

  // The body's motion over a step h, for a velocity update in the same solve (the articulated
  // solve of a whole backward-Euler step, instead of Bullet's pass for v_free followed by ours):
  // with it, the following Solves return x with
  //   (M + A + sum J^T B J) x = tau + sum J^T f + h (Q_applied - C(q, v) v),
  // C v the Coriolis, centrifugal and gyroscopic terms at the body velocities v, Q_applied the
  // generalized force of the applied wrenches. velocities and wrenches: per body, index link + 1
  // (0 = the base), (omega, v of the COM) and (torque about the COM, force), world axes. Joint
  // torques are not read: they belong in tau. Only for bodies where CanSolveMotion holds.
  struct Motion {
    const std::vector<Vec6>* velocities = nullptr;
    const std::vector<Vec6>* wrenches = nullptr;
    double h = 0;
  };
  // (The next Prepare clears it: Solves are then at zero velocity and without wrenches again.)
  void PrepareMotion(const Motion& motion);
  // Whether PrepareMotion supports the body: every joint spherical (in Bullet's layout) or fixed.
  static bool CanSolveMotion(const btMultiBody& body);
  void Solve(const double* tau, double* x, const std::vector<BodyLoad>* loads = nullptr);

  // Spatial velocity change (omega, v of the COM, world axes) of multibody link `link` (-1: the
  // base) in the last Solve's x: J_b x (with motion too: the body velocity J_b (v + x) at this
  // pose, which is what the loads' impedance B acts on).
  const Vec6& BodyDelta(int link) const { return link < 0 ? base_.a : links_[link].a; }

 private:
  using Mat63 = Eigen::Matrix<double, 6, 3>;
  struct LinkScratch {
    // from Prepare
    int parent = -1, dofs = 0, dof_offset = 0;  // multibody parent, dof count, index in x
    Mat6 I = Mat6::Zero();    // the body's own spatial inertia about its COM, W
    Eigen::Vector3d r;        // COM of this link minus COM of its parent, W
    bool pivot = false;       // a spherical joint, solved about its pivot (articulated_solve.cc)
    Eigen::Matrix3d R, Abar;  // pivot: joint axes in W, armature in W
    Eigen::Vector3d d;        // pivot: pivot -> COM, W
    Mat63 S;                  // other joints: motion subspace (first dofCount columns used)
    Eigen::Matrix3d armature; // other joints: the dofCount block
    // from PrepareMotion, each times h: the bias force (omega x I omega - applied wrench) and the
    // velocity-product accelerations (pivot: of the pivot from the parent, c_r; of the child's
    // rotation, c_w = omega_parent x omega_rel; of its COM about the pivot, c_d; fixed: c_r only)
    Vec6 p_motion = Vec6::Zero();
    Eigen::Vector3d c_r = Eigen::Vector3d::Zero(), c_w = Eigen::Vector3d::Zero(), c_d = Eigen::Vector3d::Zero();
    Vec6 kappa = Vec6::Zero();  // h Jdot v: the body's acceleration at x = 0, times h
    // per Solve
    Mat6 IA;                  // articulated inertia about the COM
    Vec6 pA;                  // articulated bias force
    Eigen::Matrix3d G, Irt;   // pivot: (Irr + Abar)^-1, Irt about the pivot
    Eigen::Vector3d tau_W, p_rot;  // pivot: joint force in W, rotational bias about the pivot
    Mat63 U;                  // other joints: U = IA S
    Eigen::Matrix3d Dinv;     // other joints: (S^T IA S + A)^-1
    Eigen::Vector3d u;        // other joints: tau_i - S^T pA
    Vec6 a = Vec6::Zero();    // spatial acceleration (BodyDelta)
  };
  std::vector<LinkScratch> links_;
  LinkScratch base_;
  bool fixed_ = true;
  bool motion_ = false;  // PrepareMotion since the last Prepare
  // per link, whether its joint is solved about the pivot, and its axes and pivot -> COM in the
  // child frame; cached for layout_body_ (a body's joints do not change)
  struct JointLayout {
    bool pivot = false;
    Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
    Eigen::Vector3d d_local = Eigen::Vector3d::Zero();
  };
  void CacheJointLayout(const btMultiBody& body);
  std::vector<JointLayout> layout_;
  const btMultiBody* layout_body_ = nullptr;
};

}  // namespace capsim::tether
