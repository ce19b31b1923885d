// RenderFrameBuilder: the frame drawn from a World holds the capsule at the world's capsule pose,
// one item per tether link at the tether's link poses, the arm's URDF visuals; closed-loop frames
// carry the path errors; log headers parse to column names.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "sim/sim_render/render_frame_builder.h"
#include "sim/scene_chain.h"
#include "sim/scene_loader.h"
#include "sim/scene_trajectory.h"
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
  for (int i = 0; i < 20; ++i) ASSERT_TRUE(world.Step().ok());
  world.tether().RefreshKinematics();
  const FrameState state = FrameStateFromWorld(world);
  RenderFrameBuilder builder(scene);
  const render::RenderFrame frame = builder.Build(state);

  ASSERT_GT(builder.arm_item_count(), 0);
  ASSERT_EQ(static_cast<int>(state.X_WK.size()), scene.tether.links);
  // floor + barriers + arm visuals + (EPM cylinder unless the URDF draws it) + tether + capsule
  const int fixed = 1 + static_cast<int>(scene.barriers.size()) + builder.arm_item_count() +
                    scene.tether.links + 1;
  EXPECT_TRUE(static_cast<int>(frame.items.size()) == fixed ||
              static_cast<int>(frame.items.size()) == fixed + 1)
      << frame.items.size();

  // the capsule is the last item; poses are copied, so equal to rounding (1e-12 m / rad)
  const render::DrawItem& capsule = frame.items.back();
  EXPECT_EQ(capsule.geometry.kind, render::Geometry::Kind::kCapsule);
  EXPECT_NEAR(capsule.geometry.radius, scene.capsule.radius, 0);
  EXPECT_TRUE(capsule.X_WG.isApprox(world.X_WC(), 1e-12));
  // the tether links precede it, centred on the link frames, capsule axis Gz along Kx
  for (int k = 0; k < scene.tether.links; ++k) {
    const render::DrawItem& link = frame.items[frame.items.size() - 1 - scene.tether.links + k];
    const Eigen::Isometry3d X_WK = world.tether().LinkPose(world.tether().TetherLinkIndex(k));
    EXPECT_LT((link.X_WG.translation() - X_WK.translation()).norm(), 1e-12) << k;
    EXPECT_LT((link.X_WG.linear().col(2) - X_WK.linear().col(0)).norm(), 1e-12) << k;
  }
  // overlays: trace starts with one point (no polyline yet), EPM axis along Ez, time in the text
  ASSERT_EQ(frame.arrows.size(), 1u);
  EXPECT_LT((frame.arrows[0].direction_W - world.X_WE().linear().col(2)).norm(), 1e-12);
  EXPECT_NE(frame.text.find("t = 0.02 s"), std::string::npos) << frame.text;
  const render::RenderFrame second = builder.Build(state);
  ASSERT_EQ(second.polylines.size(), 1u);  // drag.yaml has no trajectory: the trace only
  EXPECT_EQ(second.polylines[0].points_W.size(), 2u);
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
