// RenderFrameBuilder: the frame drawn from a World holds the capsule at the world's capsule pose,
// one item per tether link at the tether's link poses, the arm's URDF visuals, and a log row
// written from a state reads back as that state.
#include <gtest/gtest.h>

#include <sstream>

#include "sim/sim_render/render_frame_builder.h"
#include "sim/scene_chain.h"
#include "sim/scene_loader.h"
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

TEST(RenderFrameBuilderTest, LogRowRoundTrip) {
  // a header as run_open_loop writes it (units in brackets) with 2 joints
  const std::string header =
      "t [s],q1 [rad],q2 [rad],epm_x [m],epm_y [m],epm_z [m],epm_qw [1],epm_qx [1],epm_qy [1],"
      "epm_qz [1],capsule_x [m],capsule_y [m],capsule_z [m],capsule_qw [1],capsule_qx [1],"
      "capsule_qy [1],capsule_qz [1],lateral_deviation [m],heading_error [rad]";
  const LogColumns columns = ParseLogHeader(header);
  ASSERT_EQ(columns.size(), 19u);
  const Eigen::Quaterniond qe(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  const Eigen::Quaterniond qc(Eigen::AngleAxisd(-1.1, Eigen::Vector3d(0, 1, 1).normalized()));
  const std::vector<double> row = {1.5, 0.1, -0.2, 0.3, 0.4, 0.5, qe.w(), qe.x(), qe.y(), qe.z(),
                                   0.6, 0.7, 0.8, qc.w(), qc.x(), qc.y(), qc.z(), 0.004, 0.05};
  const FrameState s = FrameStateFromLogRow(columns, row, 2);
  EXPECT_EQ(s.t, 1.5);
  EXPECT_EQ(s.q, Eigen::Vector2d(0.1, -0.2));
  EXPECT_TRUE(s.X_WE.linear().isApprox(qe.toRotationMatrix(), 1e-14));
  EXPECT_TRUE(s.X_WC.translation().isApprox(Eigen::Vector3d(0.6, 0.7, 0.8), 1e-15));
  EXPECT_TRUE(s.X_WC.linear().isApprox(qc.toRotationMatrix(), 1e-14));
  ASSERT_TRUE(s.lateral_deviation && s.heading_error);
  EXPECT_EQ(*s.lateral_deviation, 0.004);
  EXPECT_TRUE(s.X_WK.empty());
  EXPECT_THROW(FrameStateFromLogRow(columns, row, 3), std::exception);  // no q3 column
}

}  // namespace
}  // namespace capsim::sim
