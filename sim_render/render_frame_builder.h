#pragma once
// Scene state -> render::RenderFrame (render/render_frame.h): what one video frame shows.
//   items: the arm's URDF visual meshes/shapes at the FK link poses (CalcUrdfLinkPoses, with the
//          scene's base and EPM mount), the EPM as a cylinder along Ez (when the URDF's EPM link has
//          no visual), the tether links as capsules along Kx (the collision geometry, so what is
//          drawn is what collides), the capsule as a capsule along Cz, the floor as a box;
//   overlays: the barriers as outlines (their 12 edges: the renderer has no transparency, and a
//          solid plate would hide the capsule, path and trace beneath it), the desired path (scene trajectory, if any), the capsule's trace so far, the EPM
//          magnetization axis (Ez) arrow, a text line with the time and, if known, the lateral
//          deviation and heading error.
// A FrameState is filled from a live World (FrameStateFromWorld): during `capsim run --video` and
// during `capsim render DIR`, which replays the deterministic run (the log has no tether poses).
// The render frame builder lives in its own library (capsim_sim_render, sim_render/), the one
// place where sim meets render, so capsim_sim never links OSMesa/assimp.
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "render/camera.h"
#include "controller/trajectory.h"
#include "render/render_frame.h"
#include "scene/urdf_chain_loader.h"
#include "scene/scene.h"
#include "sim/world.h"

namespace capsim::sim {

struct FrameState {
  double t = 0;                                    // s
  Eigen::VectorXd q;                               // arm joints, rad (empty: no arm drawn)
  Eigen::Isometry3d X_WE = Eigen::Isometry3d::Identity();  // EPM centre frame
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();  // capsule frame (Cz = heading)
  std::vector<Eigen::Isometry3d> X_WK;             // tether link centre frames (Kx along the tether)
  std::optional<double> lateral_deviation;         // m, if known (closed loop)
  std::optional<double> heading_error;             // rad, if known
};

// The world's state; with a path (closed loop) also the errors as sim/closed_loop.h measures them:
// the lateral deviation of the capsule magnet centre and the heading error in the barrier plane.
FrameState FrameStateFromWorld(const World& world, const controller::Trajectory* path = nullptr);

// Column name (without the " [unit]") -> index, from a log.csv header line (capsim plot).
using LogColumns = std::map<std::string, int>;
LogColumns ParseLogHeader(const std::string& header_line);

class RenderFrameBuilder {
 public:
  // Loads the arm's URDF links (visual geometry) when the scene has an arm. Throws SceneError.
  explicit RenderFrameBuilder(const Scene& scene);

  // The frame for `state`; appends the capsule position to the trace first (so call once per
  // frame, in time order).
  render::RenderFrame Build(const FrameState& state);
  void ClearTrace() { trace_W_.clear(); }

  // The scene's camera (render.camera if given, else the render.view default) at this state.
  render::Camera MakeCamera(const FrameState& state) const;
  render::Camera MakeCamera(const FrameState& state, RenderSpec::View view) const;

  // Box holding the static geometry above the floor, the arm base and the capsule start (m, W).
  const Eigen::AlignedBox3d& overview_bounds() const { return bounds_W_; }
  // Number of items Build() draws for the arm links, the tether (per link) and the rest.
  int arm_item_count() const { return arm_items_; }

 private:
  Scene scene_;
  std::unique_ptr<UrdfArm> urdf_;
  controller::KinematicChain chain_;
  bool urdf_has_epm_visual_ = false;
  int arm_items_ = 0;
  std::vector<Eigen::Vector3d> desired_W_;
  std::vector<Eigen::Vector3d> trace_W_;
  Eigen::AlignedBox3d bounds_W_;
};

}  // namespace capsim::sim
