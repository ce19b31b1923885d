// `capsim sweep SCENE --out DIR --set key=values... [--trials K] [--jobs N] [--shard I/N]`,
// `capsim sweep merge DIR... --out DIR` and `capsim sweep plot DIR --x KEY --out FILE.png`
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
#include "render/image.h"
#include "render/plot.h"
#include "render/png_writer.h"
#include "render/render_error.h"
#include "app/command_registry.h"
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
  std::vector<std::string> y = {"lateral_deviation", "heading_error"};
  bool logx = false;
};

// Runs that ran to their end: ok, or expect-failed (their figures are whole; a bound missed is a
// result worth plotting). Failed (stopped) and error runs are left out.
bool Plotted(const std::string& status) { return status == "ok" || status == "expect-failed"; }

// Column `y` of the plotted rows by x value: {x -> values}. Uses `col`, which must exist.
std::map<double, std::vector<double>> Group(const std::vector<std::vector<std::string>>& csv,
                                            size_t xcol, size_t col, size_t status) {
  std::map<double, std::vector<double>> g;
  for (size_t r = 1; r < csv.size(); ++r) {
    if (csv[r].size() <= std::max({xcol, col, status}) || !Plotted(csv[r][status])) continue;
    char* end = nullptr;
    const double x = std::strtod(csv[r][xcol].c_str(), &end);
    const double v = std::strtod(csv[r][col].c_str(), nullptr);
    if (end == csv[r][xcol].c_str()) throw UsageError("--x: value '" + csv[r][xcol] + "' is not a number");
    g[x].push_back(v);
  }
  return g;
}

void Plot(const PlotArgs& args) {
  std::vector<std::vector<std::string>> csv;
  csv = sim::ReadSweepCsv((fs::path(args.dir) / "sweep.csv").string());
  if (csv.size() < 2) throw UsageError(args.dir + "/sweep.csv: no runs");
  const std::vector<std::string>& head = csv[0];
  auto find = [&](const std::string& name) -> long {
    for (size_t i = 0; i < head.size(); ++i)
      if (head[i] == name) return static_cast<long>(i);
    return -1;
  };
  auto find_prefix = [&](const std::string& prefix) -> long {
    for (size_t i = 0; i < head.size(); ++i)
      if (head[i].rfind(prefix, 0) == 0) return static_cast<long>(i);
    return -1;
  };
  const long xcol = find(args.x), status = find("status");
  if (xcol < 0 || status < 0) throw UsageError("--x " + args.x + ": not a column of " + args.dir + "/sweep.csv");
  std::vector<render::PlotSpec> specs;
  for (const std::string& y : args.y) {
    // y_mean_<unit> / y_max_<unit> (closed-loop metrics): mean of the runs' means, max of their
    // maxima over the trials; else a plain column: its mean and max over the trials.
    long mean_col = find_prefix(y + "_mean_"), max_col = find_prefix(y + "_max_");
    std::string unit;
    if (mean_col >= 0 && max_col >= 0) {
      unit = head[mean_col].substr(y.size() + 6);
    } else if (find(y) >= 0) {
      mean_col = max_col = find(y);
    } else {
      throw UsageError("--y " + y + ": no column " + y + " or " + y + "_mean_*/" + y + "_max_* in " + args.dir + "/sweep.csv");
    }
    render::PlotSpec spec;
    spec.width = 900;
    spec.height = 450;
    spec.title = y + " against " + args.x;  // short enough for the panel width
    spec.x_label = args.logx ? "log10 " + args.x : args.x;
    spec.y_label = unit.empty() ? y : y + " (" + unit + ")";
    const auto means = Group(csv, xcol, mean_col, status), maxes = Group(csv, xcol, max_col, status);
    render::PlotSeries sm, sx;
    sm.label = "mean of trials";
    sx.label = "max of trials";
    sx.color = {0.8f, 0.2f, 0.1f};
    sx.dashed = true;
    for (const auto& [x, v] : means) {
      double s = 0;
      for (double e : v) s += e;
      sm.x.push_back(args.logx ? std::log10(x) : x);
      sm.y.push_back(s / v.size());
    }
    for (const auto& [x, v] : maxes) {
      sx.x.push_back(args.logx ? std::log10(x) : x);
      sx.y.push_back(*std::max_element(v.begin(), v.end()));
    }
    if (sm.x.empty()) throw UsageError(args.dir + "/sweep.csv: no run that ran to its end (ok or expect-failed) to plot");
    spec.series = {sm, sx};
    specs.push_back(spec);
  }
  render::CheckWritablePath(args.out, "--out");
  // panels stacked top to bottom in one PNG
  std::vector<render::Image> panels;
  int height = 0;
  for (const auto& s : specs) panels.push_back(render::DrawPlot(s)), height += s.height;
  render::Image all(specs[0].width, height, render::Rgb{255, 255, 255});
  int top = 0;
  for (const render::Image& p : panels) {
    for (int v = 0; v < p.height(); ++v)
      for (int u = 0; u < p.width(); ++u) all.set(u, top + v, p.at(u, v));
    top += p.height();
  }
  render::WritePng(all, args.out);
  std::printf("wrote %s\n", args.out.c_str());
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
  CLI::App* pcmd = cmd->add_subcommand("plot", "PNG of summary figures (mean and max over trials) against one swept key");
  pcmd->add_option("DIR", plot->dir, "sweep folder")->required();
  pcmd->add_option("--x", plot->x, "the swept key on the x axis")->required();
  pcmd->add_option("--y", plot->y, "figures, one panel each (default: lateral_deviation heading_error)")
      ->delimiter(',');
  pcmd->add_flag("--logx", plot->logx, "x axis in decades (log10)");
  pcmd->add_option("--out", plot->out, "PNG file")->required();
  pcmd->callback([plot] { Plot(*plot); });

  cmd->callback([cmd, merge, pcmd, args] {
    if (cmd->got_subcommand(merge) || cmd->got_subcommand(pcmd)) return;
    Sweep(*args);
  });
});

}  // namespace
}  // namespace capsim::app
