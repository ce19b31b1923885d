#include "render/camera.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "render/render_error.h"

namespace capsim::render {
namespace {

using ::testing::MatchesRegex;

// Pure double arithmetic on O(1) numbers: 1e-9 px / 1e-12 m leave room for ~1e3 roundings.
constexpr double kPixelTol = 1e-9;
constexpr double kLengthTol = 1e-12;

Camera TiltedCamera() {
  Camera camera;
  camera.position = {0.7, -0.5, 0.4};
  camera.target = {0.05, 0.02, 0.01};
  camera.up_W = {0.1, 0.0, 1.0};
  camera.fov_deg = 50.0;
  return camera;
}

std::string ErrorOf(const Camera& camera) {
  try {
    ValidateCamera(camera, "scene.yaml: camera");
  } catch (const RenderError& e) {
    return e.what();
  }
  return "";
}

TEST(Camera, TargetProjectsToImageCentre) {
  const Camera camera = TiltedCamera();
  const auto uv = ProjectToPixel(camera, 160, 120, camera.target);
  ASSERT_TRUE(uv.has_value());
  EXPECT_NEAR(uv->x(), 80.0, kPixelTol);
  EXPECT_NEAR(uv->y(), 60.0, kPixelTol);
}

TEST(Camera, FrameIsRightHandedWithImageUpAlongWorldUp) {
  const Camera camera = TiltedCamera();
  const Eigen::Isometry3d X_WS = CalcX_WS(camera);
  const Eigen::Matrix3d R_WS = X_WS.linear();
  EXPECT_TRUE((R_WS.transpose() * R_WS).isApprox(Eigen::Matrix3d::Identity(), 1e-12));
  EXPECT_NEAR(R_WS.determinant(), 1.0, 1e-12);
  EXPECT_TRUE(R_WS.col(2).isApprox((camera.target - camera.position).normalized(), 1e-12));
  // a point displaced along up_W appears higher in the image (smaller v)
  const auto centre = ProjectToPixel(camera, 160, 120, camera.target);
  const auto above = ProjectToPixel(camera, 160, 120, camera.target + 0.01 * camera.up_W);
  ASSERT_TRUE(centre && above);
  EXPECT_LT(above->y(), centre->y() - 1.0);
  // Sx points to the right: a point along Sx has larger u
  const auto right = ProjectToPixel(camera, 160, 120, camera.target + 0.01 * R_WS.col(0));
  EXPECT_GT(right->x(), centre->x() + 1.0);
  EXPECT_NEAR(right->y(), centre->y(), kPixelTol);
}

TEST(Camera, ProjectUnprojectRoundTrip) {
  const Camera camera = TiltedCamera();
  // includes the image corners and centre, near and far depths
  for (const Eigen::Vector2d& uv : {Eigen::Vector2d(0, 0), Eigen::Vector2d(160, 120),
                                    Eigen::Vector2d(80, 60), Eigen::Vector2d(13.25, 101.5)}) {
    for (double z : {0.02, 0.9, 30.0}) {
      const Eigen::Vector3d p_WQ = UnprojectPixel(camera, 160, 120, uv, z);
      const auto back = ProjectToPixel(camera, 160, 120, p_WQ);
      ASSERT_TRUE(back.has_value());
      EXPECT_NEAR(back->x(), uv.x(), kPixelTol);
      EXPECT_NEAR(back->y(), uv.y(), kPixelTol);
      EXPECT_NEAR((CalcX_WS(camera).inverse() * p_WQ).z(), z, kLengthTol * 100 * z);
    }
  }
}

TEST(Camera, PointsBehindTheCameraDoNotProject) {
  const Camera camera = TiltedCamera();
  const Eigen::Vector3d behind = 2.0 * camera.position - camera.target;
  EXPECT_FALSE(ProjectToPixel(camera, 160, 120, behind).has_value());
}

// The OpenGL matrices, viewport mapping included, put a point on the same pixel as ProjectToPixel.
TEST(Camera, GlMatricesMatchProjection) {
  const Camera camera = TiltedCamera();
  const int w = 200;
  const int h = 90;
  const Eigen::Matrix4d pv = CalcGlProjectionMatrix(camera, w, h) * CalcGlViewMatrix(camera);
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.1, 0.2, -0.05),
                                   Eigen::Vector3d(-0.3, 0.1, 0.2)}) {
    const Eigen::Vector4d clip = pv * p.homogeneous();
    const Eigen::Vector3d ndc = clip.head<3>() / clip.w();
    // glViewport: window x = (ndc + 1) w / 2 from the left, y = (ndc + 1) h / 2 from the bottom
    const double u = 0.5 * (ndc.x() + 1.0) * w;
    const double v = h - 0.5 * (ndc.y() + 1.0) * h;
    const auto uv = ProjectToPixel(camera, w, h, p);
    ASSERT_TRUE(uv.has_value());
    EXPECT_NEAR(u, uv->x(), 1e-9);
    EXPECT_NEAR(v, uv->y(), 1e-9);
    EXPECT_GT(ndc.z(), -1.0);
    EXPECT_LT(ndc.z(), 1.0);
  }
}

TEST(Camera, OverviewFramesTheWholeBox) {
  const Eigen::AlignedBox3d bounds(Eigen::Vector3d(-0.4, -0.3, 0.0),
                                   Eigen::Vector3d(0.5, 0.3, 0.8));
  for (double azimuth : {-2.0, -1.0, 0.5}) {
    const Camera camera = MakeOverviewCamera(bounds, azimuth, 0.6);
    ValidateCamera(camera, "overview");
    for (int corner = 0; corner < 8; ++corner) {
      const auto uv = ProjectToPixel(
          camera, 640, 480, bounds.corner(static_cast<Eigen::AlignedBox3d::CornerType>(corner)));
      ASSERT_TRUE(uv.has_value());
      EXPECT_GT(uv->x(), 0.0);
      EXPECT_LT(uv->x(), 640.0);
      EXPECT_GT(uv->y(), 0.0);
      EXPECT_LT(uv->y(), 480.0);
    }
  }
}

TEST(Camera, FollowCameraLooksAtTargetFromDistance) {
  const Eigen::Vector3d target(0.2, -0.1, 0.05);
  const Camera camera = MakeFollowCamera(target, 0.3);
  ValidateCamera(camera, "follow");
  EXPECT_NEAR((camera.position - target).norm(), 0.3, kLengthTol);
  EXPECT_EQ(camera.target, target);
}

TEST(Camera, RejectsDegenerateCamerasNamingTheField) {
  Camera c = TiltedCamera();
  c.target = c.position;
  EXPECT_THAT(ErrorOf(c), MatchesRegex("scene.yaml: camera: expected a target distinct .*"));
  c = TiltedCamera();
  c.up_W = c.target - c.position;
  EXPECT_THAT(ErrorOf(c), MatchesRegex(".*up vector not parallel.*"));
  c = TiltedCamera();
  c.fov_deg = 0.0;
  EXPECT_THAT(ErrorOf(c), MatchesRegex(".*fov_deg: expected .* got 0"));
  c.fov_deg = 180.0;
  EXPECT_THAT(ErrorOf(c), MatchesRegex(".*fov_deg: .* got 180"));
  c = TiltedCamera();
  c.near = 1.0;
  c.far = 0.5;
  EXPECT_THAT(ErrorOf(c), MatchesRegex(".*0 < near < far.*"));
  c = TiltedCamera();
  c.position.x() = std::nan("");
  EXPECT_THAT(ErrorOf(c), MatchesRegex(".*finite.*"));
  EXPECT_EQ(ErrorOf(TiltedCamera()), "");
}

}  // namespace
}  // namespace capsim::render
