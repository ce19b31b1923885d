#pragma once
// MP4 (H.264, yuv420p, so every player opens it) by piping raw RGB frames into `ffmpeg`, started
// from an argument vector (render/subprocess.h), never through a shell. The frame rate is in sim
// time: the caller adds one frame per 1/fps simulated seconds (render/frame_clock.h), so a 60 s run
// at 30 fps is a 60 s video whatever the physics step or the wall-clock speed.
// ffmpeg writes `path`.tmp, renamed to `path` by Finish(); a run that fails leaves no partial
// video.
#include <memory>
#include <string>

#include "render/image.h"
#include "render/subprocess.h"

namespace capsim::render {

struct VideoOptions {
  int width = 640;                  // pixels, even (yuv420p halves the chroma resolution)
  int height = 480;                 // pixels, even
  double fps = 30.0;                // frames per simulated second, in (0, 240]
  int crf = 20;                     // x264 constant rate factor, 0 (lossless) .. 51; 20 looks clean
  std::string preset = "veryfast";  // x264 speed/size trade-off: ultrafast .. veryslow
  std::string ffmpeg = "ffmpeg";    // program name (searched in $PATH) or path
};

// Throws RenderError before anything starts: "video <path>: ..." for an odd or out-of-range
// resolution, a frame rate outside (0, 240], a crf outside 0..51, an unknown x264 preset, an output
// that cannot be created,
// or "video: ffmpeg: program not found ..." when ffmpeg is missing.
void ValidateVideoOptions(const std::string& path, const VideoOptions& options);

class VideoWriter {
 public:
  // ValidateVideoOptions, then starts ffmpeg.
  VideoWriter(const std::string& path, const VideoOptions& options);
  // Without Finish(): stops ffmpeg and removes the partial file.
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  // Appends one frame; it must have the video's resolution. Throws RenderError if it does not or
  // if ffmpeg has stopped (with ffmpeg's own message).
  void AddFrame(const Image& frame);
  // Closes the stream, waits for ffmpeg and renames the file into place. Throws RenderError if
  // ffmpeg failed or no frame was added.
  void Finish();

  int frame_count() const { return frame_count_; }
  const std::string& path() const { return path_; }

 private:
  [[noreturn]] void Fail(const std::string& why);

  std::string path_;
  std::string tmp_path_;
  VideoOptions options_;
  std::unique_ptr<Subprocess> ffmpeg_;
  int frame_count_ = 0;
  bool finished_ = false;
};

}  // namespace capsim::render
