#include "render/renderer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "render/bitmap_font.h"
#include "render/png_writer.h"
#include "render/render_error.h"
#include "render/subprocess.h"
#include "test_util.h"

namespace capsim::render {
namespace {

using ::testing::HasSubstr;
using ::testing::MatchesRegex;

constexpr int kWidth = 160;
constexpr int kHeight = 120;

// Pure red, green and blue are used by nothing else in the scene (greys, dark background), so a
// pixel whose other channels stay near zero belongs to that item. Lighting only scales the colour
// (no specular), the darkest lit level being ambient 0.35 -> 89 of 255.
bool IsRed(Rgb c) { return c.r > 50 && c.g < 20 && c.b < 20; }
bool IsGreen(Rgb c) { return c.g > 50 && c.r < 20 && c.b < 20; }
bool IsBlue(Rgb c) { return c.b > 50 && c.r < 20 && c.g < 20; }

Camera TestCamera() {
  Camera camera;
  camera.position = {0.30, -0.22, 0.20};
  camera.target = {0.02, 0.01, 0.01};
  camera.fov_deg = 45.0;
  return camera;
}

const Eigen::Vector3d kCapsuleCentre(0.06, 0.05, 0.02);

// A grey box at the origin and a small red capsule lying along Wx at kCapsuleCentre.
RenderFrame KnownScene() {
  RenderFrame frame;
  DrawItem box;
  box.geometry.kind = Geometry::Kind::kBox;
  box.geometry.size = {0.06, 0.06, 0.03};
  box.X_WG.translation() = Eigen::Vector3d(0.0, 0.0, 0.015);
  frame.items.push_back(box);
  DrawItem capsule;
  capsule.geometry.kind = Geometry::Kind::kCapsule;
  capsule.geometry.radius = 0.008;
  capsule.geometry.length = 0.03;
  capsule.X_WG.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  capsule.X_WG.translation() = kCapsuleCentre;
  capsule.color = {1.0f, 0.0f, 0.0f};
  frame.items.push_back(capsule);
  return frame;
}

RenderOptions SmallOptions() {
  RenderOptions options;
  options.width = kWidth;
  options.height = kHeight;
  options.grid_spacing = 0.02;
  options.text_scale = 1;
  return options;
}

std::string RenderErrorOf(const RenderFrame& frame, const Camera& camera) {
  try {
    Renderer renderer(SmallOptions());
    renderer.Render(frame, camera);
  } catch (const RenderError& e) {
    return e.what();
  }
  return "";
}

TEST(Renderer, KnownSceneIsNotBlank) {
  Renderer renderer(SmallOptions());
  const Image image = renderer.Render(KnownScene(), TestCamera());
  ASSERT_EQ(image.width(), kWidth);
  ASSERT_EQ(image.height(), kHeight);
  const Rgb background = image.at(0, 0);
  int differing = 0;
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) differing += image.at(x, y) != background;
  }
  // the box alone covers several percent of this view; grid lines add more
  EXPECT_GT(differing, kWidth * kHeight / 20);
}

// The red capsule's pixels centre on Camera's projection of its centre. Its silhouette is ~30 px
// long here; perspective shifts a silhouette's centroid from the projected centre by about
// (radius / distance) of its size (< 0.3 px) and rasterization by < 0.5 px: 1.5 px is a firm bound.
constexpr double kCentroidTolPixels = 1.5;

TEST(Renderer, CapsulePixelsAreWhereTheCameraProjects) {
  Renderer renderer(SmallOptions());
  const Camera camera = TestCamera();
  const Image image = renderer.Render(KnownScene(), camera);
  Eigen::Vector2d centroid;
  const int count = testing::PixelCentroid(image, IsRed, &centroid);
  EXPECT_GT(count, 40);
  const auto expected = ProjectToPixel(camera, kWidth, kHeight, kCapsuleCentre);
  ASSERT_TRUE(expected.has_value());
  EXPECT_NEAR(centroid.x(), expected->x(), kCentroidTolPixels);
  EXPECT_NEAR(centroid.y(), expected->y(), kCentroidTolPixels);
}

// A small sphere moved across the image, corners included, lands where ProjectToPixel says: the
// OpenGL pipeline and Camera agree everywhere, not only at the centre.
TEST(Renderer, SphereFollowsProjectionAcrossTheImage) {
  RenderOptions options = SmallOptions();
  options.grid = false;
  Renderer renderer(options);
  const Camera camera = TestCamera();
  for (const Eigen::Vector2d& uv :
       {Eigen::Vector2d(20, 15), Eigen::Vector2d(140, 20), Eigen::Vector2d(80, 60),
        Eigen::Vector2d(25, 105), Eigen::Vector2d(150, 110)}) {
    RenderFrame frame;
    DrawItem sphere;
    sphere.geometry.kind = Geometry::Kind::kSphere;
    sphere.geometry.radius = 0.004;
    sphere.X_WG.translation() = UnprojectPixel(camera, kWidth, kHeight, uv, 0.35);
    sphere.color = {0.0f, 0.0f, 1.0f};
    frame.items.push_back(sphere);
    Eigen::Vector2d centroid;
    ASSERT_GT(testing::PixelCentroid(renderer.Render(frame, camera), IsBlue, &centroid), 10);
    // off-axis a sphere projects to an ellipse whose centre moves outward by ~(r/z)^2 u: < 0.01 px
    EXPECT_NEAR(centroid.x(), uv.x(), 1.0) << uv.transpose();
    EXPECT_NEAR(centroid.y(), uv.y(), 1.0) << uv.transpose();
  }
}

TEST(Renderer, SameFrameGivesSameBytes) {
  Renderer renderer(SmallOptions());
  const Camera camera = TestCamera();
  RenderFrame frame = KnownScene();
  frame.text = "t=1.25 s";
  const Image first = renderer.Render(frame, camera);
  // a different frame in between must leave no state behind
  RenderFrame other = KnownScene();
  other.items[1].X_WG.translation().x() += 0.03;
  const Image between = renderer.Render(other, camera);
  const Image second = renderer.Render(frame, camera);
  EXPECT_NE(first.bytes(), between.bytes());
  EXPECT_EQ(first.bytes(), second.bytes());
  Renderer another(SmallOptions());
  EXPECT_EQ(another.Render(frame, camera).bytes(), first.bytes());
}

TEST(Renderer, MeshFileItemRendersAtItsPoseAndScale) {
  const std::string dir = testing::MakeTempDir("renderer_mesh");
  const std::string path = dir + "/block.obj";
  // a block from (0,0,0) to (10,10,10) in file units (mm), drawn with scale 0.001
  testing::WriteTextFile(path, R"(v 0 0 0
v 10 0 0
v 10 10 0
v 0 10 0
v 0 0 10
v 10 0 10
v 10 10 10
v 0 10 10
f 1 4 3 2
f 5 6 7 8
f 1 2 6 5
f 2 3 7 6
f 3 4 8 7
f 4 1 5 8
)");
  RenderFrame frame = KnownScene();
  DrawItem block;
  block.geometry.kind = Geometry::Kind::kMesh;
  block.geometry.mesh = path;
  block.geometry.scale = Eigen::Vector3d::Constant(0.001);
  const Eigen::Vector3d p_WGo(0.03, -0.08, 0.0);  // in front of the box, unoccluded
  block.X_WG.translation() = p_WGo;
  block.color = {0.0f, 1.0f, 0.0f};
  frame.items.push_back(block);
  const Camera camera = TestCamera();
  Renderer renderer(SmallOptions());
  Eigen::Vector2d centroid;
  ASSERT_GT(testing::PixelCentroid(renderer.Render(frame, camera), IsGreen, &centroid), 8);
  const auto expected =
      ProjectToPixel(camera, kWidth, kHeight, p_WGo + Eigen::Vector3d::Constant(0.005));
  // a cube's visible faces are unevenly lit and sized: its silhouette centroid sits within ~1 px of
  // its projected centre at this size (~6 px across)
  EXPECT_NEAR(centroid.x(), expected->x(), 2.0);
  EXPECT_NEAR(centroid.y(), expected->y(), 2.0);
}

// A closed box whose faces are wound to face inward (a room, or a lumen's wall) around a blue
// sphere: drawn with its back faces culled, its near walls vanish and the sphere shows; drawn
// whole, the box hides it.
TEST(Renderer, CullingBackFacesOpensAnInwardFacingMeshToTheCamera) {
  const std::string dir = testing::MakeTempDir("renderer_cull");
  const std::string path = dir + "/room.obj";
  // the block of the test above with every face's winding reversed: 20 mm, centred below
  testing::WriteTextFile(path, R"(v -10 -10 -10
v 10 -10 -10
v 10 10 -10
v -10 10 -10
v -10 -10 10
v 10 -10 10
v 10 10 10
v -10 10 10
f 2 3 4 1
f 8 7 6 5
f 5 6 2 1
f 6 7 3 2
f 7 8 4 3
f 8 5 1 4
)");
  RenderFrame frame;
  DrawItem room;
  room.geometry.kind = Geometry::Kind::kMesh;
  room.geometry.mesh = path;
  room.geometry.scale = Eigen::Vector3d::Constant(0.001);
  room.color = {0.0f, 1.0f, 0.0f};
  frame.items.push_back(room);
  DrawItem ball;
  ball.geometry.kind = Geometry::Kind::kSphere;
  ball.geometry.radius = 0.004;
  ball.color = {0.0f, 0.0f, 1.0f};
  frame.items.push_back(ball);
  Camera camera;
  camera.position = {0.08, -0.06, 0.07};
  camera.target = {0, 0, 0};
  camera.fov_deg = 30;
  Renderer renderer(SmallOptions());
  Eigen::Vector2d centroid;
  EXPECT_EQ(testing::PixelCentroid(renderer.Render(frame, camera), IsBlue, &centroid), 0);
  frame.items[0].cull_back_faces = true;
  const Image cut = renderer.Render(frame, camera);
  ASSERT_GT(testing::PixelCentroid(cut, IsBlue, &centroid), 20);
  const auto expected = ProjectToPixel(camera, kWidth, kHeight, Eigen::Vector3d::Zero());
  EXPECT_NEAR(centroid.x(), expected->x(), 1.5);
  EXPECT_NEAR(centroid.y(), expected->y(), 1.5);
  EXPECT_GT(testing::PixelCentroid(cut, IsGreen, &centroid), 20);  // the far walls still drawn
}

TEST(Renderer, DrawsOverlaysWhereProjected) {
  RenderOptions options = SmallOptions();
  options.grid = false;
  Renderer renderer(options);
  const Camera camera = TestCamera();
  RenderFrame frame;
  Polyline path;
  path.points_W = {{-0.05, -0.05, 0.0}, {0.05, -0.05, 0.0}, {0.05, 0.05, 0.0}};
  path.color = {1.0f, 0.0f, 0.0f};
  frame.polylines.push_back(path);
  Arrow arrow;
  arrow.p_WO = {-0.06, 0.04, 0.03};
  arrow.direction_W = {0.0, 0.0, 2.0};  // not unit on purpose
  arrow.length = 0.05;
  arrow.color = {0.0f, 0.0f, 1.0f};
  frame.arrows.push_back(arrow);
  const Image image = renderer.Render(frame, camera);
  // the polyline's corner and the midpoints of its two segments are red (lines are 2 px wide)
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(0.0, -0.05, 0.0), Eigen::Vector3d(0.05, -0.05, 0.0),
        Eigen::Vector3d(0.05, 0.0, 0.0)}) {
    const Eigen::Vector2d uv = *ProjectToPixel(camera, kWidth, kHeight, p);
    bool found = false;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        found |= IsRed(image.at(static_cast<int>(uv.x()) + dx, static_cast<int>(uv.y()) + dy));
      }
    }
    EXPECT_TRUE(found) << p.transpose();
  }
  // the arrow's blue pixels span from its tail to its tip along the projected axis
  const Eigen::Vector2d tail = *ProjectToPixel(camera, kWidth, kHeight, arrow.p_WO);
  const Eigen::Vector2d tip =
      *ProjectToPixel(camera, kWidth, kHeight, arrow.p_WO + Eigen::Vector3d(0, 0, arrow.length));
  Eigen::Vector2d centroid;
  ASSERT_GT(testing::PixelCentroid(image, IsBlue, &centroid), 10);
  const Eigen::Vector2d axis = (tip - tail).normalized();
  // the centroid lies on the axis line (within the shaft's half width, ~1 px) and between its ends
  EXPECT_LT(std::abs((centroid - tail).x() * axis.y() - (centroid - tail).y() * axis.x()), 1.5);
  const double along = (centroid - tail).dot(axis);
  EXPECT_GT(along, 0.2 * (tip - tail).norm());
  EXPECT_LT(along, 0.8 * (tip - tail).norm());
}

// The text line is the bitmap font at the top-left corner in the text colour, pixel for pixel.
TEST(Renderer, DrawsTheTextLine) {
  RenderOptions options = SmallOptions();
  options.text_scale = 2;
  options.text_color = {1.0f, 1.0f, 0.0f};
  Renderer renderer(options);
  RenderFrame frame;
  frame.text = "t=12.0 s  lat 1.5 mm";
  const Image image = renderer.Render(frame, TestCamera());
  Image expected(kWidth, kHeight, {0, 0, 0});
  DrawText(&expected, 8, 8, frame.text, {255, 255, 0}, 2);
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      const bool text_pixel = expected.at(x, y) == Rgb{255, 255, 0};
      EXPECT_EQ(image.at(x, y) == (Rgb{255, 255, 0}), text_pixel) << x << "," << y;
    }
  }
}

TEST(Renderer, RejectsZeroAndHugeResolutions) {
  RenderOptions options = SmallOptions();
  options.width = 0;
  EXPECT_THAT([&] { Renderer r(options); }, ::testing::ThrowsMessage<RenderError>(MatchesRegex(
                                                "render options: resolution: expected a resolution "
                                                "between 1x1 and 8192x8192 pixels, got 0x120")));
  options.width = 100000;
  options.height = 100000;
  EXPECT_THAT([&] { Renderer r(options); },
              ::testing::ThrowsMessage<RenderError>(HasSubstr("got 100000x100000")));
  options = SmallOptions();
  options.grid_spacing = -1.0;
  EXPECT_THAT([&] { Renderer r(options); },
              ::testing::ThrowsMessage<RenderError>(HasSubstr("grid_spacing")));
}

TEST(Renderer, RejectsBadItemsNamingThem) {
  RenderFrame frame = KnownScene();
  frame.items[1].geometry.length = 0.01;  // shorter than its 0.016 m diameter
  EXPECT_THAT(RenderErrorOf(frame, TestCamera()),
              MatchesRegex(
                  "render frame: items\\[1\\]: length: expected a capsule length >= 2 \\* radius"));
  frame = KnownScene();
  frame.items[0].geometry.size.y() = 0.0;
  EXPECT_THAT(RenderErrorOf(frame, TestCamera()), HasSubstr("items[0]: size"));
  frame = KnownScene();
  frame.items[0].X_WG.translation().z() = std::nan("");
  EXPECT_THAT(RenderErrorOf(frame, TestCamera()), HasSubstr("items[0]: X_WG"));
  frame = KnownScene();
  frame.items[0].geometry.kind = Geometry::Kind::kMesh;
  frame.items[0].geometry.mesh = "/nonexistent/epm.stl";
  EXPECT_THAT(RenderErrorOf(frame, TestCamera()),
              HasSubstr("/nonexistent/epm.stl: cannot read mesh: no such file"));
  frame = KnownScene();
  frame.arrows.push_back(Arrow{});
  frame.arrows[0].direction_W.setZero();
  EXPECT_THAT(RenderErrorOf(frame, TestCamera()), HasSubstr("arrows[0]"));
  Camera camera = TestCamera();
  camera.target = camera.position;
  EXPECT_THAT(RenderErrorOf(KnownScene(), camera), HasSubstr("camera: expected a target"));
}

}  // namespace
}  // namespace capsim::render

namespace capsim::render {
namespace {

// The project's capsule visual mesh (urdf/meshes/capsule.obj, metres, centred, axis z) drawn at a
// known pose lands where the camera projects its centre, as the primitive capsule does.
TEST(Renderer, ProjectCapsuleMeshLandsWhereProjected) {
  const std::string path = std::string(CAPSIM_SOURCE_DIR) + "/urdf/meshes/capsule.obj";
  if (!testing::FileExists(path)) GTEST_SKIP() << path << " does not exist yet";
  RenderFrame frame = KnownScene();
  frame.items[1].geometry = Geometry{};
  frame.items[1].geometry.kind = Geometry::Kind::kMesh;
  frame.items[1].geometry.mesh = path;
  Renderer renderer(SmallOptions());
  const Camera camera = TestCamera();
  Eigen::Vector2d centroid;
  ASSERT_GT(testing::PixelCentroid(renderer.Render(frame, camera), IsRed, &centroid), 40);
  const Eigen::Vector3d p_WGo = frame.items[1].X_WG.translation();
  const auto expected = ProjectToPixel(camera, kWidth, kHeight, p_WGo);
  EXPECT_NEAR(centroid.x(), expected->x(), kCentroidTolPixels);
  EXPECT_NEAR(centroid.y(), expected->y(), kCentroidTolPixels);
}

}  // namespace
}  // namespace capsim::render

namespace capsim::render {
namespace {

// llvmpipe splits the image into tiles rasterized by LP_NUM_THREADS threads (default: one per
// core). The same frame must give the same bytes with none (0) or several (3): the test program
// re-runs this test in child processes with CAPSIM_RENDER_DUMP set, where it only writes the image.
TEST(Renderer, SameBytesWithAnyRasterThreadCount) {
  RenderFrame frame = KnownScene();
  frame.text = "threads";
  if (const char* dump = std::getenv("CAPSIM_RENDER_DUMP")) {
    WritePng(Renderer(SmallOptions()).Render(frame, TestCamera()), dump);
    return;
  }
  const Image here = Renderer(SmallOptions()).Render(frame, TestCamera());
  const std::string dir = testing::MakeTempDir("threads");
  char self[4096] = {};
  ASSERT_GT(readlink("/proc/self/exe", self, sizeof self - 1), 0);  // this test program
  for (const char* threads : {"0", "3"}) {
    const std::string png = dir + "/threads_" + threads + ".png";
    std::string err;
    const int code =
        RunProcess({"env", std::string("LP_NUM_THREADS=") + threads, "CAPSIM_RENDER_DUMP=" + png,
                    self, "--gtest_filter=Renderer.SameBytesWithAnyRasterThreadCount"},
                   nullptr, &err);
    ASSERT_EQ(code, 0) << err;
    EXPECT_TRUE(ReadPng(png).bytes() == here.bytes()) << "LP_NUM_THREADS=" << threads;
  }
}

}  // namespace
}  // namespace capsim::render
