// Frames per second of the OSMesa renderer for a scene like a run's: 20 shaded items (floor, two
// barriers, a six-link arm with the EPM, the capsule and nine tether links), the desired path and a
// 600-point trace, the EPM axis arrow and the text line. Reported as items_per_second = frames/s;
// BM_RenderAndEncode adds the ffmpeg pipe.
//   build-render/bench/render_bench --benchmark_repetitions=5
//   --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>

#include "render/camera.h"
#include "render/renderer.h"
#include "render/subprocess.h"
#include "render/video_writer.h"

namespace capsim::render {
namespace {

DrawItem Box(const Eigen::Vector3d& size, const Eigen::Vector3d& p, Color color) {
  DrawItem item;
  item.geometry.kind = Geometry::Kind::kBox;
  item.geometry.size = size;
  item.X_WG.translation() = p;
  item.color = color;
  return item;
}

DrawItem Round(Geometry::Kind kind, double radius, double length, const Eigen::Isometry3d& X_WG,
               Color color) {
  DrawItem item;
  item.geometry.kind = kind;
  item.geometry.radius = radius;
  item.geometry.length = length;
  item.X_WG = X_WG;
  item.color = color;
  return item;
}

// Frame `k` of a made-up run: the arm and capsule move so no two frames are alike.
RenderFrame RunLikeFrame(int k) {
  const double t = 0.033 * k;
  RenderFrame frame;
  frame.items.push_back(Box({1.2, 1.0, 0.02}, {0.2, 0.0, -0.01}, {0.55f, 0.55f, 0.58f}));
  frame.items.push_back(Box({0.6, 0.01, 0.05}, {0.3, 0.06, 0.025}, {0.35f, 0.55f, 0.8f}));
  frame.items.push_back(Box({0.6, 0.01, 0.05}, {0.3, -0.06, 0.025}, {0.35f, 0.55f, 0.8f}));
  // arm: six links zig-zagging up from (-0.3, 0, 0), swinging with t
  Eigen::Vector3d p(-0.3, 0.0, 0.0);
  for (int i = 0; i < 6; ++i) {
    const Eigen::Vector3d d =
        Eigen::Vector3d(std::cos(0.5 * t + i), std::sin(0.3 * t + 0.5 * i), 1.5 - 0.4 * i)
            .normalized();
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), d).toRotationMatrix();
    X.translation() = p + 0.08 * d;
    frame.items.push_back(
        Round(Geometry::Kind::kCylinder, 0.04 - 0.004 * i, 0.16, X, {0.9f, 0.9f, 0.92f}));
    p += 0.16 * d;
  }
  Eigen::Isometry3d X_WE = Eigen::Isometry3d::Identity();
  X_WE.translation() = Eigen::Vector3d(0.3 + 0.1 * std::sin(t), 0.0, 0.15);
  frame.items.push_back(Round(Geometry::Kind::kCylinder, 0.0254, 0.0508, X_WE, {0.8f, 0.2f, 0.2f}));
  // capsule and tether along the channel between the barriers
  const double x_c = 0.1 + 0.3 * (0.5 + 0.5 * std::sin(0.2 * t));
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  X_WC.translation() = Eigen::Vector3d(x_c, 0.0, 0.01);
  frame.items.push_back(Round(Geometry::Kind::kCapsule, 0.01, 0.022, X_WC, {1.0f, 0.8f, 0.1f}));
  for (int i = 0; i < 9; ++i) {
    Eigen::Isometry3d X = X_WC;
    X.translation().x() = x_c - 0.011 - 0.02 * (i + 0.5);
    frame.items.push_back(Round(Geometry::Kind::kCapsule, 0.003, 0.02, X, {0.2f, 0.2f, 0.2f}));
  }
  Polyline desired;
  desired.color = {0.2f, 1.0f, 0.3f};
  for (int i = 0; i <= 200; ++i) {
    const double x = 0.6 * i / 200.0;
    desired.points_W.emplace_back(x, 0.02 * std::sin(2.0 * M_PI * x / 0.2), 0.001);
  }
  Polyline trace;
  trace.color = {1.0f, 1.0f, 0.0f};
  for (int i = 0; i < 600; ++i) {
    const double x = 0.6 * i / 600.0;
    trace.points_W.emplace_back(x, 0.02 * std::sin(2.0 * M_PI * x / 0.2 + 0.1), 0.002);
  }
  frame.polylines = {desired, trace};
  Arrow axis;
  axis.p_WO = X_WE.translation();
  axis.direction_W = Eigen::Vector3d(std::cos(t), std::sin(t), 0.0);
  frame.arrows.push_back(axis);
  frame.text = "t=" + std::to_string(t) + " s  lateral 1.23 mm  heading 4.5 deg";
  return frame;
}

void BM_RenderRunFrame(benchmark::State& state) {
  RenderOptions options;
  options.width = static_cast<int>(state.range(0));
  options.height = static_cast<int>(state.range(1));
  Renderer renderer(options);
  const Camera camera = MakeOverviewCamera(
      Eigen::AlignedBox3d(Eigen::Vector3d(-0.4, -0.3, 0.0), Eigen::Vector3d(0.6, 0.3, 0.6)));
  std::vector<RenderFrame> frames;
  for (int k = 0; k < 30; ++k) frames.push_back(RunLikeFrame(k));
  renderer.Render(frames[0], camera);  // compile display lists outside the timing
  std::size_t k = 0;
  for (auto _ : state) {
    Image image = renderer.Render(frames[k++ % frames.size()], camera);
    benchmark::DoNotOptimize(image.bytes().data());
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["items"] = static_cast<double>(frames[0].items.size());
}
BENCHMARK(BM_RenderRunFrame)
    ->Args({640, 480})
    ->Args({1280, 720})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The whole video path: render, then pipe the frame into ffmpeg (libx264 veryfast, one thread).
// Frames still in ffmpeg's buffers when timing stops are encoded in Finish(), outside the loop;
// with hundreds of iterations that tail (x264's few-frame lookahead) is a small part.
void BM_RenderAndEncode(benchmark::State& state) {
  if (FindExecutable("ffmpeg").empty()) {
    state.SkipWithError("ffmpeg not installed");
    return;
  }
  RenderOptions options;
  options.width = static_cast<int>(state.range(0));
  options.height = static_cast<int>(state.range(1));
  Renderer renderer(options);
  const Camera camera = MakeOverviewCamera(
      Eigen::AlignedBox3d(Eigen::Vector3d(-0.4, -0.3, 0.0), Eigen::Vector3d(0.6, 0.3, 0.6)));
  std::vector<RenderFrame> frames;
  for (int k = 0; k < 30; ++k) frames.push_back(RunLikeFrame(k));
  VideoOptions video;
  video.width = options.width;
  video.height = options.height;
  const std::string path = "/tmp/capsim_render_bench_" + std::to_string(getpid()) + ".mp4";
  VideoWriter writer(path, video);
  // ffmpeg's start-up (probing the pipe, x264 init: ~0.1-1 s on a loaded machine) is paid once per
  // video, not per frame: ten warm-up frames take it out of the timing
  for (int w = 0; w < 10; ++w) writer.AddFrame(renderer.Render(frames[w], camera));
  std::size_t k = 0;
  for (auto _ : state) writer.AddFrame(renderer.Render(frames[k++ % frames.size()], camera));
  writer.Finish();
  std::remove(path.c_str());
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RenderAndEncode)
    ->Args({640, 480})
    ->Args({1280, 720})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace capsim::render

BENCHMARK_MAIN();
