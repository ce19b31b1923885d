#pragma once
// A parameter sweep over a scene: the Cartesian product of `--set` value lists, K trials
// each, optionally one shard of it. Pure planning, no runs: parsing, validation and the identity.
//
//   --set key=v1,v2,...          explicit values (each a YAML scalar; a value starting with '[' or
//                                '{' is one YAML list/map and is not split on commas)
//   --set key=start:stop:count   count >= 2 values linearly from start to stop inclusive
//   --set key=log:start:stop:count   count >= 2 values geometrically (start, stop > 0)
//   --set key=value              a single value (a fixed override, still part of the identity)
// Run order: the first --set varies slowest, then each later one, then the trial; run index i =
// ((c_0 * n_1 + c_1) * n_2 + ...) * K + trial. Trial k of a run uses seed = scene run.seed + k (the
// same seeds `capsim run --trials K` uses, so a sweep run equals `capsim run --seed`).
// Shard I/N holds the runs whose index % N == I.
// Identity: FNV-1a 64 of the scene file's bytes, every key and formatted value, K and the base seed;
// written to sweep.json so that shards of different sweeps cannot be merged or resumed together.
#include <cstdint>
#include <string>
#include <vector>

#include "scene/scene_error.h"

namespace capsim::sim {

struct SweepAxis {
  std::string key;                  // "tether.bending_stiffness"
  std::vector<std::string> values;  // YAML text of each value, as passed to the scene loader
};

struct SweepRun {
  int index = 0;                           // position in the full sweep
  int trial = 0;                           // 0 .. K-1
  std::uint64_t seed = 0;                  // base seed + trial
  std::vector<std::string> values;         // one per axis
  std::vector<std::string> overrides;      // "key=value" per axis, in --set order
};

struct SweepPlan {
  std::string scene_path;
  std::vector<SweepAxis> axes;
  int trials = 1;
  std::uint64_t base_seed = 0;
  int shard_index = 0, shard_count = 1;
  std::string identity;  // 16 hex digits
  std::vector<std::string> notes;  // said before any run (e.g. a swept friction no pair uses)
  int TotalRuns() const;
  SweepRun Run(int index) const;
  std::vector<int> ShardRuns() const;  // indices of this shard's runs, ascending
};

// Parses one --set (throws SceneError "--set KEY: ..." on an empty list, an empty value or a
// malformed range).
SweepAxis ParseSweepSet(const std::string& assignment);
// "I/N" with 0 <= I < N; throws SceneError "--shard: ...".
void ParseShard(const std::string& text, int* index, int* count);

// Builds and validates the plan before any run: every value of every axis is applied through the
// scene loader once (with the first value of every other axis), so an unknown key, a wrong type or
// a value out of range throws the loader's SceneError up front. Duplicate keys are rejected.
SweepPlan MakeSweepPlan(const std::string& scene_path, const std::vector<std::string>& sets,
                        int trials, const std::string& shard);

// Formats a range value with 17 significant digits trimmed ("1e-05", "0.25").
std::string FormatSweepValue(double v);

}  // namespace capsim::sim
