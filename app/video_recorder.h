#pragma once
// Renders a run to MP4 (or PNG frames) in sim time: render::FrameClock decides how many frames
// fall due after each physics step, independent of the physics step, so a 60 s run at
// 30 fps is a 60 s video. Everything that can fail on bad input (resolution, ffmpeg, output path,
// meshes, camera) is checked in the constructor, before the run starts, as a UsageError.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "render/frame_clock.h"
#include "render/renderer.h"
#include "render/video_writer.h"
#include "sim_render/render_frame_builder.h"
#include "scene/scene.h"

namespace capsim::app {

struct VideoRequest {
  std::string out_mp4;     // output video, or empty
  std::string frames_dir;  // PNG frames frame_000000.png ..., or empty (exactly one is set)
  std::optional<int> width, height;  // absent: the scene's render.width/height
  std::optional<double> fps;         // absent: the scene's render.fps
  std::string view;           // "", overview or follow
};

// Applies the CLI's overrides to scene->render; UsageError on bad values.
void ApplyVideoRequest(const VideoRequest& request, sim::Scene* scene);

class VideoRecorder {
 public:
  // scene.render has the request applied. initial: the state at t = 0, drawn once to check meshes.
  VideoRecorder(const sim::Scene& scene, const VideoRequest& request, double duration,
                const sim::FrameState& initial);
  ~VideoRecorder();
  // The state reached at time state.t: emits the frames that fell due.
  void OnState(const sim::FrameState& state);
  // After a physics step: the frames that fell due at world.time(), of the world's state (with the
  // path errors in the text line for a closed-loop scene). Reads the world only when a frame is due.
  void OnWorld(const sim::World& world);
  // Closes the video (renames it into place). Returns the frame count.
  long Finish();

 private:
  void Emit(const sim::FrameState& state);
  sim::RenderFrameBuilder builder_;
  std::unique_ptr<controller::Trajectory> path_;  // the scene's path, or null (open loop)
  std::unique_ptr<render::Renderer> renderer_;
  std::unique_ptr<render::VideoWriter> writer_;
  render::FrameClock clock_;
  std::string frames_dir_;
  long frames_ = 0;
};

}  // namespace capsim::app

namespace capsim::app {
// DIR/run_source.json: the scene path, --set overrides and seed of a run, so `capsim render DIR`
// reloads exactly the scene that ran (runs are deterministic: the replay reproduces every state,
// tether included, and ends in the state hash of DIR/summary.json). seed < 0: the scene's.
void WriteRunSource(const std::string& dir, const std::string& scene_path,
                    const std::vector<std::string>& sets, long long seed);
// The initial state of a scene (arm at q0, capsule at its initial pose, no tether) for validation.
sim::FrameState InitialFrameState(const sim::Scene& scene);
}  // namespace capsim::app
