// Sweep execution, resumption and merging (see sweep_runner.h).
#include "sweep/sweep_runner.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>

#include "common/input_error.h"
#include "common/last_line.h"
#include "sim/closed_loop.h"
#include "scene/scene_loader.h"

namespace capsim::sim {
namespace {

namespace fs = std::filesystem;
using Row = std::map<std::string, std::string>;

std::string ReadText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void WriteAtomic(const fs::path& file, const std::string& text) {
  const fs::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.close();
    if (!out) throw InputError(tmp.string() + ": cannot write");
  }
  fs::rename(tmp, file);
}

std::string CsvCell(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

void Flatten(const nlohmann::json& j, const std::string& prefix, Row* row) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      Flatten(it.value(), prefix.empty() ? it.key() : prefix + "." + it.key(), row);
    }
  } else if (j.is_string()) {
    (*row)[prefix] = j.get<std::string>();
  } else {
    (*row)[prefix] = j.dump();  // numbers round-trip exactly; arrays as compact JSON
  }
}

std::vector<std::string> FixedColumns(const std::vector<std::string>& keys) {
  std::vector<std::string> c = {"index", "trial", "seed"};
  c.insert(c.end(), keys.begin(), keys.end());
  c.push_back("status");
  c.push_back("message");
  return c;
}

// The fixed columns, then every other key of any row, sorted.
std::string CsvText(const std::vector<std::string>& fixed, const std::vector<Row>& rows) {
  std::set<std::string> rest;
  const std::set<std::string> fixed_set(fixed.begin(), fixed.end());
  for (const Row& r : rows)
    for (const auto& [k, v] : r)
      if (!fixed_set.count(k)) rest.insert(k);
  std::vector<std::string> cols = fixed;
  cols.insert(cols.end(), rest.begin(), rest.end());
  std::string out;
  for (size_t i = 0; i < cols.size(); ++i) out += (i ? "," : "") + CsvCell(cols[i]);
  out += "\n";
  for (const Row& r : rows) {
    for (size_t i = 0; i < cols.size(); ++i) {
      const auto it = r.find(cols[i]);
      out += (i ? "," : "") + CsvCell(it == r.end() ? "" : it->second);
    }
    out += "\n";
  }
  return out;
}

Row BaseRow(const SweepPlan& plan, const SweepRun& run) {
  Row r;
  r["index"] = std::to_string(run.index);
  r["trial"] = std::to_string(run.trial);
  r["seed"] = std::to_string(run.seed);
  for (size_t a = 0; a < plan.axes.size(); ++a) r[plan.axes[a].key] = run.values[a];
  r["status"] = "pending";
  r["message"] = "";
  return r;
}

// The `expect:` bounds a run's summary fails, as `capsim run` checks them (closed loop only; the
// scene with the run's overrides, validated when the plan was made).
std::vector<std::string> FailedBounds(const SweepPlan& plan, const SweepRun& run,
                                      const nlohmann::json& summary) {
  const Scene scene = LoadScene(plan.scene_path, run.overrides);
  if (scene.trajectory.type == TrajectorySpec::Type::kNone) return {};
  return CheckExpect(scene, summary);
}

// The row of a complete run (summary.json present); false if it is not complete.
bool CompleteRow(const SweepPlan& plan, const SweepRun& run, const fs::path& dir, Row* row) {
  const fs::path summary = dir / "summary.json";
  if (!fs::exists(summary)) return false;
  nlohmann::json j = nlohmann::json::parse(ReadText(summary), nullptr, false);
  if (j.is_discarded() || !j.is_object()) return false;
  const bool ok = j.value("ok", false);
  (*row)["status"] = ok ? "ok" : "failed";
  (*row)["message"] = ok ? "" : j.value("status", std::string("not ok"));
  if (ok) {
    const std::vector<std::string> failed = FailedBounds(plan, run, j);
    if (!failed.empty()) {
      std::string message;
      for (const std::string& f : failed) message += (message.empty() ? "" : "; ") + f;
      (*row)["status"] = "expect-failed";
      (*row)["message"] = message;
    }
  }
  j.erase("status");
  j.erase("seed");  // the row's own seed column
  Flatten(j, "", row);
  return true;
}

// Runs one child; returns its wait status (or -1 if fork failed).
int RunChild(const std::string& exe, const std::vector<std::string>& args, const fs::path& dir) {
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(exe.c_str()));
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const int out = ::open((dir / "capsim.out").c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  const int err = ::open((dir / "capsim.err").c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (out < 0 || err < 0) throw InputError(dir.string() + ": cannot create the run's files");
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid == 0) {  // only async-signal-safe calls until exec
    prctl(PR_SET_PDEATHSIG, SIGKILL);  // a killed sweep leaves no run behind
    if (getppid() != parent) _exit(127);
    dup2(out, 1);
    dup2(err, 2);
    execv(exe.c_str(), argv.data());
    _exit(127);
  }
  ::close(out);
  ::close(err);
  if (pid < 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return status;
}

std::string Clock(double s) {
  const long t = static_cast<long>(s + 0.5);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, t / 60 % 60, t % 60);
  return buf;
}

nlohmann::json PlanJson(const SweepPlan& plan) {
  nlohmann::json j;
  j["identity"] = plan.identity;
  j["scene"] = fs::absolute(plan.scene_path).lexically_normal().string();
  j["axes"] = nlohmann::json::array();
  for (const SweepAxis& a : plan.axes) j["axes"].push_back({{"key", a.key}, {"values", a.values}});
  j["trials"] = plan.trials;
  j["base_seed"] = plan.base_seed;
  j["seed_rule"] = "seed = base_seed + trial";
  j["total_runs"] = plan.TotalRuns();
  j["shard"] = {{"index", plan.shard_index}, {"count", plan.shard_count}};
  j["shard_runs"] = plan.ShardRuns().size();
  std::vector<std::string> keys;
  for (const SweepAxis& a : plan.axes) keys.push_back(a.key);
  j["fixed_columns"] = FixedColumns(keys);
  j["timing_columns"] = {"wall_time_s", "real_time_factor"};
  return j;
}

nlohmann::json ReadSweepJson(const fs::path& dir) {
  const fs::path p = dir / "sweep.json";
  if (!fs::exists(p)) throw SceneError(dir.string() + ": not a sweep folder (no sweep.json)");
  nlohmann::json j = nlohmann::json::parse(ReadText(p), nullptr, false);
  if (j.is_discarded() || !j.contains("identity") || !j.contains("shard")) {
    throw SceneError(p.string() + ": not a sweep description");
  }
  return j;
}

}  // namespace

void SweepCounts::Add(const std::string& status) {
  if (status == "ok") ++ok;
  else if (status == "failed") ++failed;
  else if (status == "expect-failed") ++expect_failed;
  else ++error;
}

bool IsTimingColumn(const std::string& name) {
  return name == "wall_time_s" || name == "real_time_factor";
}

std::vector<std::vector<std::string>> ReadSweepCsv(const std::string& path) {
  if (!fs::exists(path)) throw SceneError(path + ": no such file");
  const std::string text = ReadText(path);
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> row;
  std::string cell;
  bool quoted = false, any = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') cell += '"', ++i;
      else if (c == '"') quoted = false;
      else cell += c;
    } else if (c == '"') {
      quoted = true, any = true;
    } else if (c == ',') {
      row.push_back(cell), cell.clear(), any = true;
    } else if (c == '\n') {
      row.push_back(cell), cell.clear();
      rows.push_back(row), row.clear(), any = false;
    } else {
      cell += c, any = true;
    }
  }
  if (any) row.push_back(cell), rows.push_back(row);
  return rows;
}

SweepCounts RunSweep(const SweepPlan& plan, const SweepOptions& options) {
  const fs::path dir(options.out_dir);
  const nlohmann::json desc = PlanJson(plan);
  if (fs::exists(dir / "sweep.json")) {
    const nlohmann::json old = ReadSweepJson(dir);
    if (old["identity"] != desc["identity"] || old["shard"] != desc["shard"]) {
      throw SceneError(options.out_dir + ": holds a different sweep or shard (identity " +
                       old["identity"].get<std::string>() + " shard " +
                       old["shard"]["index"].dump() + "/" + old["shard"]["count"].dump() +
                       "); use another --out");
    }
  }
  fs::create_directories(dir / "runs");
  const int lock = ::open((dir / ".sweep.lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock < 0 || flock(lock, LOCK_EX | LOCK_NB) != 0) {
    throw SceneError(options.out_dir + ": another sweep is running in this folder");
  }
  WriteAtomic(dir / "sweep.json", desc.dump(2) + "\n");

  std::vector<std::string> keys;
  for (const SweepAxis& a : plan.axes) keys.push_back(a.key);
  const std::vector<std::string> fixed = FixedColumns(keys);
  const std::vector<int> mine = plan.ShardRuns();
  std::vector<Row> rows(mine.size());
  std::vector<size_t> todo;
  SweepCounts counts;
  counts.total = static_cast<int>(mine.size());
  for (size_t k = 0; k < mine.size(); ++k) {
    const SweepRun run = plan.Run(mine[k]);
    rows[k] = BaseRow(plan, run);
    const fs::path rd = dir / "runs" / std::to_string(run.index);
    if (CompleteRow(plan, run, rd, &rows[k])) {
      ++counts.skipped;
      counts.Add(rows[k]["status"]);
    } else {
      fs::remove_all(rd);  // a half-done run from an interrupted start
      todo.push_back(k);
    }
  }
  WriteAtomic(dir / "sweep.csv", CsvText(fixed, rows));

  std::mutex mu;
  std::atomic<size_t> next{0};
  const bool tty = isatty(fileno(stderr)) != 0;
  const auto t0 = std::chrono::steady_clock::now();
  int done_now = 0;
  auto report = [&](const Row& r) {  // under mu
    ++done_now;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const size_t left = todo.size() - done_now;
    const double eta = elapsed / done_now * left;
    const int done = counts.ok + counts.NotOk();
    if (tty) {
      const int width = 30, filled = counts.total ? width * done / counts.total : width;
      std::fprintf(stderr, "\r[%s%s] %d/%d runs, %d failed, %s left ", std::string(filled, '#').c_str(),
                   std::string(width - filled, ' ').c_str(), done, counts.total,
                   counts.NotOk(), Clock(eta).c_str());
      if (left == 0) std::fprintf(stderr, "\n");
    } else {
      std::fprintf(stderr, "sweep: run %s %s; %d/%d done, %d failed, %s left\n", r.at("index").c_str(),
                   r.at("status").c_str(), done, counts.total, counts.NotOk(), Clock(eta).c_str());
    }
    std::fflush(stderr);
  };
  std::exception_ptr failure;
  auto worker = [&] {
    for (;;) {
      const size_t t = next++;
      if (t >= todo.size()) return;
      const size_t k = todo[t];
      const SweepRun run = plan.Run(mine[k]);
      const fs::path rd = dir / "runs" / std::to_string(run.index);
      Row row = BaseRow(plan, run);
      try {
        fs::create_directories(rd);
        std::vector<std::string> args = {"run", plan.scene_path, "--out", rd.string(), "--seed",
                                         std::to_string(run.seed), "--trials", "1"};
        for (const std::string& o : run.overrides) args.insert(args.end(), {"--set", o});
        const int status = RunChild(options.exe, args, rd);
        if (!CompleteRow(plan, run, rd, &row)) {
          row["status"] = "error";
          std::string msg = LastLine(ReadText(rd / "capsim.err"));
          if (status < 0) msg = "cannot start " + options.exe;
          else if (WIFSIGNALED(status)) msg = "killed by signal " + std::to_string(WTERMSIG(status)) + (msg.empty() ? "" : ": " + msg);
          else if (msg.empty()) msg = "exit code " + std::to_string(WEXITSTATUS(status)) + " without a summary";
          row["message"] = msg;
        }
      } catch (...) {
        std::lock_guard<std::mutex> g(mu);
        if (!failure) failure = std::current_exception();
        next = todo.size();
        return;
      }
      std::lock_guard<std::mutex> g(mu);
      rows[k] = row;
      counts.Add(row["status"]);
      try {
        WriteAtomic(dir / "sweep.csv", CsvText(fixed, rows));
      } catch (...) {
        if (!failure) failure = std::current_exception();
        next = todo.size();
        return;
      }
      report(row);
    }
  };
  const int jobs = std::max(1, std::min<int>(options.jobs, static_cast<int>(todo.size())));
  std::vector<std::thread> threads;
  for (int j = 0; j < jobs; ++j) threads.emplace_back(worker);
  for (std::thread& t : threads) t.join();
  ::close(lock);
  if (failure) std::rethrow_exception(failure);
  return counts;
}

void MergeSweeps(const std::vector<std::string>& dirs, const std::string& out) {
  if (dirs.empty()) throw SceneError("sweep merge: expected at least one shard folder");
  nlohmann::json first;
  std::map<int, std::string> shards;
  std::vector<Row> rows;
  for (const std::string& d : dirs) {
    const nlohmann::json j = ReadSweepJson(d);
    if (first.is_null()) first = j;
    if (j["identity"] != first["identity"]) {
      throw SceneError(d + ": a different sweep (identity " + j["identity"].get<std::string>() +
                       ", expected " + first["identity"].get<std::string>() + ")");
    }
    if (j["shard"]["count"] != first["shard"]["count"]) {
      throw SceneError(d + ": split into " + j["shard"]["count"].dump() + " shards, expected " +
                       first["shard"]["count"].dump());
    }
    const int index = j["shard"]["index"].get<int>();
    if (!shards.emplace(index, d).second) {
      throw SceneError(d + ": shard " + std::to_string(index) + " given twice (also " + shards[index] + ")");
    }
    const auto csv = ReadSweepCsv((fs::path(d) / "sweep.csv").string());
    if (csv.empty()) throw SceneError(d + "/sweep.csv: empty");
    const size_t expected = j["shard_runs"].get<size_t>();
    if (csv.size() - 1 != expected) {
      throw SceneError(d + "/sweep.csv: " + std::to_string(csv.size() - 1) + " rows, expected " +
                       std::to_string(expected));
    }
    for (size_t r = 1; r < csv.size(); ++r) {
      if (csv[r].size() != csv[0].size()) throw SceneError(d + "/sweep.csv: row " + std::to_string(r) + " has the wrong number of cells");
      Row row;
      for (size_t c = 0; c < csv[0].size(); ++c)
        if (!csv[r][c].empty()) row[csv[0][c]] = csv[r][c];
      if (row["status"] == "pending") {
        throw SceneError(d + ": run " + row["index"] + " is not complete (resume that shard first)");
      }
      if (!row.count("message")) row["message"] = "";
      rows.push_back(row);
    }
  }
  const int count = first["shard"]["count"].get<int>();
  for (int i = 0; i < count; ++i) {
    if (!shards.count(i)) {
      throw SceneError("sweep merge: shard " + std::to_string(i) + "/" + std::to_string(count) + " is missing");
    }
  }
  std::sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) {
    return std::stoll(a.at("index")) < std::stoll(b.at("index"));
  });
  if (static_cast<long long>(rows.size()) != first["total_runs"].get<long long>()) {
    throw SceneError("sweep merge: " + std::to_string(rows.size()) + " runs, expected " + first["total_runs"].dump());
  }
  nlohmann::json j = first;
  j["shard"] = {{"index", 0}, {"count", 1}};
  j["shard_runs"] = rows.size();
  j["merged_from"] = dirs;
  fs::create_directories(out);
  WriteAtomic(fs::path(out) / "sweep.csv", CsvText(first["fixed_columns"].get<std::vector<std::string>>(), rows));
  WriteAtomic(fs::path(out) / "sweep.json", j.dump(2) + "\n");
}

}  // namespace capsim::sim
