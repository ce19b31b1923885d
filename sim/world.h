#pragma once
// The physics world of one scene: a btMultiBodyDynamicsWorld (Featherstone) holding the tether +
// capsule multibody (tether/tether_builder.h), the floor and barriers as static boxes, and the arm
// as a kinematic position servo (sim/arm_body.h) carrying the EPM. Each Step():
//   1. the arm servo moves toward the streamed joint targets within its speed limits;
//   2. the magnetic wrench on the capsule magnet (magnetics::CalcWrench, the scene's model) is
//      applied to the capsule link: force at the COM plus the moment of the magnet's offset from
//      the COM (Bullet's link forces act at the COM, in W); its reaction is kept for the EPM;
//   3. exactly one fixed step: stepSimulation(dt, 0) (no accumulator, no interpolation; forces are
//      cleared after it, so nothing stale carries over);
//   4. state checks: every coordinate finite, joint rates below the blow-up threshold (Bullet clamps
//      rates at the max coordinate velocity instead of producing NaN), capsule inside the world box.
// Deterministic: fixed solver order, one thread, no randomization; the same scene gives a
// bit-identical StateHash().
//
// Bullet globals set here (process-wide): the combined friction of a contact is the smaller of the
// two coefficients (as ODE/Gazebo, the paper's engine, does) instead of Bullet's product.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "magnetics/wrench.h"
#include "scene/urdf_chain_loader.h"
#include "sim/arm_body.h"
#include "sim/arm_colliders.h"
#include "scene/scene.h"
#include "tether/tether_builder.h"

class btMultiBodyDynamicsWorld;
class btCollisionObject;
class btCollisionShape;

namespace capsim::sim {

struct ArmModel {
  controller::KinematicChain chain;
  std::vector<ArmLinkInertial> inertials;  // per link; empty: nominal (the servo is kinematic)
};

struct WorldOptions {
  // kImplicit (the product); the others exist for comparisons and make the tether touch through
  // Bullet's contacts whatever tether.contact says (soft contacts live in the implicit pass)
  tether::SpringMode spring_mode = tether::SpringMode::kImplicit;
  double blow_up_rate = 500;          // rad/s or m/s: any generalized speed above it fails the step
  double world_margin = 1.0;          // m: the world box is the static geometry's box grown by this
  double contact_threshold = 1e-3;    // m: see TetherBuildOptions
};

enum class StepStatus { kOk, kNonFinite, kBlowUp, kOutOfWorld, kBadMagnetInput, kArmContact };

struct StepResult {
  StepStatus status = StepStatus::kOk;
  std::string message;  // empty when kOk, else names the step and the body
  bool ok() const { return status == StepStatus::kOk; }
};

// What the arm's colliders touched over the run (arm.on_contact: report; with stop, the run ends at
// the first).
struct ArmContactReport {
  std::int64_t steps = 0;  // steps in which some link or the EPM penetrated something
  std::string first;       // the first: "link 'epm' touched 'plate' at t = 9.132 s, depth 0.41 mm"
  double max_depth = 0;    // m, the deepest penetration
};

struct TetherEnergy {
  double kinetic = 0;  // J, tether links and capsule
  double gravity = 0;  // J, relative to z = 0
  double elastic = 0;  // J, joint springs and the tether's soft contacts
  double total() const { return kinetic + gravity + elastic; }
};

class World {
 public:
  // arm may be null: then the EPM stays at the pose given by SetEpmPose (default: far above, 10 m).
  // Throws SceneError (naming scene.file and the field) if the scene is inconsistent.
  World(const Scene& scene, const ArmModel* arm, const WorldOptions& options = {});
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // Streamed joint targets (rad), held until the next call. Size = arm dof.
  void SetJointTargets(const Eigen::VectorXd& q_target);
  // Arm-less worlds: fixes the EPM pose X_WE.
  void SetEpmPose(const Eigen::Isometry3d& X_WE);

  StepResult Step();

  double time() const { return time_; }          // s
  std::int64_t steps() const { return steps_; }
  double dt() const { return dt_; }              // s
  bool has_arm() const { return arm_ != nullptr; }
  const ArmBody* arm() const { return arm_.get(); }
  Eigen::VectorXd q() const;                     // arm joints, rad (empty without arm)
  Eigen::Isometry3d X_WE() const;                // EPM centre frame
  Eigen::Isometry3d X_WC() const;                // capsule frame (origin at its COM, Cz = heading)
  Eigen::Vector3d v_WC() const;                  // capsule COM velocity, m/s, W
  Eigen::Vector3d w_WC() const;                  // capsule angular velocity, rad/s, W
  Eigen::Vector3d p_WCm() const;                 // capsule magnet centre, m
  // Wrench on the capsule magnet applied in the last step (force, torque about the magnet centre, W).
  const magnetics::Wrench& magnetic_wrench() const { return wrench_; }
  // Its reaction on the EPM: force, and torque about the EPM centre (W).
  const magnetics::Wrench& epm_reaction() const { return reaction_; }
  // Total force the tether and capsule exert on the barriers in the last step (N, W).
  Eigen::Vector3d BarrierContactForce() const;
  // Same, exerted by the capsule alone on barriers and floor (N, W).
  Eigen::Vector3d CapsuleContactForce() const;
  TetherEnergy Energy() const;
  // Contact points after the last step: Bullet's manifold points within the contact threshold (each
  // gives one normal and two friction rows to the solver) plus the tether's loaded soft contacts.
  int ContactPoints() const;
  // Deepest penetration of the tether or capsule into any barrier in the last step's contacts, m
  // (0 when nothing penetrates).
  double MaxBarrierPenetration() const;
  // Contacts of the arm's links and the EPM found so far (sim/arm_colliders.h).
  const ArmContactReport& arm_contacts() const { return arm_contacts_; }
  // FNV-1a over the bit patterns of every coordinate and rate (tether, capsule, arm) and the time.
  std::uint64_t StateHash() const;

  const tether::TetherBody& tether() const { return *tether_; }
  tether::TetherBody& tether() { return *tether_; }
  btMultiBodyDynamicsWorld* bullet_world() const;

 private:
  void ApplyMagneticWrench(StepResult* result);
  void CheckArmContacts(StepResult* result);
  void PoseArmColliders();
  std::string BodyName(const btCollisionObject* object) const;
  std::string LinkName(int link) const;  // a multibody link of the tether: "capsule", "tether link k"
  void CheckState(StepResult* result) const;
  Eigen::Vector3d ContactForceOn(const btCollisionObject* body_filter, bool barriers_only) const;

  struct Bullet;
  std::unique_ptr<Bullet> bt_;
  std::unique_ptr<tether::TetherBody> tether_;
  std::unique_ptr<ArmBody> arm_;
  std::vector<UrdfLink> arm_links_;             // the URDF's links, posed by CalcUrdfLinkPoses
  std::unique_ptr<ArmColliders> arm_colliders_;
  bool stop_on_arm_contact_ = true;
  ArmContactReport arm_contacts_;
  std::vector<std::string> static_names_;       // per bt_->statics
  Eigen::VectorXd q_target_;
  Eigen::Isometry3d X_WE_fixed_;
  magnetics::MagnetPair magnets_;
  magnetics::WrenchModel model_;
  Eigen::Vector3d p_CcmCm_C_;
  Eigen::Vector3d gravity_;
  Eigen::AlignedBox3d world_box_;
  WorldOptions options_;
  std::vector<const btCollisionObject*> barrier_objects_;
  magnetics::Wrench wrench_{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  magnetics::Wrench reaction_{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  double dt_ = 1e-3;
  double time_ = 0;
  std::int64_t steps_ = 0;
};

const char* StepStatusName(StepStatus status);

}  // namespace capsim::sim
