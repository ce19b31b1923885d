// The compiled part of the Python module `capsim` (python/capsim/__init__.py is the rest): scenes,
// closed-loop trials and a world to step, over the same libraries as the capsim command line.
// Input errors (a bad scene key, an unreadable file) raise capsim.InputError with the CLI's one line.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <string>
#include <vector>

#include "common/input_error.h"
#include "scene/scene_chain.h"
#include "scene/scene_loader.h"
#include "sim/closed_loop_trials.h"
#include "sim/scene_validation.h"
#include "sim/world.h"

namespace py = pybind11;

namespace capsim::python {
namespace {

// A world of a scene with its arm, stepped from Python with joint targets (or an EPM pose when
// the scene has no arm).
class Simulator {
 public:
  explicit Simulator(const sim::Scene& scene) : scene_(scene) { Reset(); }
  void Reset() {
    world_.reset();
    arm_.reset();
    if (!scene_.arm.urdf.empty()) {
      arm_ = std::make_unique<sim::ArmModel>();
      arm_->chain = sim::LoadSceneChain(scene_);
    }
    world_ = std::make_unique<sim::World>(scene_, arm_.get());
  }
  // One physics step toward q_target (rad, one per joint; absent: hold the last). Returns "ok" or
  // the failed check's message (the world must then be reset).
  std::string Step(const std::optional<Eigen::VectorXd>& q_target) {
    if (q_target) {
      if (!world_->has_arm() || q_target->size() != world_->arm()->dof())
        throw InputError("Simulator.step: q_target: expected " + std::to_string(world_->has_arm() ? world_->arm()->dof() : 0) +
                         " joint angles, got " + std::to_string(q_target->size()));
      world_->SetJointTargets(*q_target);
    }
    const sim::StepResult r = world_->Step();
    return r.ok() ? std::string("ok") : std::string(sim::StepStatusName(r.status)) + ": " + r.message;
  }
  const sim::World& world() const { return *world_; }
  sim::World& world() { return *world_; }

 private:
  sim::Scene scene_;
  std::unique_ptr<sim::ArmModel> arm_;
  std::unique_ptr<sim::World> world_;
};

Eigen::Vector4d Quaternion(const Eigen::Isometry3d& X) {  // (w, x, y, z)
  const Eigen::Quaterniond q(X.linear());
  return Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
}

}  // namespace
}  // namespace capsim::python

PYBIND11_MODULE(_capsim, m) {
  using namespace capsim;
  using python::Simulator;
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
      .def_property_readonly("closed_loop", [](const sim::Scene& s) {
        return s.trajectory.type != sim::TrajectorySpec::Type::kNone;
      });

  m.def("_load_scene", [](const std::string& path, const std::vector<std::string>& overrides) {
        sim::Scene scene = sim::LoadScene(path, overrides);
        sim::ValidateRunnable(scene);
        return scene;
      }, py::arg("path"), py::arg("overrides"));

  m.def("_run_trials", [](const sim::Scene& scene, const std::string& out, int trials) {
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
      }, py::arg("scene"), py::arg("out"), py::arg("trials"));

  py::class_<Simulator>(m, "Simulator", "A scene's world, stepped from Python.")
      .def(py::init<const sim::Scene&>(), py::arg("scene"))
      .def("reset", &Simulator::Reset, "Rebuild the world at the scene's initial state.")
      .def("step", &Simulator::Step, py::arg("q_target") = py::none(),
           "One physics step toward the joint targets (rad); 'ok' or why the state check failed.")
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
