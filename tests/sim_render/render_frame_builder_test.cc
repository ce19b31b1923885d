// RenderFrameBuilder: the frame drawn from a World holds the capsule at the world's capsule pose,
// one item per tether link at the tether's link poses, the arm's URDF visuals; closed-loop frames
// carry the path errors; log headers parse to column names.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>

#include "sim_render/render_frame_builder.h"
#include "scene/scene_chain.h"
#include "scene/scene_loader.h"
#include "scene/scene_trajectory.h"
#include "sim/world.h"

namespace capsim::sim {
namespace {

std::string SourcePath(const std::string& relative) {
  return std::string(CAPSIM_SOURCE_DIR) + "/" + relative;
}

TEST(RenderFrameBuilderTest, CapsuleAndTetherItemsSitAtTheWorldPoses) {
  const Scene scene = LoadScene(SourcePath("scenes/drag.yaml"), {});
  ArmModel arm;
  arm.chain = LoadSceneChain(scene);
  World world(scene, &arm);
  const int steps = 20;
  for (int i = 0; i < steps; ++i) ASSERT_TRUE(world.Step().ok());
  world.tether().RefreshKinematics();
  const FrameState state = FrameStateFromWorld(world);
  RenderFrameBuilder builder(scene);
  const render::RenderFrame frame = builder.Build(state);

  ASSERT_GT(builder.arm_item_count(), 0);
  ASSERT_EQ(static_cast<int>(state.X_WK.size()), scene.tether.params.links);
  // floor + arm visuals + (EPM cylinder unless the URDF draws it) + tether + capsule
  const int fixed = 1 + builder.arm_item_count() + scene.tether.params.links + 1;
  EXPECT_TRUE(static_cast<int>(frame.items.size()) == fixed ||
              static_cast<int>(frame.items.size()) == fixed + 1)
      << frame.items.size();

  // the capsule is the last item; poses are copied, so equal to rounding (1e-12 m / rad)
  const render::DrawItem& capsule = frame.items.back();
  EXPECT_EQ(capsule.geometry.kind, render::Geometry::Kind::kCapsule);
  EXPECT_NEAR(capsule.geometry.radius, scene.capsule.radius, 0);
  EXPECT_TRUE(capsule.X_WG.isApprox(world.X_WC(), 1e-12));
  // the tether links precede it, centred on the link frames, capsule axis Gz along Kx
  for (int k = 0; k < scene.tether.params.links; ++k) {
    const render::DrawItem& link = frame.items[frame.items.size() - 1 - scene.tether.params.links + k];
    const Eigen::Isometry3d X_WK = world.tether().LinkPose(world.tether().TetherLinkIndex(k));
    EXPECT_LT((link.X_WG.translation() - X_WK.translation()).norm(), 1e-12) << k;
    EXPECT_LT((link.X_WG.linear().col(2) - X_WK.linear().col(0)).norm(), 1e-12) << k;
  }
  // overlays: trace starts with one point (no polyline yet), EPM axis along Ez, time in the text
  ASSERT_EQ(frame.arrows.size(), 1u);
  EXPECT_LT((frame.arrows[0].direction_W - world.X_WE().linear().col(2)).norm(), 1e-12);
  char time_text[32];
  std::snprintf(time_text, sizeof time_text, "t = %.2f s", steps * scene.physics.dt);
  EXPECT_NE(frame.text.find(time_text), std::string::npos) << frame.text << " (expected " << time_text << ")";
  // barriers are outlines: 6 polylines (2 loops of 5 points, 4 uprights) whose corners are the
  // box's, i.e. at the half-size from its centre along each axis (boxes in drag.yaml are axis-aligned)
  ASSERT_EQ(frame.polylines.size(), 6 * scene.barriers.size());
  for (std::size_t b = 0; b < scene.barriers.size(); ++b) {
    const Eigen::Vector3d c = scene.barriers[b].pose.position, h = 0.5 * scene.barriers[b].size;
    for (int k = 0; k < 6; ++k) {
      const render::Polyline& line = frame.polylines[6 * b + k];
      EXPECT_EQ(line.points_W.size(), k < 2 ? 5u : 2u);
      for (const Eigen::Vector3d& p : line.points_W) {
        EXPECT_LT(((p - c).cwiseAbs() - h).cwiseAbs().maxCoeff(), 1e-12) << b << " " << k;
      }
    }
  }
  const render::RenderFrame second = builder.Build(state);
  // drag.yaml has no trajectory: outlines, then the trace
  ASSERT_EQ(second.polylines.size(), 6 * scene.barriers.size() + 1);
  EXPECT_EQ(second.polylines.back().points_W.size(), 2u);
}

// A mesh barrier (the colon's lumen) is drawn as its file, scaled and posed, with its back faces
// culled (its near wall cut away, so the capsule inside shows: tests/render checks the culling).
TEST(RenderFrameBuilderTest, AMeshBarrierIsDrawnAsItsFileWithItsBackFacesCulled) {
  const Scene scene = LoadScene(SourcePath("scenes/colon.yaml"), {});
  ArmModel arm;
  arm.chain = LoadSceneChain(scene);
  World world(scene, &arm);
  RenderFrameBuilder builder(scene);
  const render::RenderFrame frame = builder.Build(FrameStateFromWorld(world));
  int lumens = 0;
  for (const render::DrawItem& item : frame.items) {
    if (item.geometry.kind != render::Geometry::Kind::kMesh || item.geometry.mesh != scene.barriers[0].mesh) continue;
    ++lumens;
    EXPECT_TRUE(item.cull_back_faces);
    EXPECT_EQ(item.geometry.scale, Eigen::Vector3d::Constant(scene.barriers[0].mesh_scale));
    EXPECT_TRUE(item.X_WG.isApprox(scene.barriers[0].pose.ToIsometry()));
  }
  EXPECT_EQ(lumens, 1);
}

TEST(RenderFrameBuilderTest, LogHeaderColumnsDropTheUnits) {
  // a header as run_open_loop writes it (units in brackets)
  const LogColumns columns = ParseLogHeader("t [s],q1 [rad],epm_x [m],lateral_deviation [m],label");
  ASSERT_EQ(columns.size(), 5u);
  EXPECT_EQ(columns.at("t"), 0);
  EXPECT_EQ(columns.at("q1"), 1);
  EXPECT_EQ(columns.at("lateral_deviation"), 3);
  EXPECT_EQ(columns.at("label"), 4);
}

TEST(RenderFrameBuilderTest, ClosedLoopFramesCarryThePathErrors) {
  const Scene scene = LoadScene(SourcePath("scenes/sine.yaml"), {"tether.links=10"});
  ArmModel arm;
  arm.chain = LoadSceneChain(scene);
  World world(scene, &arm);
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(world.Step().ok());
  std::string why;
  const auto path = MakeSceneTrajectory(scene.trajectory, &why);
  ASSERT_TRUE(path) << why;
  EXPECT_FALSE(FrameStateFromWorld(world).lateral_deviation);  // no path, no errors
  const FrameState s = FrameStateFromWorld(world, path.get());
  ASSERT_TRUE(s.lateral_deviation && s.heading_error);
  // the closed loop's definitions: the magnet centre against the path (exact: same call)
  EXPECT_EQ(*s.lateral_deviation, path->LateralDeviation(world.p_WCm()));
  EXPECT_GE(*s.heading_error, 0);
  EXPECT_LE(*s.heading_error, M_PI);
  // the start pose sits on the path within a few mm (scene geometry: the capsule starts at the
  // path's start point) and the text line shows both errors
  EXPECT_LT(std::abs(*s.lateral_deviation), 0.01);
  RenderFrameBuilder builder(scene);
  const std::string text = builder.Build(s).text;
  EXPECT_NE(text.find("lateral"), std::string::npos) << text;
  EXPECT_NE(text.find("heading"), std::string::npos) << text;
}

}  // namespace
}  // namespace capsim::sim
