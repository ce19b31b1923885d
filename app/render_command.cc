// `capsim render DIR [--out FILE.mp4 | --frames DIR] [--width W --height H --fps F --view V]` and
// `capsim plot DIR [--out FIG.pdf|svg|png] [--size WxH] [--dpi N]`.
//
// render: a finished run's folder holds run_source.json (scene path, --set overrides and seed,
// written by `capsim run`), summary.json and log.csv. The run is replayed, open or closed loop:
// runs are deterministic (the closed loop's noise comes from the recorded seed), so re-running the
// scene reproduces every state, including the tether's link poses that log.csv does not carry,
// and the final state hash is checked against summary.json (a mismatch is a RunFailure, exit 1:
// the scene or a mesh changed since the run). Replay rather than a log of link poses: nothing
// extra is stored per run (a sweep of hundreds of runs stays small), any frame rate or view can be
// chosen afterwards, and the hash proves the frames show the run that was made; the cost is the
// run's own time again (the closed loop runs at ~0.3x real time). A folder of several trials is
// rendered one trial at a time: `capsim render DIR/trial_<k>` (each has its run_source.json).
//
// plot: the run's figure through matplotlib (python/capsim/plot.py: the paths in the plane with
// the spread over the trials, Fig. 6, and the lateral deviation and heading error, Fig. 7; an
// open-loop run's capsule path and EPM track), into DIR/figure.png or --out.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "render/render_error.h"
#include "app/command_registry.h"
#include "app/python_plot.h"
#include "app/video_recorder.h"
#include "sim/closed_loop.h"
#include "sim/run_open_loop.h"
#include "scene/scene_chain.h"
#include "scene/scene_error.h"
#include "scene/scene_loader.h"

namespace capsim::app {
namespace fs = std::filesystem;

nlohmann::json ReadJson(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw UsageError(path.string() + ": cannot read (expected a folder written by capsim run)");
  try {
    return nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw UsageError(path.string() + ": not JSON");
  }
}

namespace {

struct RenderArgs {
  std::string dir;
  VideoRequest video;
};

void Render(RenderArgs args) {
  if (args.video.out_mp4.empty() == args.video.frames_dir.empty()) {
    throw UsageError("render: expected exactly one of --out FILE.mp4 and --frames DIR");
  }
  const nlohmann::json source = ReadJson(fs::path(args.dir) / "run_source.json");
  const nlohmann::json summary = ReadJson(fs::path(args.dir) / "summary.json");
  sim::Scene scene;
  try {
    scene = sim::LoadScene(source.at("scene").get<std::string>(),
                           source.at("sets").get<std::vector<std::string>>());
    if (source.at("seed").get<long long>() >= 0) scene.run.seed = source.at("seed").get<std::uint64_t>();
  } catch (const sim::SceneError& e) {
    throw UsageError(e.what());
  } catch (const nlohmann::json::exception& e) {
    throw UsageError(args.dir + "/run_source.json: expected keys scene, sets, seed");
  }
  if (summary.contains("trials") && summary["trials"].is_array()) {
    throw UsageError(args.dir + ": holds " + std::to_string(summary["trials"].size()) +
                     " trials; render one of them: capsim render " + args.dir + "/trial_<k>");
  }
  ApplyVideoRequest(args.video, &scene);
  const bool closed_loop = scene.trajectory.type != sim::TrajectorySpec::Type::kNone;
  const double duration = summary.value("simulated_time_s", scene.run.duration);
  std::unique_ptr<sim::ArmModel> arm;
  if (!scene.arm.urdf.empty()) {
    arm = std::make_unique<sim::ArmModel>();
    arm->chain = sim::LoadSceneChain(scene);
  }
  if (closed_loop && !arm) throw UsageError(scene.file + ": trajectory: a closed loop needs an arm");
  VideoRecorder recorder(scene, args.video, duration, InitialFrameState(scene));
  // no out_dir: the run's own files are left alone
  sim::RunSummary replay;
  if (closed_loop) {
    replay = sim::RunClosedLoop(scene, *arm, "", {},
                                [&recorder](const sim::World& world) { recorder.OnWorld(world); })
                 .run;
  } else {
    sim::RunOptions options;
    options.after_step = [&recorder](const sim::World& world) {
      recorder.OnWorld(world);
      return std::string();
    };
    replay = sim::RunScene(scene, arm.get(), options);
  }
  char hash[32];
  std::snprintf(hash, sizeof(hash), "%016llx", static_cast<unsigned long long>(replay.state_hash));
  if (summary.value("state_hash", std::string()) != hash) {
    throw RunFailure("render: the replay of " + args.dir + " ended in state " + hash +
                     ", summary.json says " + summary.value("state_hash", std::string("?")) +
                     " (scene or URDF changed since the run)");
  }
  const long frames = recorder.Finish();
  std::printf("rendered %ld frames, replay state hash %s matches the run\n", frames, hash);
}

struct PlotArgs {
  std::string dir, out, size;
  double dpi = 0;
};

// Through matplotlib: python/capsim/plot.py's run figure (app/python_plot.h).
void Plot(const PlotArgs& args) {
  const std::string out = args.out.empty() ? (fs::path(args.dir) / "figure.png").string() : args.out;
  std::vector<std::string> a = {args.dir, "--out", out};
  if (!args.size.empty()) a.insert(a.end(), {"--size", args.size});
  if (args.dpi > 0) a.insert(a.end(), {"--dpi", std::to_string(args.dpi)});
  RunPythonPlot(a);
}

void AddVideoOptions(CLI::App* cmd, VideoRequest* video) {
  cmd->add_option("--width", video->width, "frame width, pixels, even (default: render.width)");
  cmd->add_option("--height", video->height, "frame height, pixels, even (default: render.height)");
  cmd->add_option("--fps", video->fps, "frames per simulated second (default: render.fps)");
  cmd->add_option("--view", video->view, "overview or follow (default: render.view)");
}

CommandRegistration registration([](CLI::App& app) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* cmd = app.add_subcommand("render", "Render a finished run's folder to MP4 or PNG frames");
  cmd->add_option("DIR", args->dir, "folder written by capsim run --out")->required();
  cmd->add_option("--out", args->video.out_mp4, "output video (MP4, H.264)");
  cmd->add_option("--frames", args->video.frames_dir, "output folder of PNG frames");
  AddVideoOptions(cmd, &args->video);
  cmd->callback([args] { Render(*args); });

  auto plot_args = std::make_shared<PlotArgs>();
  CLI::App* plot = app.add_subcommand("plot", "Fig. 6/7-style figure of a run (all its trials, or one trial's folder) through matplotlib");
  plot->add_option("DIR", plot_args->dir, "folder written by capsim run --out, or one of its trial_<k>/")->required();
  plot->add_option("--out", plot_args->out, "figure file: .pdf, .svg or .png (default DIR/figure.png)");
  plot->add_option("--size", plot_args->size, "WIDTHxHEIGHT in inches (default 7x7.5)");
  plot->add_option("--dpi", plot_args->dpi, "resolution of a PNG (default 200)");
  plot->callback([plot_args] { Plot(*plot_args); });
});

}  // namespace
}  // namespace capsim::app
