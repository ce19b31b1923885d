// The compiled part of the Python module `capsim` (python/capsim/__init__.py is the rest): scenes,
// closed-loop trials and a world to step, over the same libraries as the capsim command line.
// Input errors (a bad scene key, an unreadable file) raise capsim.InputError with the CLI's one line.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/input_error.h"
#include "scene/scene_chain.h"
#include "scene/scene_loader.h"
#include "scene/scene_trajectory.h"
#include "sim/capsule_sensors.h"
#include "sim/closed_loop.h"
#include "sim/closed_loop_trials.h"
#include "sim/scene_validation.h"
#include "sim/world.h"

namespace py = pybind11;

namespace capsim::python {
namespace {

// A world of a scene with its arm, stepped from Python: with joint targets (or an EPM pose when the
// scene has no arm), or by the scene's own closed loop (sim::ClosedLoopController, as capsim run
// drives it). The capsule's sensors are sampled after every step at their rates.
class Simulator {
 public:
  Simulator(const sim::Scene& scene, std::optional<std::uint64_t> seed, bool controller)
      : scene_(scene), controller_(controller) {
    if (seed) scene_.run.seed = *seed;
    if (controller_ && scene_.trajectory.type == sim::TrajectorySpec::Type::kNone)
      throw InputError(scene_.file + ": trajectory: Simulator(controller=True) runs the closed loop; this scene has none");
    if (controller_ && scene_.arm.urdf.empty())
      throw InputError(scene_.file + ": arm.urdf: Simulator(controller=True) needs the scene's arm");
    if (scene_.trajectory.type != sim::TrajectorySpec::Type::kNone) {
      std::string why;
      trajectory_ = sim::MakeSceneTrajectory(scene_.trajectory, &why);
      if (!trajectory_) throw InputError(scene_.file + ": " + why);
    }
    Reset();
  }
  // The scene's desired path (null: the scene has none).
  const controller::Trajectory& trajectory() const {
    if (!trajectory_) throw InputError(scene_.file + ": trajectory: the scene has no desired path");
    return *trajectory_;
  }
  void Reset() {
    loop_.reset();
    world_.reset();
    arm_.reset();
    stopped_.clear();
    if (!scene_.arm.urdf.empty()) {
      arm_ = std::make_unique<sim::ArmModel>();
      arm_->chain = sim::LoadSceneChain(scene_);
    }
    world_ = std::make_unique<sim::World>(scene_, arm_.get());
    if (controller_) {
      loop_ = std::make_unique<sim::ClosedLoopController>(scene_, *arm_);
      control_every_ = std::max<std::int64_t>(1, std::llround(loop_->control_period() / scene_.physics.dt));
    }
    sensors_ = std::make_unique<sim::CapsuleSensors>(scene_, scene_.run.seed);
    sensors_->Update(*world_);
  }
  // One physics step toward q_target (rad, one per joint; absent: hold the last), or with the
  // built-in controller its targets. Returns "ok" or why the run stopped (then reset()).
  std::string Step(const std::optional<Eigen::VectorXd>& q_target) {
    if (!stopped_.empty()) throw InputError("Simulator.step: the run stopped (" + stopped_ + "); reset() first");
    if (q_target) {
      if (controller_)
        throw InputError("Simulator.step: q_target: the built-in controller sets the joint targets (Simulator(scene, controller=False) takes them from Python)");
      if (!world_->has_arm() || q_target->size() != world_->arm()->dof())
        throw InputError("Simulator.step: q_target: expected " + std::to_string(world_->has_arm() ? world_->arm()->dof() : 0) +
                         " joint angles, got " + std::to_string(q_target->size()));
      world_->SetJointTargets(*q_target);
    }
    if (loop_ && world_->steps() % control_every_ == 0) world_->SetJointTargets(loop_->Tick(*world_));
    const sim::StepResult r = world_->Step();
    if (!r.ok()) {
      stopped_ = std::string(sim::StepStatusName(r.status)) + ": " + r.message;
      return stopped_;
    }
    if (loop_) {
      const std::string& stop = loop_->AfterStep(*world_);
      if (!stop.empty()) {
        stopped_ = stop;
        return stopped_;
      }
    }
    sensors_->Update(*world_);
    return "ok";
  }
  // n steps (at most; stops at the first that is not ok), with the GIL released: its status.
  std::string Run(std::int64_t n) {
    if (n < 0) throw InputError("Simulator.run: steps: expected >= 0, got " + std::to_string(n));
    std::string status = "ok";
    py::gil_scoped_release release;
    for (std::int64_t i = 0; i < n && status == "ok"; ++i) status = Step(std::nullopt);
    return status;
  }
  const sim::World& world() const { return *world_; }
  sim::World& world() { return *world_; }
  const sim::ClosedLoopController* loop() const { return loop_.get(); }
  const sim::CapsuleSensors& sensors() const { return *sensors_; }

 private:
  sim::Scene scene_;
  bool controller_;
  std::unique_ptr<sim::ArmModel> arm_;
  std::unique_ptr<sim::World> world_;
  std::unique_ptr<sim::ClosedLoopController> loop_;
  std::unique_ptr<sim::CapsuleSensors> sensors_;
  std::int64_t control_every_ = 1;
  std::string stopped_;
  std::unique_ptr<controller::Trajectory> trajectory_;
};

py::dict SensorReadings(const Simulator& s) {
  const controller::SensorFrame f = s.sensors().Frame(s.world().time());
  Eigen::Matrix<double, controller::kHallTriplets, 3, Eigen::RowMajor> B;
  py::list saturated;
  for (int k = 0; k < controller::kHallTriplets; ++k) {
    B.row(k) = f.B_Hk[static_cast<std::size_t>(k)].transpose();
    saturated.append(f.hall_saturated[static_cast<std::size_t>(k)]);
  }
  py::dict d;
  d["hall_B"] = B;
  d["hall_saturated"] = saturated;
  d["accel"] = f.accel_I;
  d["gyro"] = f.gyro_I;
  return d;
}

py::dict ControlReadings(const Simulator& s) {
  if (!s.loop()) throw InputError("Simulator.control: only with the built-in controller (Simulator(scene, controller=True))");
  const sim::ClosedLoopController::TickState& k = s.loop()->last_tick();
  py::dict d;
  if (!k.out) return d;
  d["true_position"] = k.p_true;
  d["true_heading"] = k.h_true;
  d["estimate_position"] = k.p_meas;
  d["estimate_heading"] = k.h_meas;
  d["filtered_position"] = k.out->pose.p;
  d["desired_position"] = k.desired.p_des;
  d["desired_heading"] = k.desired.h_des;
  d["lateral_deviation"] = k.lateral;
  d["heading_error"] = k.heading;
  d["predicted_force"] = k.out->wrench.force;
  d["joint_targets"] = k.out->q_cmd;
  d["status"] = std::string(controller::ControlStatusName(k.out->status));
  return d;
}

Eigen::Vector4d Quaternion(const Eigen::Isometry3d& X) {  // (w, x, y, z)
  const Eigen::Quaterniond q(X.linear());
  return Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
}

}  // namespace
}  // namespace capsim::python

PYBIND11_MODULE(_capsim, m) {
  using namespace capsim;
  using python::Simulator;
  namespace controller = capsim::controller;
  m.doc() = "CapSim: the magnetically driven tethered capsule simulator (compiled part)";
  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(input_error.ptr(), e.what());
    }
  });

  py::class_<sim::Scene>(m, "Scene", "A loaded, validated scene (capsim.load_scene).")
      .def_readonly("file", &sim::Scene::file)
      .def_property_readonly("dt", [](const sim::Scene& s) { return s.physics.dt; })
      .def_property_readonly("duration", [](const sim::Scene& s) { return s.run.duration; })
      .def_property_readonly("seed", [](const sim::Scene& s) { return s.run.seed; })
      .def_property_readonly("trials", [](const sim::Scene& s) { return s.run.trials; })
      .def_property_readonly("tether_links", [](const sim::Scene& s) { return s.tether.params.links; })
      .def_property_readonly("metric_window", [](const sim::Scene& s) {
        std::string why;
        const auto tr = sim::MakeSceneTrajectory(s.trajectory, &why);
        if (!tr) throw InputError(s.file + ": trajectory: the scene has no desired path");
        return std::make_pair(s.trajectory.start_time + s.trajectory.transient, tr->end_time());
      }, "(start, end) of the window the metrics are taken over, s: the start-up transient's end, the path's end")
      .def_property_readonly("closed_loop", [](const sim::Scene& s) {
        return s.trajectory.type != sim::TrajectorySpec::Type::kNone;
      });

  m.def("_load_scene", [](const std::string& path, const std::vector<std::string>& overrides) {
        sim::Scene scene = sim::LoadScene(path, overrides);
        sim::ValidateRunnable(scene);
        return scene;
      }, py::arg("path"), py::arg("overrides"));

  m.def("_run_trials", [](sim::Scene scene, const std::string& out, int trials, std::optional<std::uint64_t> seed) {
        if (seed) scene.run.seed = *seed;
        if (scene.trajectory.type == sim::TrajectorySpec::Type::kNone)
          throw InputError(scene.file + ": trajectory: capsim.run runs the closed loop; this scene has none");
        sim::ArmModel arm;
        arm.chain = sim::LoadSceneChain(scene);
        sim::TrialsResult r;
        {
          py::gil_scoped_release release;
          r = sim::RunClosedLoopTrials(scene, arm, out, trials);
        }
        return std::make_pair(r.summary.dump(), r.stopped);
      }, py::arg("scene"), py::arg("out"), py::arg("trials"), py::arg("seed") = py::none());

  py::class_<Simulator>(m, "Simulator", "A scene's world, stepped from Python.")
      .def(py::init<const sim::Scene&, std::optional<std::uint64_t>, bool>(), py::arg("scene"),
           py::arg("seed") = py::none(), py::arg("controller") = false,
           "seed: the noise's and sensors' (default the scene's run.seed); controller: the scene's "
           "closed loop sets the joint targets, as in capsim run")
      .def("reset", &Simulator::Reset, "Rebuild the world at the scene's initial state.")
      .def("step", &Simulator::Step, py::arg("q_target") = py::none(),
           "One physics step toward the joint targets (rad) or the built-in controller's; 'ok' or why the run stopped.")
      .def("run", &Simulator::Run, py::arg("steps"),
           "Up to `steps` steps without Python in between; 'ok' or why the run stopped.")
      .def_property_readonly("sensors", &python::SensorReadings,
           "the capsule's sensors' latest samples: hall_B (triplets x 3, T, each triplet's axes), "
           "hall_saturated, accel (m/s^2) and gyro (rad/s) in the IMU's axes")
      .def_property_readonly("control", &python::ControlReadings,
           "the built-in controller's last tick: true, estimated, filtered and desired pose (m, W), "
           "lateral_deviation (m), heading_error (rad), predicted_force (N), joint_targets (rad), status")
      .def("metrics", [](const Simulator& s) {
             if (!s.loop()) throw InputError("Simulator.metrics: only with the built-in controller (Simulator(scene, controller=True))");
             return sim::MetricsJson(s.loop()->samples()).dump();
           }, "the closed loop's summary metrics over the steps so far (JSON, as summary.json's)")
      .def("epm_jacobian", [](const Simulator& s, const std::optional<Eigen::VectorXd>& q) {
             if (!s.world().has_arm()) throw InputError("Simulator.epm_jacobian: the scene has no arm");
             const Eigen::VectorXd qq = q ? *q : s.world().q();
             if (qq.size() != s.world().arm()->dof())
               throw InputError("Simulator.epm_jacobian: q: expected " + std::to_string(s.world().arm()->dof()) + " joint angles");
             return controller::CalcEpmJacobian(s.world().arm()->chain(), qq);
           }, py::arg("q") = py::none(),
           "geometric Jacobian of the EPM centre at q (default: the measured joints): [v; omega] = J q_dot, W, 6 x n")
      .def("desired", [](const Simulator& s, double t) {
             const controller::TrajectorySample d = s.trajectory().Sample(t);
             py::dict r;
             r["position"] = d.p_des;
             r["velocity"] = d.p_des_dot;
             r["heading"] = d.h_des;
             r["finished"] = d.finished;
             return r;
           }, py::arg("t"), "the scene's desired capsule pose at time t (s): position (m), velocity (m/s), heading, W")
      .def("path_errors", [](const Simulator& s, const Eigen::Vector3d& p, const Eigen::Vector3d& h) {
             const controller::Trajectory& tr = s.trajectory();
             const Eigen::Vector3d h_plane(h.x(), h.y(), 0);
             return std::make_pair(tr.LateralDeviation(p), h_plane.norm() > 0 ? tr.HeadingError(p, h_plane) : M_PI / 2);
           }, py::arg("position"), py::arg("heading"),
           "the paper's metrics of a capsule magnet position (m) and heading against the scene's path: "
           "(signed lateral deviation, m; heading error in the plane, rad), as capsim run measures them")
      .def_property_readonly("capsule_heading", [](const Simulator& s) { return Eigen::Vector3d(s.world().X_WC().linear().col(2)); },
                             "the capsule's axis (its C z), unit, W")
      .def_property_readonly("contact_points", [](const Simulator& s) { return s.world().ContactPoints(); },
                             "contact points of the tether and capsule after the last step")
      .def("set_epm_pose", [](Simulator& s, const Eigen::Vector3d& p, const Eigen::Vector4d& q_wxyz) {
             Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
             X.linear() = Eigen::Quaterniond(q_wxyz[0], q_wxyz[1], q_wxyz[2], q_wxyz[3]).normalized().toRotationMatrix();
             X.translation() = p;
             s.world().SetEpmPose(X);
           }, py::arg("position"), py::arg("quaternion_wxyz"),
           "Arm-less scenes: the EPM centre's pose in W (m; w, x, y, z).")
      .def_property_readonly("time", [](const Simulator& s) { return s.world().time(); })
      .def_property_readonly("steps", [](const Simulator& s) { return s.world().steps(); })
      .def_property_readonly("q", [](const Simulator& s) { return s.world().q(); }, "arm joints, rad")
      .def_property_readonly("capsule_position", [](const Simulator& s) { return Eigen::Vector3d(s.world().X_WC().translation()); }, "capsule COM, m, W")
      .def_property_readonly("capsule_quaternion", [](const Simulator& s) { return python::Quaternion(s.world().X_WC()); }, "capsule frame in W (w, x, y, z); its z is the heading")
      .def_property_readonly("capsule_velocity", [](const Simulator& s) { return s.world().v_WC(); }, "m/s, W")
      .def_property_readonly("capsule_angular_velocity", [](const Simulator& s) { return s.world().w_WC(); }, "rad/s, W")
      .def_property_readonly("capsule_magnet_position", [](const Simulator& s) { return s.world().p_WCm(); }, "m, W")
      .def_property_readonly("epm_position", [](const Simulator& s) { return Eigen::Vector3d(s.world().X_WE().translation()); }, "EPM centre, m, W")
      .def_property_readonly("epm_quaternion", [](const Simulator& s) { return python::Quaternion(s.world().X_WE()); }, "EPM frame in W (w, x, y, z); its z is the magnetization")
      .def_property_readonly("magnetic_force", [](const Simulator& s) { return s.world().magnetic_wrench().force; }, "on the capsule magnet, N, W")
      .def_property_readonly("magnetic_torque", [](const Simulator& s) { return s.world().magnetic_wrench().torque; }, "on the capsule magnet, N m, W")
      .def_property_readonly("barrier_contact_force", [](const Simulator& s) { return s.world().BarrierContactForce(); }, "by the tether and capsule on the barriers, N, W")
      .def_property_readonly("capsule_contact_force", [](const Simulator& s) { return s.world().CapsuleContactForce(); }, "by the capsule on the floor and barriers, N, W")
      .def_property_readonly("tether_link_positions", [](const Simulator& s) {
             const tether::TetherBody& t = s.world().tether();
             Eigen::MatrixX3d p(t.links(), 3);
             for (int k = 0; k < t.links(); ++k) p.row(k) = t.LinkPosition(t.TetherLinkIndex(k)).transpose();
             return p;
           }, "tether link centres, m, W (one row per link, root first)")
      .def_property_readonly("state_hash", [](const Simulator& s) { return s.world().StateHash(); },
                             "FNV-1a of the state: equal states, equal hashes (as summary.json's)");
}
