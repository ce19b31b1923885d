// End-to-end tests of `capsim run --video`, `capsim render DIR` and `capsim plot DIR` on a 1 s
// open-loop drag (scenes/drag.yaml) at a small resolution: ffprobe reads the expected duration,
// frame count and resolution; the replay matches the run; plots are non-empty PNGs; bad inputs exit
// 2 with one line on stderr, nothing on stdout and no output file.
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

  const RunResult plot = RunCapsim({"plot", dir});
  ASSERT_EQ(plot.exit_code, 0) << plot.err;
  ASSERT_TRUE(fs::exists(dir + "/path.png"));
  EXPECT_GT(fs::file_size(dir + "/path.png"), 1000u);
  EXPECT_EQ(ReadAll(dir + "/path.png").substr(1, 3), "PNG");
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
      {{"plot", dir + "/missing"}, "log.csv"},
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
