#include "render/video_writer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <sstream>
#include <vector>

#include "render/png_writer.h"
#include "render/render_error.h"

namespace capsim::render {
namespace {

// ffmpeg's stderr is one line per problem; keep the last non-empty one for our one-line error.
std::string LastLine(const std::string& text) {
  std::size_t end = text.find_last_not_of("\r\n ");
  if (end == std::string::npos) return "no message";
  const std::size_t begin = text.find_last_of('\n', end);
  return text.substr(begin == std::string::npos ? 0 : begin + 1,
                     end + 1 - (begin == std::string::npos ? 0 : begin + 1));
}

}  // namespace

void ValidateVideoOptions(const std::string& path, const VideoOptions& o) {
  const std::string what = "video " + path;
  ValidateResolution(o.width, o.height, what);
  if (o.width % 2 != 0 || o.height % 2 != 0) {
    throw RenderError(what + ": expected an even width and height for H.264 yuv420p, got " +
                      std::to_string(o.width) + "x" + std::to_string(o.height));
  }
  if (!(std::isfinite(o.fps) && o.fps > 0.0 && o.fps <= 240.0)) {
    std::ostringstream s;
    s << what << ": fps: expected a frame rate in (0, 240] frames per simulated second, got "
      << o.fps;
    throw RenderError(s.str());
  }
  if (o.crf < 0 || o.crf > 51) {
    throw RenderError(what + ": crf: expected 0 .. 51, got " + std::to_string(o.crf));
  }
  static const char* const kPresets[] = {"ultrafast", "superfast", "veryfast", "faster",  "fast",
                                         "medium",    "slow",      "slower",   "veryslow"};
  if (std::find(std::begin(kPresets), std::end(kPresets), o.preset) == std::end(kPresets)) {
    throw RenderError(what + ": preset: expected an x264 preset (ultrafast .. veryslow), got '" +
                      o.preset + "'");
  }
  if (FindExecutable(o.ffmpeg).empty()) {
    throw RenderError("video: " + o.ffmpeg +
                      ": program not found; install ffmpeg (scripts/setup) to write MP4 videos");
  }
  CheckWritablePath(path, "video");
}

VideoWriter::VideoWriter(const std::string& path, const VideoOptions& options)
    : path_(path), tmp_path_(path + ".tmp"), options_(options) {
  ValidateVideoOptions(path, options);
  char fps[32];
  std::snprintf(fps, sizeof fps, "%.17g", options.fps);
  const std::string size = std::to_string(options.width) + "x" + std::to_string(options.height);
  // -f mp4: the .tmp suffix hides the container from ffmpeg's guess. One x264 thread: ffmpeg runs
  // beside the simulation, which with the renderer keeps the other core busy (on this 2-core
  // machine more encoder threads only contend). -fflags +bitexact keeps ffmpeg's version string
  // out of the file, so the same frames give the same bytes.
  const std::vector<std::string> argv = {options.ffmpeg,
                                         "-hide_banner",
                                         "-nostats",
                                         "-loglevel",
                                         "error",
                                         "-y",
                                         "-f",
                                         "rawvideo",
                                         "-pix_fmt",
                                         "rgb24",
                                         "-video_size",
                                         size,
                                         "-framerate",
                                         fps,
                                         "-i",
                                         "pipe:0",
                                         "-an",
                                         "-c:v",
                                         "libx264",
                                         "-preset",
                                         options.preset,
                                         "-crf",
                                         std::to_string(options.crf),
                                         "-threads",
                                         "1",
                                         "-pix_fmt",
                                         "yuv420p",
                                         "-fflags",
                                         "+bitexact",
                                         "-movflags",
                                         "+faststart",
                                         "-f",
                                         "mp4",
                                         tmp_path_};
  ffmpeg_ = std::make_unique<Subprocess>(argv, true);
}

VideoWriter::~VideoWriter() {
  if (!finished_) {
    ffmpeg_.reset();  // kills and reaps ffmpeg
    std::remove(tmp_path_.c_str());
  }
}

void VideoWriter::Fail(const std::string& why) {
  finished_ = true;
  ffmpeg_.reset();
  std::remove(tmp_path_.c_str());
  throw RenderError("video " + path_ + ": " + why);
}

void VideoWriter::AddFrame(const Image& frame) {
  if (finished_) throw RenderError("video " + path_ + ": AddFrame after Finish");
  if (frame.width() != options_.width || frame.height() != options_.height) {
    Fail("expected frames of " + std::to_string(options_.width) + "x" +
         std::to_string(options_.height) + ", got " + std::to_string(frame.width()) + "x" +
         std::to_string(frame.height()));
  }
  if (!ffmpeg_->Write(frame.bytes().data(), frame.bytes().size())) {
    const int code = ffmpeg_->Wait();
    Fail("ffmpeg stopped (exit code " + std::to_string(code) + "): " + LastLine(ffmpeg_->err()));
  }
  ++frame_count_;
}

void VideoWriter::Finish() {
  if (finished_) return;
  if (frame_count_ == 0) Fail("no frames were added");
  const int code = ffmpeg_->Wait();
  if (code != 0) {
    Fail("ffmpeg failed (exit code " + std::to_string(code) + "): " + LastLine(ffmpeg_->err()));
  }
  if (std::rename(tmp_path_.c_str(), path_.c_str()) != 0) Fail("cannot rename the finished file");
  finished_ = true;
}

}  // namespace capsim::render
