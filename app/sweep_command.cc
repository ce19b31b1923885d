// `capsim sweep SCENE --out DIR --set key=values... [--trials K] [--jobs N] [--shard I/N]`,
// `capsim sweep merge DIR... --out DIR` and `capsim sweep plot DIR --x KEY --out FIG.pdf|svg|png`
// (planning sweep/sweep_plan.h, running and merging sweep/sweep_runner.h). Everything is
// validated before the first run: bad input is one line on stderr, exit code 2, no run folder.
// Exit codes of `capsim sweep`: 0 every run of the shard ok; 1 every run was made (and recorded in
// sweep.csv) but at least one is failed, expect-failed or error; 2 bad input, before any run.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "common/cli_checks.h"
#include "app/command_registry.h"
#include "app/python_plot.h"
#include "app/output_dir.h"
#include "scene/scene_error.h"
#include "sweep/sweep_plan.h"
#include "sweep/sweep_runner.h"

namespace capsim::app {
namespace {

namespace fs = std::filesystem;

struct SweepArgs {
  std::string scene, out, shard;
  std::vector<std::string> sets;
  int trials = 1;
  int jobs = 0;  // 0: the number of cores
};

std::string SelfExe() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw InputError("cannot find the capsim binary (/proc/self/exe)");
  return p.string();
}

void Sweep(const SweepArgs& args) {
  if (args.scene.empty()) throw UsageError("sweep: expected SCENE (or `sweep merge`, `sweep plot`)");
  if (args.out.empty()) throw UsageError("sweep: --out DIR is required");
  const sim::SweepPlan plan = sim::MakeSweepPlan(args.scene, args.sets, args.trials, args.shard);
  for (const std::string& note : plan.notes) std::fprintf(stderr, "capsim sweep: note: %s\n", note.c_str());
  sim::SweepOptions options;
  options.out_dir = args.out;
  options.exe = SelfExe();
  options.jobs = args.jobs > 0 ? args.jobs : std::max(1u, std::thread::hardware_concurrency());
  OutputDir out(args.out);
  const sim::SweepCounts counts = sim::RunSweep(plan, options);
  out.Keep();
  std::printf("sweep %s shard %d/%d: %d runs (%d already complete): %d ok, %d failed, "
              "%d expect-failed, %d error\n",
              plan.identity.c_str(), plan.shard_index, plan.shard_count, counts.total,
              counts.skipped, counts.ok, counts.failed, counts.expect_failed, counts.error);
  std::printf("wrote %s\n", (fs::path(args.out) / "sweep.csv").string().c_str());
  std::fflush(stdout);
  if (counts.NotOk() > 0) {
    throw RunFailure(std::to_string(counts.NotOk()) + " of " + std::to_string(counts.total) +
                     " runs not ok (status and message in " +
                     (fs::path(args.out) / "sweep.csv").string() + ")");
  }
}

struct PlotArgs {
  std::string dir, x, out;
  std::vector<std::string> y;  // empty: capsim.plot's default (the mean lateral deviation and heading error)
  bool logx = false;
  std::string size;
  double dpi = 0;
};

// Through matplotlib: python/capsim/plot.py's sweep figure (app/python_plot.h).
void Plot(const PlotArgs& args) {
  if (!fs::is_regular_file(fs::path(args.dir) / "sweep.csv"))
    throw UsageError(args.dir + ": no sweep.csv (expected the folder capsim sweep wrote)");
  std::vector<std::string> a = {args.dir, "--x", args.x, "--out", args.out};
  if (!args.y.empty()) {
    std::string ys;
    for (const std::string& y : args.y) ys += (ys.empty() ? "" : ",") + y;
    a.insert(a.end(), {"--y", ys});
  }
  if (args.logx) a.push_back("--logx");
  if (!args.size.empty()) a.insert(a.end(), {"--size", args.size});
  if (args.dpi > 0) a.insert(a.end(), {"--dpi", std::to_string(args.dpi)});
  RunPythonPlot(a);
}

CommandRegistration registration([](CLI::App& app) {
  auto args = std::make_shared<SweepArgs>();
  CLI::App* cmd = app.add_subcommand("sweep", "Run a parameter sweep: the product of --set value lists, K trials each; sweep.csv + runs/<i>/");
  cmd->add_option("SCENE", args->scene, "scene file (YAML)");
  cmd->add_option("--out", args->out, "output directory (resumable: run the same command again)");
  cmd->add_option("--set", args->sets,
                  "key.path=v1,v2,... | start:stop:count | log:start:stop:count (repeatable; first varies slowest)")
      ->type_size(1)
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  cmd->add_option("--trials", args->trials, "trials per combination, seeds run.seed + 0..K-1")
      ->check(cli_checks::Positive());
  cmd->add_option("--jobs", args->jobs, "runs at a time (default: number of cores)")
      ->check(cli_checks::Positive());
  cmd->add_option("--shard", args->shard, "I/N: only the runs whose index % N == I");

  auto merge_dirs = std::make_shared<std::vector<std::string>>();
  auto merge_out = std::make_shared<std::string>();
  CLI::App* merge = cmd->add_subcommand("merge", "Join shard folders into one sweep.csv; checks that none is missing");
  merge->add_option("DIR", *merge_dirs, "shard folders")->required();
  merge->add_option("--out", *merge_out, "output directory")->required();
  merge->callback([merge_dirs, merge_out] {
    sim::MergeSweeps(*merge_dirs, *merge_out);
    std::printf("merged %zu shard folders into %s\n", merge_dirs->size(),
                (fs::path(*merge_out) / "sweep.csv").string().c_str());
  });

  auto plot = std::make_shared<PlotArgs>();
  CLI::App* pcmd = cmd->add_subcommand("plot", "Figure of summary figures against one swept key: each run, mean and sd over the trials (matplotlib)");
  pcmd->add_option("DIR", plot->dir, "sweep folder")->required();
  pcmd->add_option("--x", plot->x, "the swept key on the x axis")->required();
  pcmd->add_option("--y", plot->y,
                   "summary figures, one panel each; a prefix such as lateral_deviation: its _mean_ and _max_ "
                   "(default: lateral_deviation_mean_mm,heading_error_mean_rad)")
      ->delimiter(',');
  pcmd->add_flag("--logx", plot->logx, "x axis in decades");
  pcmd->add_option("--out", plot->out, "figure file: .pdf, .svg or .png")->required();
  pcmd->add_option("--size", plot->size, "WIDTHxHEIGHT in inches (default 6x5)");
  pcmd->add_option("--dpi", plot->dpi, "resolution of a PNG (default 200)");
  pcmd->callback([plot] { Plot(*plot); });

  cmd->callback([cmd, merge, pcmd, args] {
    if (cmd->got_subcommand(merge) || cmd->got_subcommand(pcmd)) return;
    Sweep(*args);
  });
});

}  // namespace
}  // namespace capsim::app
