#pragma once
// Runs a SweepPlan (sweep/sweep_plan.h): each run is a child process `EXE run SCENE --out
// DIR/runs/<index> --seed S --trials 1 --set ...` of the capsim binary itself, N at a time. Child
// processes (not threads) because the run code is then exactly `capsim run` (same files, same
// checks), a crash or abort in one run cannot take down the sweep, and a killed sweep leaves nothing
// running: every child gets PR_SET_PDEATHSIG = SIGKILL.
//
// Files of DIR:
//   sweep.json       the plan: identity, scene, axes and values, trials, base seed, shard, columns
//   sweep.csv        one row per run of the shard, ascending index, rewritten (tmp + rename) after
//                    every run: index, trial, seed, one column per axis, status (ok | failed |
//                    expect-failed | error | pending), message, then every summary.json figure
//                    (nested keys joined by '.',
//                    sorted by name; wall_time_s and real_time_factor are the only timing columns)
//   runs/<index>/    log.csv, summary.json (as `capsim run` writes them), capsim.out, capsim.err
// A run is complete when runs/<index>/summary.json exists (the run loop writes it by tmp + rename);
// starting the same sweep again skips complete runs, deletes and redoes the others. A run whose
// summary says not ok is "failed" (message: its status); a closed-loop run that ran to its end but
// fails one of the scene's `expect:` bounds (checked here on its summary.json with the same
// sim::CheckExpect as `capsim run`, so a resumed sweep judges it the same) is "expect-failed"
// (message: every failed bound, "; "-separated); a child that exits without a summary
// (a parameter combination the loader rejects, a crash) is "error" (message: its last stderr line)
// and is redone on resume. Neither stops the sweep.
#include <string>
#include <vector>

#include "sweep/sweep_plan.h"

namespace capsim::sim {

struct SweepOptions {
  std::string out_dir;
  std::string exe;  // the capsim binary (/proc/self/exe)
  int jobs = 1;
};

struct SweepCounts {
  int total = 0;    // runs of this shard
  int skipped = 0;  // complete before this start
  int ok = 0, failed = 0, expect_failed = 0, error = 0;
  void Add(const std::string& status);  // counts one row's status
  int NotOk() const { return failed + expect_failed + error; }
};

// Throws SceneError (bad input, before any run) if DIR holds a different sweep or shard, or is in
// use by another sweep (a lock file); std::runtime_error if files cannot be written.
SweepCounts RunSweep(const SweepPlan& plan, const SweepOptions& options);

// Joins the shard folders `dirs` into out/sweep.csv + out/sweep.json. Throws SceneError if a folder
// is not a sweep, the identities or shard counts differ, a shard is missing or given twice, or a
// shard has runs not complete.
void MergeSweeps(const std::vector<std::string>& dirs, const std::string& out);

// sweep.csv as rows of cells (RFC 4180 quoting). Throws SceneError naming the file if unreadable.
std::vector<std::vector<std::string>> ReadSweepCsv(const std::string& path);

// Timing columns, excluded when comparing sweeps.
bool IsTimingColumn(const std::string& name);

}  // namespace capsim::sim
