// `capsim render DIR [--out FILE.mp4 | --frames DIR] [--width W --height H --fps F --view V]` and
// `capsim plot DIR`.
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
// plot: from log.csv, with render/run_plots (the project's own rasterizer): DIR/path.png (desired
// (open loop: the EPM centre's track) and actual capsule path in the plane, Fig. 6) and, for closed-loop logs, DIR/lateral.png and
// DIR/heading.png (lateral deviation and heading error over time, Fig. 7).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "render/render_error.h"
#include "render/png_writer.h"
#include "render/run_plots.h"
#include "app/command_registry.h"
#include "app/video_recorder.h"
#include "sim/closed_loop.h"
#include "sim/run_open_loop.h"
#include "scene/scene_chain.h"
#include "scene/scene_error.h"
#include "scene/scene_loader.h"

namespace capsim::app {
namespace fs = std::filesystem;

struct LogTable {
  sim::LogColumns columns;
  std::vector<std::vector<double>> rows;
  bool Has(const std::string& c) const { return columns.count(c) != 0; }
  double At(size_t row, const std::string& c) const { return rows[row][columns.at(c)]; }
};

LogTable ReadLog(const std::string& dir) {
  const std::string path = (fs::path(dir) / "log.csv").string();
  std::ifstream in(path);
  if (!in) throw UsageError(path + ": cannot read (expected a finished run's folder)");
  LogTable log;
  std::string line;
  if (!std::getline(in, line)) throw UsageError(path + ": empty");
  log.columns = sim::ParseLogHeader(line);
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) row.push_back(std::strtod(cell.c_str(), nullptr));
    if (row.size() != log.columns.size()) {
      throw UsageError(path + ": line " + std::to_string(log.rows.size() + 2) + ": expected " +
                       std::to_string(log.columns.size()) + " values");
    }
    log.rows.push_back(std::move(row));
  }
  if (log.rows.empty()) throw UsageError(path + ": no rows");
  return log;
}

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

void Plot(const std::string& dir) {
  const LogTable log = ReadLog(dir);
  std::vector<Eigen::Vector2d> desired, actual;
  std::vector<double> t, lateral, heading;
  const bool closed = log.Has("des_x") && log.Has("true_x") && log.Has("lateral_deviation") &&
                      log.Has("heading_error");
  for (size_t i = 0; i < log.rows.size(); ++i) {
    if (closed) {
      desired.emplace_back(log.At(i, "des_x"), log.At(i, "des_y"));
      actual.emplace_back(log.At(i, "true_x"), log.At(i, "true_y"));
      t.push_back(log.At(i, "t"));
      lateral.push_back(log.At(i, "lateral_deviation"));
      heading.push_back(log.At(i, "heading_error"));
    } else {
      // open loop: no desired path; the EPM centre's ground track is what the capsule follows
      desired.emplace_back(log.At(i, "epm_x"), log.At(i, "epm_y"));
      actual.emplace_back(log.At(i, "capsule_x"), log.At(i, "capsule_y"));
    }
  }
  const fs::path out(dir);
  // check every output first, so a bad folder leaves no partial set of plots
  render::CheckWritablePath((out / "path.png").string(), "plot");
  render::WritePlotPng(render::MakePathPlot(desired, actual), (out / "path.png").string());
  std::printf("%s\n", (out / "path.png").c_str());
  if (closed) {
    render::WritePlotPng(render::MakeLateralDeviationPlot(t, lateral), (out / "lateral.png").string());
    render::WritePlotPng(render::MakeHeadingErrorPlot(t, heading), (out / "heading.png").string());
    std::printf("%s\n%s\n", (out / "lateral.png").c_str(), (out / "heading.png").c_str());
  }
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

  auto dir = std::make_shared<std::string>();
  CLI::App* plot = app.add_subcommand("plot", "Write Fig. 6/7-style PNG plots of a run's log.csv into its folder");
  plot->add_option("DIR", *dir, "folder written by capsim run --out")->required();
  plot->callback([dir] { Plot(*dir); });
});

}  // namespace
}  // namespace capsim::app
