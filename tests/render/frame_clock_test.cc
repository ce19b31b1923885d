#include "render/frame_clock.h"

#include <gtest/gtest.h>

namespace capsim::render {
namespace {

// A 60 s run at 30 fps stepped at 1 ms gives 1800 frames, frame k emitted at the first step whose
// time reaches k / 30 s: the video lasts 60 s whatever the step.
TEST(FrameClock, SixtySecondsAtThirtyFpsIsSixtySecondsOfVideo) {
  FrameClock clock(30.0, 60.0);
  EXPECT_EQ(clock.total(), 1800);
  const double dt = 1e-3;
  long frames = clock.FramesDue(0.0);  // the initial state is frame 0
  EXPECT_EQ(frames, 1);
  for (long step = 1; step <= 60000; ++step) {
    const double t = step * dt;
    const long before = clock.emitted();
    frames += clock.FramesDue(t);
    if (clock.emitted() > before) {
      // the newest frame's time is within one step before t
      const double t_k = clock.frame_time(clock.emitted() - 1);
      EXPECT_LE(t_k, t + 1e-12);
      EXPECT_GT(t_k, t - dt - 1e-12);
    }
  }
  EXPECT_EQ(frames, 1800);
  EXPECT_EQ(clock.FramesDue(1e6), 0);  // never more than the run's frames
}

// A physics step longer than a frame period repeats the state for each frame that fell due.
TEST(FrameClock, LongStepsRepeatFrames) {
  FrameClock clock(30.0, 1.0);
  EXPECT_EQ(clock.FramesDue(0.0), 1);
  EXPECT_EQ(clock.FramesDue(0.1), 3);  // frames at 1/30, 2/30, 3/30 s
  EXPECT_EQ(clock.FramesDue(0.1), 0);
  EXPECT_EQ(clock.FramesDue(0.999), 26);  // up to frame 29 at 0.9667 s
  EXPECT_EQ(clock.emitted(), 30);
}

// t = n dt accumulates round-off; a frame exactly at a step time must not slip a step.
TEST(FrameClock, RoundOffDoesNotDelayFrames) {
  FrameClock clock(100.0, 1.0);
  double t = 0.0;
  clock.FramesDue(t);
  for (int step = 1; step <= 100; ++step) {
    t += 0.01;  // 0.01 is inexact in binary: t drifts below step / 100
    EXPECT_EQ(clock.FramesDue(t), step < 100 ? 1 : 0) << step;
  }
}

TEST(FrameClock, FractionalDurationsRoundUp) {
  EXPECT_EQ(FrameClock(30.0, 0.5).total(), 15);
  EXPECT_EQ(FrameClock(30.0, 0.51).total(), 16);
  EXPECT_EQ(FrameClock(24.0, 0.0).total(), 0);
}

}  // namespace
}  // namespace capsim::render
