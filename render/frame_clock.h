#pragma once
// Video frames in simulated time, independent of the physics step: frame k shows the state at
// t_k = k / fps and is displayed for [t_k, t_{k+1}), so a run of `duration` seconds has
// ceil(duration * fps) frames and a video exactly as long (to one frame). The sim loop asks after
// each step how many frames fell due; more than one (a step longer than 1/fps) repeats the state.
#include <cmath>

namespace capsim::render {

class FrameClock {
 public:
  // fps > 0 frames per simulated second; duration >= 0 s.
  FrameClock(double fps, double duration)
      : fps_(fps), total_(static_cast<long>(std::ceil(duration * fps - kSlack))) {}

  // Frames due once the simulation has reached time t (s) that were not due before; marks them
  // emitted. t_k counts as reached when t * fps >= k - 1e-9, so round-off accumulated in t = n * dt
  // does not delay a frame by a whole step.
  long FramesDue(double t) {
    long due = static_cast<long>(std::floor(t * fps_ + kSlack)) + 1;
    if (due > total_) due = total_;
    const long fresh = due > emitted_ ? due - emitted_ : 0;
    emitted_ += fresh;
    return fresh;
  }

  long emitted() const { return emitted_; }
  long total() const { return total_; }
  double frame_time(long k) const { return k / fps_; }  // t_k, s

 private:
  // in frames: ~1e-10 s at 30 fps, far below one physics step, far above double round-off in t
  static constexpr double kSlack = 1e-9;
  double fps_;
  long total_;
  long emitted_ = 0;
};

}  // namespace capsim::render
