// End-to-end tests of `capsim run --video`, `capsim render DIR` and `capsim plot DIR` on a 1 s
// open-loop drag (scenes/drag.yaml) and a 0.3 s closed-loop sine at a small resolution: ffprobe
// reads the expected duration, frame count and resolution; the replay matches the run; the
// closed-loop frames draw the tether; plots are non-empty PNGs; bad inputs exit 2 with one line on
// stderr, nothing on stdout and no output file.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "render/frame_clock.h"
#include "render/png_writer.h"
#include "render/renderer.h"
#include "sim/closed_loop.h"
#include "scene/scene_chain.h"
#include "scene/scene_loader.h"
#include "scene/scene_trajectory.h"
#include "sim_render/render_frame_builder.h"
#include "tests/app/cli_runner.h"


namespace capsim {
namespace {

namespace fs = std::filesystem;
using ::testing::ContainsRegex;
using ::testing::HasSubstr;

using cli_test::ReadAll;
using cli_test::RunCapsim;
using cli_test::RunResult;
using cli_test::SourcePath;
using cli_test::TempPath;
using cli_test::WriteFile;


bool HaveFfmpeg() { return std::system("ffmpeg -version > /dev/null 2>&1") == 0; }

// ffprobe's "width,height,nb_read_frames" and duration of the first video stream.
std::string Probe(const std::string& mp4) {
  const std::string out = TempPath("probe.txt");
  const std::string cmd = "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
                          "stream=width,height,nb_read_frames -show_entries format=duration -of "
                          "csv=p=0 '" + mp4 + "' > '" + out + "' 2>&1";
  std::system(cmd.c_str());
  return ReadAll(out);
}

const std::vector<std::string> kShort = {"--set", "run.duration=1", "--set", "tether.links=10"};

std::vector<std::string> Args(std::vector<std::string> head) {
  head.insert(head.end(), kShort.begin(), kShort.end());
  return head;
}

TEST(RenderCliTest, RunWithVideoThenRenderAndPlot) {
  if (!HaveFfmpeg()) GTEST_SKIP() << "ffmpeg not installed";
  const std::string dir = TempPath("run");
  fs::remove_all(dir);
  const std::string video = dir + "/run.mp4";
  const RunResult run = RunCapsim(Args({"run", SourcePath("scenes/drag.yaml"), "--out", dir,
                                        "--video", video, "--set", "render.width=160", "--set",
                                        "render.height=120", "--set", "render.fps=20"}));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  // 1 s at 20 fps: ceil(1 * 20) = 20 frames, 1.0 s (ffprobe's duration: frames / fps)
  const std::string probe = Probe(video);
  EXPECT_THAT(probe, ::testing::HasSubstr("160,120,20")) << probe;
  EXPECT_THAT(probe, ::testing::HasSubstr("1.000000")) << probe;

  const std::string again = dir + "/again.mp4";
  const RunResult render = RunCapsim({"render", dir, "--out", again, "--width", "96", "--height",
                                      "64", "--fps", "10", "--view", "follow"});
  ASSERT_EQ(render.exit_code, 0) << render.err;
  EXPECT_THAT(render.out, ::testing::HasSubstr("matches the run"));
  EXPECT_THAT(Probe(again), ::testing::HasSubstr("96,64,10"));

  const std::string frames = dir + "/frames";
  const RunResult png = RunCapsim({"render", dir, "--frames", frames, "--width", "64", "--height",
                                   "48", "--fps", "5"});
  ASSERT_EQ(png.exit_code, 0) << png.err;
  EXPECT_TRUE(fs::exists(frames + "/frame_000004.png"));
  EXPECT_FALSE(fs::exists(frames + "/frame_000005.png"));

  // through matplotlib (python/tests checks the figure's content)
  const RunResult plot = RunCapsim({"plot", dir});
  ASSERT_EQ(plot.exit_code, 0) << plot.err;
  ASSERT_TRUE(fs::exists(dir + "/figure.png"));
  EXPECT_GT(fs::file_size(dir + "/figure.png"), 1000u);
  EXPECT_EQ(ReadAll(dir + "/figure.png").substr(1, 3), "PNG");
  const RunResult pdf = RunCapsim({"plot", dir, "--out", dir + "/f.pdf", "--size", "4x3"});
  ASSERT_EQ(pdf.exit_code, 0) << pdf.err;
  EXPECT_EQ(ReadAll(dir + "/f.pdf").substr(0, 4), "%PDF");
  fs::remove_all(dir);
}

// The closed loop is rendered while it runs (--video) and replayed by `capsim render DIR` from its
// recorded seed, tether included. The replay's last PNG frame must equal, byte for byte, the frame
// this test renders itself from the same run made in-process (rendering is deterministic:
// tests/render/renderer_test.cc), and that frame must differ from the same state drawn without
// the tether in >= 20 pixels (the close-up view: the tether behind the capsule, where the barrier
// plate does not hide it, is a band ~2 px wide and ~40 px long at 320x240), so the tether is
// really on the replayed frame.
TEST(RenderCliTest, ClosedLoopVideoAndReplayDrawTheTether) {
  if (!HaveFfmpeg()) GTEST_SKIP() << "ffmpeg not installed";
  const std::string dir = TempPath("closed");
  fs::remove_all(dir);
  // no expect bounds: 0.3 s ends inside the start-up transient (no metric samples)
  const std::vector<std::string> sets = {"run.duration=0.3", "tether.links=10", "expect={}",
                                         "render.width=320", "render.height=240", "render.fps=10",
                                         "render.view=follow"};
  std::vector<std::string> args = {"run", SourcePath("scenes/sine.yaml"), "--out", dir,
                                   "--trials", "1", "--video", dir + "/run.mp4"};
  for (const std::string& s : sets) args.insert(args.end(), {"--set", s});
  const RunResult run = RunCapsim(args);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.out, HasSubstr("video: 3 frames"));
  EXPECT_THAT(Probe(dir + "/run.mp4"), HasSubstr("320,240,3"));

  const std::string frames = dir + "/frames";
  const RunResult render = RunCapsim({"render", dir, "--frames", frames});
  ASSERT_EQ(render.exit_code, 0) << render.err;
  EXPECT_THAT(render.out, HasSubstr("rendered 3 frames, replay state hash"));
  EXPECT_THAT(render.out, HasSubstr("matches the run"));
  const render::Image replayed = render::ReadPng(frames + "/frame_000002.png");

  // the same run in-process: the states at the frame times, as the recorder picks them
  const sim::Scene scene = sim::LoadScene(SourcePath("scenes/sine.yaml"), sets);
  sim::ArmModel arm;
  arm.chain = sim::LoadSceneChain(scene);
  std::string why;
  const auto path = sim::MakeSceneTrajectory(scene.trajectory, &why);
  ASSERT_TRUE(path) << why;
  render::FrameClock clock(scene.render.fps, scene.run.duration);
  std::vector<sim::FrameState> states;
  sim::RunClosedLoop(scene, arm, "", {}, [&](const sim::World& world) {
    if (clock.FramesDue(world.time()) > 0) states.push_back(sim::FrameStateFromWorld(world, path.get()));
  });
  ASSERT_EQ(states.size(), 3u);
  ASSERT_EQ(static_cast<int>(states.back().X_WK.size()), 10);
  render::RenderOptions options;  // as app/video_recorder.cc sets them
  options.width = scene.render.width;
  options.height = scene.render.height;
  options.grid_z = scene.floor.pose.position.z() + 0.5 * scene.floor.size.z() + 1e-4;
  render::Renderer renderer(options);
  sim::RenderFrameBuilder with(scene), without(scene);
  render::RenderFrame frame_with, frame_without;
  for (const sim::FrameState& s : states) {
    sim::FrameState bare = s;
    bare.X_WK.clear();
    frame_with = with.Build(s);  // both builders see the same trace
    frame_without = without.Build(bare);
  }
  const render::Image a = renderer.Render(frame_with, with.MakeCamera(states.back()));
  const render::Image b = renderer.Render(frame_without, without.MakeCamera(states.back()));
  ASSERT_EQ(replayed.width(), a.width());
  EXPECT_TRUE(replayed.bytes() == a.bytes()) << "the replayed frame is not the run's frame";
  int tether_pixels = 0;
  for (int v = 0; v < a.height(); ++v)
    for (int u = 0; u < a.width(); ++u) tether_pixels += !(a.at(u, v) == b.at(u, v));
  EXPECT_GE(tether_pixels, 20);
  fs::remove_all(dir);
}

TEST(RenderCliTest, RenderingATrialFolderNotTheirParent) {
  const std::string dir = TempPath("trials");
  fs::remove_all(dir);
  // 2 trials of 0.05 s: the parent holds the pooled summary; each trial folder can be rendered
  const RunResult run = RunCapsim({"run", SourcePath("scenes/sine.yaml"), "--out", dir,
                                   "--trials", "2", "--set", "run.duration=0.05", "--set",
                                   "tether.links=10", "--set", "expect={}"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const RunResult parent = RunCapsim({"render", dir, "--frames", dir + "/f", "--width", "32",
                                      "--height", "24", "--fps", "20"});
  EXPECT_EQ(parent.exit_code, 2);
  EXPECT_THAT(parent.err, HasSubstr("trial_<k>"));
  EXPECT_FALSE(fs::exists(dir + "/f"));
  const RunResult trial = RunCapsim({"render", dir + "/trial_1", "--frames", dir + "/f", "--width",
                                     "32", "--height", "24", "--fps", "20"});
  ASSERT_EQ(trial.exit_code, 0) << trial.err;
  EXPECT_THAT(trial.out, HasSubstr("matches the run"));  // the trial's own seed was replayed
  // ... which matters: the two trials' noise makes them end in different states
  auto hash = [&](int k) {
    return nlohmann::json::parse(ReadAll(dir + "/trial_" + std::to_string(k) + "/summary.json"))
        .at("state_hash")
        .get<std::string>();
  };
  EXPECT_NE(hash(0), hash(1));
  fs::remove_all(dir);
}

TEST(RenderCliTest, BadInputsExit2BeforeTheRunWithNoFiles) {
  const std::string dir = TempPath("bad");
  fs::remove_all(dir);
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {Args({"run", SourcePath("scenes/drag.yaml"), "--out", dir, "--video", dir + "/v.mp4",
             "--set", "render.width=0"}), "render.width"},
      {Args({"run", SourcePath("scenes/drag.yaml"), "--out", dir, "--video", dir + "/v.mp4",
             "--set", "render.height=100000"}), "render.height"},
      {Args({"run", SourcePath("scenes/drag.yaml"), "--out", dir, "--video",
             "/nonexistent_dir_capsim/x/v.mp4"}), "v.mp4"},
      {{"render", dir + "/missing", "--out", dir + "/v.mp4"}, "run_source.json"},
      {Args({"run", SourcePath("scenes/drag.yaml"), "--out", dir, "--video", SourcePath("scenes")}),
       "got a folder"},
      {{"plot", dir + "/missing"}, "log.csv"},
      {{"plot", SourcePath("scenes"), "--out", dir + "/f.jpg"}, "f.jpg"},
  };
  for (const Case& c : cases) {
    const RunResult r = RunCapsim(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.message << ": " << r.err;
    EXPECT_EQ(r.out, "") << c.message;
    EXPECT_THAT(r.err, ::testing::HasSubstr(c.message));
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(dir)) << c.message;
  }
}

TEST(RenderCliTest, MissingFfmpegExits2) {
  const std::string dir = TempPath("noffmpeg");
  fs::remove_all(dir);
  // PATH without ffmpeg: the video writer cannot find it
  const char* old = std::getenv("PATH");
  const std::string saved = old ? old : "";
  setenv("PATH", "/nonexistent", 1);
  const RunResult r = RunCapsim(Args({"run", SourcePath("scenes/drag.yaml"), "--out", dir,
                                      "--video", dir + "/v.mp4"}));
  setenv("PATH", saved.c_str(), 1);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, ::testing::HasSubstr("ffmpeg"));
  EXPECT_FALSE(fs::exists(dir));
}

}  // namespace
}  // namespace capsim
