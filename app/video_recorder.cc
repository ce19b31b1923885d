// See video_recorder.h.
#include "app/video_recorder.h"

#include <cstdio>
#include <filesystem>

#include "render/png_writer.h"
#include "render/render_error.h"
#include "app/command_registry.h"
#include "scene/scene_trajectory.h"

namespace capsim::app {

void ApplyVideoRequest(const VideoRequest& request, sim::Scene* scene) {
  sim::RenderSpec& spec = scene->render;
  // given values replace the scene's, and are checked as the scene's are (0 is no default)
  if (request.width) spec.width = *request.width;
  if (request.height) spec.height = *request.height;
  if (request.fps) spec.fps = *request.fps;
  if (request.view == "overview") {
    spec.view = sim::RenderSpec::View::kOverview;
    spec.has_camera = false;
  } else if (request.view == "follow") {
    spec.view = sim::RenderSpec::View::kFollow;
    spec.has_camera = false;
  } else if (!request.view.empty()) {
    throw UsageError("--view: expected overview or follow, got \"" + request.view + "\"");
  }
  if (spec.width < 16 || spec.width > 4096 || spec.width % 2 || spec.height < 16 ||
      spec.height > 4096 || spec.height % 2) {
    throw UsageError("--width/--height: expected even sizes in 16..4096 pixels, got " +
                     std::to_string(spec.width) + "x" + std::to_string(spec.height));
  }
  if (!(spec.fps > 0 && spec.fps <= 240)) {
    throw UsageError("--fps: expected a frame rate in (0, 240], got " + std::to_string(spec.fps));
  }
}

VideoRecorder::VideoRecorder(const sim::Scene& scene, const VideoRequest& request, double duration,
                             const sim::FrameState& initial)
    : builder_(scene), clock_(scene.render.fps, duration), frames_dir_(request.frames_dir) {
  std::string unused;
  path_ = sim::MakeSceneTrajectory(scene.trajectory, &unused);  // null without a trajectory
  render::RenderOptions options;
  options.width = scene.render.width;
  options.height = scene.render.height;
  options.grid_z = scene.floor.pose.position.z() + 0.5 * scene.floor.size.z() + 1e-4;
  render::VideoOptions video;
  video.width = options.width;
  video.height = options.height;
  video.fps = scene.render.fps;
  if (!request.out_mp4.empty()) render::ValidateVideoOptions(request.out_mp4, video);
  if (!frames_dir_.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(frames_dir_, ec);
    render::CheckWritablePath((std::filesystem::path(frames_dir_) / "frame_000000.png").string(),
                              "--frames");
  }
  renderer_ = std::make_unique<render::Renderer>(options);
  renderer_->ValidateFrame(builder_.Build(initial));
  render::ValidateCamera(builder_.MakeCamera(initial), scene.file + ": render.camera");
  builder_.ClearTrace();
  if (!request.out_mp4.empty()) writer_ = std::make_unique<render::VideoWriter>(request.out_mp4, video);
}

VideoRecorder::~VideoRecorder() = default;

void VideoRecorder::Emit(const sim::FrameState& state) {
  const render::Image image = renderer_->Render(builder_.Build(state), builder_.MakeCamera(state));
  if (writer_) writer_->AddFrame(image);
  if (!frames_dir_.empty()) {
    char name[32];
    std::snprintf(name, sizeof(name), "frame_%06ld.png", frames_);
    render::WritePng(image, (std::filesystem::path(frames_dir_) / name).string());
  }
  ++frames_;
}

void VideoRecorder::OnState(const sim::FrameState& state) {
  for (long n = clock_.FramesDue(state.t); n > 0; --n) Emit(state);
}

void VideoRecorder::OnWorld(const sim::World& world) {
  long n = clock_.FramesDue(world.time());
  if (n == 0) return;
  const sim::FrameState state = sim::FrameStateFromWorld(world, path_.get());
  for (; n > 0; --n) Emit(state);
}

long VideoRecorder::Finish() {
  if (writer_) writer_->Finish();
  return frames_;
}

}  // namespace capsim::app

#include <fstream>
#include <nlohmann/json.hpp>

#include "scene/scene_chain.h"

namespace capsim::app {

void WriteRunSource(const std::string& dir, const std::string& scene_path,
                    const std::vector<std::string>& sets, long long seed) {
  if (dir.empty()) return;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  nlohmann::json j;
  j["scene"] = std::filesystem::absolute(scene_path).string();
  j["sets"] = sets;
  j["seed"] = seed;
  const std::filesystem::path path = std::filesystem::path(dir) / "run_source.json";
  {
    std::ofstream out(path.string() + ".tmp");
    out << j.dump(2) << "\n";
    out.close();  // a failing flush (a full disk) shows here, before the file gets its name
    if (!out) throw InputError(path.string() + ".tmp: cannot write (is the disk full?)");
  }
  std::filesystem::rename(path.string() + ".tmp", path);
}

sim::FrameState InitialFrameState(const sim::Scene& scene) {
  sim::FrameState s;
  if (!scene.arm.urdf.empty()) {
    s.q = scene.arm.q0;
    s.X_WE = controller::CalcEpmPose(sim::LoadSceneChain(scene), s.q);
  }
  s.X_WC = scene.capsule.initial.ToIsometry();
  return s;
}

}  // namespace capsim::app
