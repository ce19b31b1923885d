#include "render/video_writer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <sstream>

#include "render/render_error.h"
#include "render/subprocess.h"
#include "test_util.h"

namespace capsim::render {
namespace {

using ::testing::HasSubstr;
using ::testing::MatchesRegex;

// Frame k: a white square moving one step per frame over a dark background.
Image MovingSquare(int w, int h, int k) {
  Image image(w, h, {20, 30, 40});
  for (int y = 10; y < 30; ++y) {
    for (int x = 0; x < 20; ++x) image.SetClipped((3 * k + x) % w, y, {255, 255, 255});
  }
  return image;
}

// key=value lines of ffprobe's default writer, stream and format sections merged.
std::map<std::string, std::string> Probe(const std::string& path) {
  std::string out;
  std::string err;
  const int code = RunProcess(
      {"ffprobe", "-v", "error", "-select_streams", "v:0", "-count_frames", "-show_entries",
       "stream=codec_name,pix_fmt,width,height,nb_read_frames,r_frame_rate:"
       "format=duration",
       "-of", "default=noprint_wrappers=1", path},
      &out, &err);
  EXPECT_EQ(code, 0) << err;
  std::map<std::string, std::string> values;
  std::istringstream lines(out);
  for (std::string line; std::getline(lines, line);) {
    const auto eq = line.find('=');
    if (eq != std::string::npos) values[line.substr(0, eq)] = line.substr(eq + 1);
  }
  return values;
}

void SkipWithoutFfmpeg() {
  if (FindExecutable("ffmpeg").empty() || FindExecutable("ffprobe").empty()) {
    GTEST_SKIP() << "ffmpeg/ffprobe not installed (scripts/setup installs them)";
  }
}

VideoOptions Small(double fps) {
  VideoOptions options;
  options.width = 160;
  options.height = 120;
  options.fps = fps;
  return options;
}

// N frames at F fps: ffprobe sees an H.264 yuv420p stream of N frames at the resolution, lasting
// N / F seconds. MP4 stores time in 1/(F * k) ticks, so the duration is exact to ~1 ms.
TEST(VideoWriter, FfprobeReportsDurationFramesAndResolution) {
  SkipWithoutFfmpeg();
  const std::string dir = testing::MakeTempDir("video");
  for (const auto& [frames, fps] : {std::pair<int, double>{45, 30.0}, {36, 24.0}, {25, 12.5}}) {
    const std::string path = dir + "/run_" + std::to_string(frames) + ".mp4";
    VideoWriter writer(path, Small(fps));
    for (int k = 0; k < frames; ++k) writer.AddFrame(MovingSquare(160, 120, k));
    EXPECT_FALSE(testing::FileExists(path));  // only the .tmp until Finish
    writer.Finish();
    EXPECT_EQ(writer.frame_count(), frames);
    EXPECT_FALSE(testing::FileExists(path + ".tmp"));
    auto probe = Probe(path);
    EXPECT_EQ(probe["codec_name"], "h264");
    EXPECT_EQ(probe["pix_fmt"], "yuv420p");
    EXPECT_EQ(probe["width"], "160");
    EXPECT_EQ(probe["height"], "120");
    EXPECT_EQ(probe["nb_read_frames"], std::to_string(frames));
    EXPECT_NEAR(std::stod(probe["duration"]), frames / fps, 2e-3) << path;
  }
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// The same frames encode to the same file, byte for byte, so runs can be compared by hash.
TEST(VideoWriter, SameFramesGiveSameFile) {
  SkipWithoutFfmpeg();
  const std::string dir = testing::MakeTempDir("video_same");
  for (const char* name : {"/a.mp4", "/b.mp4"}) {
    VideoWriter writer(dir + name, Small(30));
    for (int k = 0; k < 40; ++k) writer.AddFrame(MovingSquare(160, 120, k));
    writer.Finish();
  }
  const std::string a = ReadFile(dir + "/a.mp4");
  EXPECT_GT(a.size(), 1000u);
  EXPECT_TRUE(a == ReadFile(dir + "/b.mp4"));
}

TEST(VideoWriter, MissingFfmpegFailsBeforeStarting) {
  VideoOptions options = Small(30);
  options.ffmpeg = "capsim-no-such-ffmpeg";
  const std::string dir = testing::MakeTempDir("video_noffmpeg");
  EXPECT_THAT([&] { VideoWriter w(dir + "/run.mp4", options); },
              ::testing::ThrowsMessage<RenderError>(MatchesRegex(
                  "video: capsim-no-such-ffmpeg: program not found; install ffmpeg .*")));
  // the same through an empty $PATH with the default program name
  const std::string saved_path = std::getenv("PATH") != nullptr ? std::getenv("PATH") : "";
  setenv("PATH", dir.c_str(), 1);
  EXPECT_THAT([&] { ValidateVideoOptions(dir + "/run.mp4", Small(30)); },
              ::testing::ThrowsMessage<RenderError>(HasSubstr("video: ffmpeg: program not found")));
  setenv("PATH", saved_path.c_str(), 1);
  EXPECT_FALSE(testing::FileExists(dir + "/run.mp4"));
  EXPECT_FALSE(testing::FileExists(dir + "/run.mp4.tmp"));
}

TEST(VideoWriter, RejectsBadOptionsNamingThePath) {
  SkipWithoutFfmpeg();
  const std::string dir = testing::MakeTempDir("video_bad");
  const std::string path = dir + "/run.mp4";
  auto error_of = [](const std::string& p, const VideoOptions& o) -> std::string {
    try {
      ValidateVideoOptions(p, o);
    } catch (const RenderError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(error_of(path, Small(30)), "");
  EXPECT_THAT(
      error_of("/nonexistent/dir/run.mp4", Small(30)),
      MatchesRegex(
          "video /nonexistent/dir/run.mp4: cannot create the file: No such file or directory"));
  VideoOptions o = Small(30);
  o.width = 161;
  EXPECT_THAT(error_of(path, o), HasSubstr("expected an even width and height"));
  o = Small(30);
  o.height = 0;
  EXPECT_THAT(error_of(path, o), HasSubstr("expected a resolution between 1x1 and 8192x8192"));
  o = Small(30);
  o.width = 20000;
  EXPECT_THAT(error_of(path, o), HasSubstr("got 20000x120"));
  EXPECT_THAT(error_of(path, Small(0.0)), HasSubstr("fps: expected a frame rate in (0, 240]"));
  EXPECT_THAT(error_of(path, Small(std::nan(""))), HasSubstr("fps"));
  o = Small(30);
  o.crf = 60;
  EXPECT_THAT(error_of(path, o), HasSubstr("crf"));
  o = Small(30);
  o.preset = "warp";
  EXPECT_THAT(error_of(path, o), HasSubstr("preset: expected an x264 preset"));
  EXPECT_FALSE(testing::FileExists(path));
}

TEST(VideoWriter, WrongFrameSizeFailsAndLeavesNoFile) {
  SkipWithoutFfmpeg();
  const std::string dir = testing::MakeTempDir("video_size");
  const std::string path = dir + "/run.mp4";
  VideoWriter writer(path, Small(30));
  writer.AddFrame(MovingSquare(160, 120, 0));
  EXPECT_THAT(
      [&] { writer.AddFrame(MovingSquare(80, 60, 1)); },
      ::testing::ThrowsMessage<RenderError>(HasSubstr("expected frames of 160x120, got 80x60")));
  EXPECT_FALSE(testing::FileExists(path));
  EXPECT_FALSE(testing::FileExists(path + ".tmp"));
}

TEST(VideoWriter, AbandonedVideoLeavesNoFile) {
  SkipWithoutFfmpeg();
  const std::string dir = testing::MakeTempDir("video_abandon");
  const std::string path = dir + "/run.mp4";
  {
    VideoWriter writer(path, Small(30));
    for (int k = 0; k < 5; ++k) writer.AddFrame(MovingSquare(160, 120, k));
  }  // a run that failed midway: no Finish
  EXPECT_FALSE(testing::FileExists(path));
  EXPECT_FALSE(testing::FileExists(path + ".tmp"));
}

// An encoder that dies (here `false`, which exits 1 without reading) is reported, not hung on.
TEST(VideoWriter, FailingEncoderIsReported) {
  const std::string dir = testing::MakeTempDir("video_fail");
  VideoOptions options = Small(30);
  options.ffmpeg = "false";
  const std::string path = dir + "/run.mp4";
  auto write_all = [&] {
    VideoWriter writer(path, options);
    for (int k = 0; k < 200; ++k) writer.AddFrame(MovingSquare(160, 120, k));
    writer.Finish();
  };
  EXPECT_THAT(write_all, ::testing::ThrowsMessage<RenderError>(MatchesRegex(
                             "video .*run.mp4: ffmpeg (stopped|failed) \\(exit code 1\\).*")));
  EXPECT_FALSE(testing::FileExists(path));
  EXPECT_FALSE(testing::FileExists(path + ".tmp"));
}

}  // namespace
}  // namespace capsim::render
