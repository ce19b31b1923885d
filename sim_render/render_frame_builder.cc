// Scene state -> RenderFrame (see render_frame_builder.h).
#include "sim_render/render_frame_builder.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "mesh/mesh_file.h"
#include "scene/scene_chain.h"
#include "scene/scene_error.h"
#include "scene/scene_trajectory.h"

namespace capsim::sim {
namespace {

render::Color Rgb(double r, double g, double b) {
  return render::Color{static_cast<float>(r), static_cast<float>(g), static_cast<float>(b)};
}

render::DrawItem Box(const BarrierSpec& box, render::Color color) {
  render::DrawItem item;
  item.geometry.kind = render::Geometry::Kind::kBox;
  item.geometry.size = box.size;
  item.X_WG = box.pose.ToIsometry();
  item.color = color;
  return item;
}

// A barrier as its 12 edges (6 polylines: bottom and top loops, 4 uprights). The renderer has no
// transparency, and solid barriers would hide what the videos are about: the capsule pressed
// under the plate, the path and the trace in its plane, the tether between the posts.
void AddBoxOutline(const BarrierSpec& box, render::Color color, std::vector<render::Polyline>* out) {
  const Eigen::Isometry3d X_WB = box.pose.ToIsometry();
  const Eigen::Vector3d h = 0.5 * box.size;
  auto corner = [&](int i) {  // bit 0: +x, bit 1: +y, bit 2: +z
    return X_WB * Eigen::Vector3d(i & 1 ? h.x() : -h.x(), i & 2 ? h.y() : -h.y(), i & 4 ? h.z() : -h.z());
  };
  for (int z : {0, 4}) {
    render::Polyline loop;
    for (int i : {0, 1, 3, 2, 0}) loop.points_W.push_back(corner(i + z));
    loop.color = color;
    out->push_back(loop);
  }
  for (int i = 0; i < 4; ++i) {
    render::Polyline upright;
    upright.points_W = {corner(i), corner(i + 4)};
    upright.color = color;
    out->push_back(upright);
  }
}

// A barrier that is not a box, drawn solid: spheres and cylinders (posts) as themselves, a mesh
// (or a hull read from one) as its file with its back faces culled (a lumen shows its inside).
// Planes and hulls given by points are not drawn.
bool AddBarrier(const BarrierSpec& b, render::Color color, std::vector<render::DrawItem>* out) {
  render::DrawItem item;
  item.X_WG = b.pose.ToIsometry();
  item.color = color;
  using Shape = BarrierSpec::Shape;
  switch (b.shape) {
    case Shape::kSphere:
      item.geometry.kind = render::Geometry::Kind::kSphere;
      item.geometry.radius = b.radius;
      break;
    case Shape::kCylinder:
      item.geometry.kind = render::Geometry::Kind::kCylinder;
      item.geometry.radius = b.radius;
      item.geometry.length = b.length;
      break;
    case Shape::kMesh:
    case Shape::kHull:
      if (b.mesh.empty()) return false;
      item.geometry.kind = render::Geometry::Kind::kMesh;
      item.geometry.mesh = b.mesh;
      item.geometry.scale = Eigen::Vector3d::Constant(b.mesh_scale);
      item.cull_back_faces = true;
      break;
    case Shape::kBox:
    case Shape::kPlane:
      return false;
  }
  out->push_back(item);
  return true;
}

render::DrawItem FromUrdf(const UrdfGeometry& g, const Eigen::Isometry3d& X_WL) {
  render::DrawItem item;
  using K = UrdfGeometry::Kind;
  switch (g.kind) {
    case K::kMesh:
      item.geometry.kind = render::Geometry::Kind::kMesh;
      item.geometry.mesh = g.mesh;
      item.geometry.scale = g.scale;
      break;
    case K::kBox:
      item.geometry.kind = render::Geometry::Kind::kBox;
      item.geometry.size = g.size;
      break;
    case K::kCylinder:
      item.geometry.kind = render::Geometry::Kind::kCylinder;
      item.geometry.radius = g.radius;
      item.geometry.length = g.length;
      break;
    case K::kSphere:
      item.geometry.kind = render::Geometry::Kind::kSphere;
      item.geometry.radius = g.radius;
      break;
  }
  item.X_WG = X_WL * g.X_LG;
  item.color = Rgb(g.rgba[0], g.rgba[1], g.rgba[2]);
  return item;
}

}  // namespace

FrameState FrameStateFromWorld(const World& world, const controller::Trajectory* path) {
  FrameState s;
  s.t = world.time();
  s.q = world.q();
  s.X_WE = world.X_WE();
  s.X_WC = world.X_WC();
  const tether::TetherBody& tether = world.tether();
  for (int k = 0; k < tether.links(); ++k) s.X_WK.push_back(tether.LinkPose(tether.TetherLinkIndex(k)));
  if (path) {
    // the closed loop's metric definitions (sim/closed_loop.h), at this step rather than the last
    // control tick
    const Eigen::Vector3d p = world.p_WCm(), h = s.X_WC.linear().col(2);
    const Eigen::Vector3d h_plane(h.x(), h.y(), 0);
    s.lateral_deviation = path->LateralDeviation(p);
    s.heading_error = h_plane.norm() > 0 ? path->HeadingError(p, h_plane) : M_PI / 2;
  }
  return s;
}

LogColumns ParseLogHeader(const std::string& header_line) {
  LogColumns columns;
  std::stringstream in(header_line);
  std::string cell;
  int i = 0;
  while (std::getline(in, cell, ',')) {
    const auto space = cell.find(" [");
    columns[space == std::string::npos ? cell : cell.substr(0, space)] = i++;
  }
  return columns;
}

RenderFrameBuilder::RenderFrameBuilder(const Scene& scene) : scene_(scene) {
  bounds_W_.setEmpty();
  if (!scene.arm.urdf.empty()) {
    try {
      urdf_ = std::make_unique<UrdfArm>(LoadUrdfArm(scene.arm.urdf));
    } catch (const std::exception& e) {
      throw SceneError(scene.file + ": arm.urdf: " + e.what());
    }
    chain_ = LoadSceneChain(scene);
    for (const UrdfLink& link : urdf_->links) {
      arm_items_ += static_cast<int>(link.visuals.size());
      if (link.mount == UrdfLink::Mount::kEpm && !link.visuals.empty()) urdf_has_epm_visual_ = true;
    }
    bounds_W_.extend(chain_.X_WA.translation());
    bounds_W_.extend(CalcEpmPose(chain_, scene.arm.q0).translation());
  }
  for (const BarrierSpec& b : scene.barriers) {
    const Eigen::Isometry3d X_WB = b.pose.ToIsometry();
    Eigen::AlignedBox3d local;  // the barrier's bounds in its frame
    switch (b.shape) {
      case BarrierSpec::Shape::kBox: local.extend(-0.5 * b.size), local.extend(0.5 * b.size); break;
      case BarrierSpec::Shape::kSphere:
      case BarrierSpec::Shape::kCylinder:
        local.extend(Eigen::Vector3d(-b.radius, -b.radius, -std::max(b.radius, 0.5 * b.length)));
        local.extend(Eigen::Vector3d(b.radius, b.radius, std::max(b.radius, 0.5 * b.length)));
        break;
      case BarrierSpec::Shape::kHull:
        for (const Eigen::Vector3d& p : b.points) local.extend(p);
        if (b.mesh.empty()) break;
        [[fallthrough]];
      case BarrierSpec::Shape::kMesh: {
        const mesh::TriangleMesh m = mesh::LoadMeshFile(b.mesh);
        local.extend(b.mesh_scale * m.bounds.min());
        local.extend(b.mesh_scale * m.bounds.max());
        break;
      }
      case BarrierSpec::Shape::kPlane: break;  // unbounded: the rest frames it
    }
    if (local.isEmpty()) continue;
    for (int c = 0; c < 8; ++c) bounds_W_.extend(X_WB * local.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c)));
  }
  bounds_W_.extend(scene.capsule.initial.position);
  std::string error;
  if (auto path = MakeSceneTrajectory(scene.trajectory, &error)) {
    const double t0 = path->start_time(), t1 = path->end_time();
    const int n = 400;
    for (int i = 0; i <= n; ++i) desired_W_.push_back(path->Sample(t0 + (t1 - t0) * i / n).p_des);
    for (const auto& p : desired_W_) bounds_W_.extend(p);
  }
}

render::RenderFrame RenderFrameBuilder::Build(const FrameState& state) {
  render::RenderFrame frame;
  // static geometry: the floor is drawn with a flat colour, barriers as grey-blue outlines
  frame.items.push_back(Box(scene_.floor, Rgb(0.30, 0.30, 0.32)));
  for (const BarrierSpec& b : scene_.barriers) {
    if (b.shape == BarrierSpec::Shape::kBox) AddBoxOutline(b, Rgb(0.55, 0.65, 0.80), &frame.polylines);
    else AddBarrier(b, Rgb(0.85, 0.62, 0.60), &frame.items);
  }
  if (urdf_ && state.q.size() == chain_.dof()) {
    const std::vector<Eigen::Isometry3d> X_WL = CalcUrdfLinkPoses(chain_, urdf_->links, state.q);
    for (std::size_t i = 0; i < urdf_->links.size(); ++i) {
      for (const UrdfGeometry& g : urdf_->links[i].visuals) frame.items.push_back(FromUrdf(g, X_WL[i]));
    }
  }
  if (!urdf_has_epm_visual_) {
    render::DrawItem epm;
    epm.geometry.kind = render::Geometry::Kind::kCylinder;
    epm.geometry.radius = scene_.epm.radius;
    epm.geometry.length = scene_.epm.length;
    epm.X_WG = state.X_WE;
    epm.color = Rgb(0.75, 0.2, 0.2);
    frame.items.push_back(epm);
  }
  const double r_t = 0.5 * scene_.tether.params.diameter;
  const double l_t = scene_.tether.params.length / scene_.tether.params.links;
  Eigen::Isometry3d R_KG = Eigen::Isometry3d::Identity();  // capsule primitive along Gz = Kx
  R_KG.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  for (const Eigen::Isometry3d& X_WK : state.X_WK) {
    render::DrawItem link;
    link.geometry.kind = render::Geometry::Kind::kCapsule;
    link.geometry.radius = r_t;
    link.geometry.length = std::max(l_t, 2 * r_t);
    link.X_WG = X_WK * R_KG;
    link.color = Rgb(0.9, 0.85, 0.6);
    frame.items.push_back(link);
  }
  render::DrawItem capsule;
  capsule.geometry.kind = render::Geometry::Kind::kCapsule;
  capsule.geometry.radius = scene_.capsule.radius;
  capsule.geometry.length = std::max(scene_.capsule.length, 2 * scene_.capsule.radius);
  capsule.X_WG = state.X_WC;
  capsule.color = Rgb(0.2, 0.8, 0.3);
  frame.items.push_back(capsule);

  if (!desired_W_.empty()) {
    render::Polyline desired;
    desired.points_W = desired_W_;
    desired.color = Rgb(0.2, 0.6, 1.0);
    frame.polylines.push_back(desired);
  }
  trace_W_.push_back(state.X_WC.translation());
  if (trace_W_.size() >= 2) {
    render::Polyline trace;
    trace.points_W = trace_W_;
    trace.color = Rgb(1.0, 1.0, 0.0);
    frame.polylines.push_back(trace);
  }
  render::Arrow axis;
  axis.p_WO = state.X_WE.translation();
  axis.direction_W = state.X_WE.linear().col(2);
  axis.length = std::max(0.1, 1.2 * scene_.epm.length);
  frame.arrows.push_back(axis);

  char text[160];
  int n = std::snprintf(text, sizeof(text), "t = %.2f s", state.t);
  if (state.lateral_deviation) {
    n += std::snprintf(text + n, sizeof(text) - n, "  lateral %.1f mm", *state.lateral_deviation * 1e3);
  }
  if (state.heading_error) {
    std::snprintf(text + n, sizeof(text) - n, "  heading %.1f deg", *state.heading_error * 180 / M_PI);
  }
  frame.text = text;
  return frame;
}

render::Camera RenderFrameBuilder::MakeCamera(const FrameState& state) const {
  return MakeCamera(state, scene_.render.view);
}

render::Camera RenderFrameBuilder::MakeCamera(const FrameState& state, RenderSpec::View view) const {
  const RenderSpec& spec = scene_.render;
  if (spec.has_camera) {
    render::Camera camera;
    camera.position = spec.camera_position;
    camera.target = spec.camera_target;
    camera.fov_deg = spec.fov_deg;
    return camera;
  }
  if (view == RenderSpec::View::kFollow) {
    return render::MakeFollowCamera(state.X_WC.translation(), spec.follow_distance, -1.0, 0.8,
                                    spec.fov_deg);
  }
  return render::MakeOverviewCamera(bounds_W_, -1.0, 0.6, spec.fov_deg);
}

}  // namespace capsim::sim
