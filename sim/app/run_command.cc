// `capsim run SCENE --out DIR [--set k=v]...`: the open-loop run (physics-world issue). Writes
// DIR/log.csv and DIR/summary.json (see sim/run_open_loop.h) and prints the summary and the final
// state hash. Bad input: exit code 2, nothing on stdout, no files; a run that fails a state check
// keeps its log and exits with code 1.
#include <cstdio>
#include <memory>
#include <string>

#include "sim/app/command_registry.h"
#include "sim/app/scene_options.h"
#include "sim/run_open_loop.h"
#include "sim/scene_chain.h"
#include "sim/scene_error.h"

namespace capsim::app {
namespace {

struct RunArgs {
  SceneArgs scene;
  std::string out;
};

void Run(const RunArgs& args) {
  const sim::Scene scene = LoadSceneArgs(args.scene);
  std::unique_ptr<sim::ArmModel> arm;
  sim::RunSummary summary;
  try {
    if (!scene.arm.urdf.empty()) {
      arm = std::make_unique<sim::ArmModel>();
      arm->chain = sim::LoadSceneChain(scene);
    }
    sim::RunOptions options;
    options.out_dir = args.out;
    summary = sim::RunScene(scene, arm.get(), options);
  } catch (const sim::SceneError& e) {
    throw UsageError(e.what());
  }
  std::printf("simulated %.3f s in %.3f s wall (%.1fx real time), %lld steps, status: %s\n",
              summary.simulated_time, summary.wall_time, summary.real_time_factor,
              static_cast<long long>(summary.steps), summary.status.c_str());
  std::printf("state hash: %016llx\n", static_cast<unsigned long long>(summary.state_hash));
  if (!summary.ok) throw RunFailure("run stopped: " + summary.status);
}

CommandRegistration registration([](CLI::App& app) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* cmd = app.add_subcommand("run", "Run a scene open loop; write DIR/log.csv and DIR/summary.json");
  AddSceneArgs(cmd, &args->scene);
  cmd->add_option("--out", args->out, "output directory")->required();
  cmd->callback([args] { Run(*args); });
});

}  // namespace
}  // namespace capsim::app
