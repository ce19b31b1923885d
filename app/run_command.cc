// `capsim run SCENE --out DIR [--set k=v]... [--video DIR/run.mp4]`: the open-loop run (the
// scene's script) or, for a scene with a trajectory, the closed loop (app/closed_run.h). Writes
// DIR/log.csv, DIR/summary.json (see sim/run_open_loop.h) and DIR/run_source.json, prints the
// summary and the final state hash; --video renders every state while it runs (both loops).
// Bad input (the scene, the arguments, an output that cannot be written): exit code 2, nothing on
// stdout, no files. A run that fails a state check or a bound keeps its log and exits with code 1.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "common/cli_checks.h"
#include "app/closed_run.h"
#include "app/output_dir.h"
#include "app/video_recorder.h"
#include "app/command_registry.h"
#include "app/scene_options.h"
#include "sim/run_open_loop.h"
#include "sim/scene_validation.h"
#include "scene/scene_chain.h"
#include "scene/scene_error.h"

namespace capsim::app {
namespace {

struct RunArgs {
  SceneArgs scene;
  std::string out;
  long long seed = -1;  // < 0: the scene's run.seed
  int trials = 0;  // 0: the scene's run.trials
  bool force = false;  // --force: replace another run's results in --out
  VideoRequest video;  // --video: render while running (app/video_recorder.h)
};

void Run(const RunArgs& args) {
  sim::Scene scene = LoadSceneArgs(args.scene);
  if (args.seed >= 0) scene.run.seed = static_cast<std::uint64_t>(args.seed);
  const int trials = args.trials > 0 ? args.trials : scene.run.trials;
  const bool closed_loop = scene.trajectory.type != sim::TrajectorySpec::Type::kNone;
  if (!closed_loop && trials != 1) {
    throw UsageError("--trials: expected 1 for a scene without a trajectory (open loop is deterministic)");
  }
  std::unique_ptr<sim::ArmModel> arm;
  if (!scene.arm.urdf.empty()) {
    arm = std::make_unique<sim::ArmModel>();
    arm->chain = sim::LoadSceneChain(scene);
  }
  if (!args.video.out_mp4.empty()) {
    ApplyVideoRequest(args.video, &scene);
    if (closed_loop && trials != 1) throw UsageError("--video: expected a single trial");
  }
  // everything the run would reject, before anything is written
  sim::ValidateRunnable(scene, arm.get());
  OutputDir out(args.out);
  out.ClaimForRun(args.force);
  std::unique_ptr<VideoRecorder> recorder;
  // checks ffmpeg, the output path, sizes and meshes before the run starts (the video may go into
  // the run's own folder, which exists by now)
  if (!args.video.out_mp4.empty()) {
    recorder = std::make_unique<VideoRecorder>(scene, args.video, scene.run.duration,
                                               InitialFrameState(scene));
  }
  WriteRunSource(args.out, args.scene.path, args.scene.sets, args.seed);
  if (closed_loop) {
    TrialOptions trial_options;
    trial_options.scene_path = args.scene.path;
    trial_options.sets = args.scene.sets;
    // rendered while it runs, as the open loop: every state, tether included
    if (recorder) trial_options.on_step = [&recorder](const sim::World& w) { recorder->OnWorld(w); };
    try {
      RunClosedLoopTrials(scene, *arm, args.out, trials, trial_options);
    } catch (const RunFailure&) {
      out.Keep();                      // the log of a stopped run is kept,
      if (recorder) recorder->Finish();  // and so is its video
      throw;
    }
    out.Keep();
    if (recorder) {
      const long frames = recorder->Finish();
      std::printf("video: %ld frames -> %s\n", frames, args.video.out_mp4.c_str());
    }
    return;
  }
  sim::RunOptions options;
  options.out_dir = args.out;
  if (recorder) {
    options.after_step = [&recorder](const sim::World& world) {
      recorder->OnWorld(world);
      return std::string();
    };
  }
  const sim::RunSummary summary = sim::RunScene(scene, arm.get(), options);
  out.Keep();
  if (recorder) recorder->Finish();
  std::printf("simulated %.3f s in %.3f s wall (%.1fx real time), %lld steps, status: %s\n",
              summary.simulated_time, summary.wall_time, summary.real_time_factor,
              static_cast<long long>(summary.steps), summary.status.c_str());
  std::printf("state hash: %016llx\n", static_cast<unsigned long long>(summary.state_hash));
  if (!summary.ok) throw RunFailure("run stopped: " + summary.status);
}

CommandRegistration registration([](CLI::App& app) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* cmd = app.add_subcommand("run", "Run a scene (closed loop if it has a trajectory, else its script); write DIR/log.csv and DIR/summary.json");
  AddSceneArgs(cmd, &args->scene);
  cmd->add_option("--out", args->out, "output directory")->required();
  cmd->add_flag("--force", args->force,
                "replace the results of another run in --out (its log.csv, summary.json, "
                "run_source.json, trial_<k>/; nothing else)");
  cmd->add_option("--seed", args->seed, "noise seed (default: the scene's run.seed)")
      ->check(cli_checks::NonNegative());
  cmd->add_option("--trials", args->trials,
                  "closed loop: trials with seeds seed..seed+K-1, one subfolder each, pooled summary (default: run.trials)")
      ->check(cli_checks::Positive());
  cmd->add_option("--video", args->video.out_mp4, "render the run to this MP4 while it runs (render: section)");
  cmd->callback([args] { Run(*args); });
});

}  // namespace
}  // namespace capsim::app
