// Trajectories: the sine's heading is tangent to its path and its speed is the commanded one (the
// arc-length parametrisation), rates against central differences in time, the lateral deviation
// and heading error of known offsets, the polyline's corners, validation and the CSV loader.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>

#include <Eigen/Geometry>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "controller/trajectory.h"

namespace capsim::controller {
namespace {

using ::testing::HasSubstr;
using ::testing::MatchesRegex;

// The paper's sine: amplitude 5.5 cm, wavelength 20 cm, starting near x = 0.2 m; here it runs
// toward -x from x = 0.35 m so the direction is not an axis default.
SineParams PaperSine() {
  SineParams p;
  p.start = Eigen::Vector3d(0.35, 0.02, 0.05);
  p.direction = Eigen::Vector3d(-1, 0.1, 0);
  p.amplitude = 0.055;
  p.wavelength = 0.20;
  p.along_track_length = 0.30;
  p.speed = 0.004;
  p.start_time = 2.0;
  return p;
}

std::unique_ptr<Trajectory> MakeSine(const SineParams& p) {
  std::string error;
  auto t = MakeSineTrajectory(p, &error);
  EXPECT_TRUE(t) << error;
  return t;
}

// Central difference in time, h = 1e-4 s: the path (scale 0.03 m of curvature radius) moves
// v h = 4e-7 m, truncation (v h)^2 / 6 kappa^2 ~ 1e-12 relative to v; roundoff eps |p| / h ~ 1e-12
// m/s against v = 4e-3 m/s. 1e-7 relative leaves margin for the arc-length inversion (1e-15 m).
constexpr double kTimeStep = 1e-4;
constexpr double kRateTolerance = 1e-7;

TEST(SineTrajectory, HeadingIsTangentAndSpeedIsConstant) {
  const SineParams params = PaperSine();
  auto traj = MakeSine(params);
  const double duration = traj->end_time() - traj->start_time();
  for (int k = 1; k < 200; ++k) {
    const double t = traj->start_time() + duration * k / 200.0;
    const TrajectorySample a = traj->Sample(t - kTimeStep), b = traj->Sample(t + kTimeStep);
    const TrajectorySample s = traj->Sample(t);
    const Eigen::Vector3d v_fd = (b.p_des - a.p_des) / (2 * kTimeStep);
    EXPECT_NEAR(v_fd.norm(), params.speed, kRateTolerance * params.speed) << "t " << t;
    EXPECT_LT((s.p_des_dot - v_fd).norm(), kRateTolerance * params.speed) << "t " << t;
    EXPECT_NEAR(s.p_des_dot.norm(), params.speed, 1e-15);
    EXPECT_LT((s.h_des - v_fd.normalized()).norm(), kRateTolerance) << "t " << t;
    EXPECT_NEAR(s.h_des.norm(), 1.0, 1e-15);
    const Eigen::Vector3d h_dot_fd = (b.h_des - a.h_des) / (2 * kTimeStep);
    // |h_dot| <= v kappa_max = 4e-3 * A k^2 ~ 0.01 1/s
    EXPECT_LT((s.h_des_dot - h_dot_fd).norm(), 1e-9) << "t " << t;
    EXPECT_NEAR(s.p_des.z(), params.start.z(), 1e-15);  // stays on the barrier plane
  }
}

TEST(SineTrajectory, FollowsTheSineOfItsParameters) {
  const SineParams params = PaperSine();
  auto traj = MakeSine(params);
  const Eigen::Vector3d d = params.direction.normalized();
  const Eigen::Vector3d n = Eigen::Vector3d::UnitZ().cross(d);
  for (int k = 0; k <= 100; ++k) {
    const TrajectorySample s =
        traj->Sample(traj->start_time() + (traj->end_time() - traj->start_time()) * k / 100.0);
    const Eigen::Vector3d rel = s.p_des - params.start;
    const double u = rel.dot(d);
    EXPECT_NEAR(rel.dot(n), params.amplitude * std::sin(2 * M_PI * u / params.wavelength), 1e-12);
    EXPECT_NEAR(traj->LateralDeviation(s.p_des), 0.0, 1e-12);
  }
  // the end point is at the full along-track length; holds before the start and after the end
  const TrajectorySample end = traj->Sample(traj->end_time() + 5);
  EXPECT_TRUE(end.finished);
  EXPECT_NEAR((end.p_des - params.start).dot(d), params.along_track_length, 1e-12);
  EXPECT_EQ(end.p_des_dot.norm(), 0.0);
  EXPECT_EQ(end.h_des_dot.norm(), 0.0);
  const TrajectorySample before = traj->Sample(params.start_time - 1);
  EXPECT_LT((before.p_des - params.start).norm(), 1e-15);
  EXPECT_EQ(before.p_des_dot.norm(), 0.0);
  EXPECT_FALSE(before.finished);
}

// The sine's arc length is an elliptic integral; checked against an independent composite Simpson
// sum of |r'| over the whole path (1e5 panels: truncation ~1e-16 m, roundoff ~1e-14 m; 1e-12 m).
TEST(SineTrajectory, LengthIsTheArcLength) {
  const SineParams params = PaperSine();
  auto traj = MakeSine(params);
  const double k = 2 * M_PI / params.wavelength;
  const int panels = 100000;
  const double h = params.along_track_length / panels;
  double sum = 0;
  for (int i = 0; i <= panels; ++i) {
    const double y1 = params.amplitude * k * std::cos(k * i * h);
    const double f = std::sqrt(1 + y1 * y1);
    sum += f * (i == 0 || i == panels ? 1 : (i % 2 ? 4 : 2));
  }
  EXPECT_NEAR(traj->length(), sum * h / 3, 1e-12);
  EXPECT_NEAR(traj->end_time() - traj->start_time(), traj->length() / params.speed, 1e-9);
}

TEST(SineTrajectory, LateralDeviationAndHeadingErrorOfKnownOffsets) {
  const SineParams params = PaperSine();
  auto traj = MakeSine(params);
  const Eigen::Vector3d n = Eigen::Vector3d::UnitZ().cross(params.direction.normalized());
  for (double frac : {0.1, 0.37, 0.8}) {
    const TrajectorySample s =
        traj->Sample(traj->start_time() + frac * (traj->end_time() - traj->start_time()));
    for (double offset : {-0.012, 0.003, 0.02}) {
      // the paper's metric: measured along the lateral axis at the same along-track coordinate
      EXPECT_NEAR(traj->LateralDeviation(s.p_des + offset * n), offset, 1e-12);
    }
    for (double angle : {-0.4, 0.05, 0.3}) {
      const Eigen::Vector3d h = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()) * s.h_des;
      EXPECT_NEAR(traj->HeadingError(s.p_des, h), std::abs(angle), 1e-12);
    }
  }
}

TEST(SineTrajectory, ZeroAmplitudeIsTheLine) {
  SineParams sp = PaperSine();
  sp.amplitude = 0;
  auto sine = MakeSine(sp);
  LineParams lp;
  lp.start = sp.start;
  lp.direction = sp.direction;
  lp.length = sp.along_track_length;
  lp.speed = sp.speed;
  lp.start_time = sp.start_time;
  std::string error;
  auto line = MakeLineTrajectory(lp, &error);
  ASSERT_TRUE(line) << error;
  EXPECT_NEAR(sine->length(), line->length(), 1e-14);
  for (double t : {0.0, 3.0, 40.0, 80.0, 200.0}) {
    EXPECT_LT((sine->Sample(t).p_des - line->Sample(t).p_des).norm(), 1e-14) << t;
    EXPECT_LT((sine->Sample(t).h_des - line->Sample(t).h_des).norm(), 1e-15) << t;
  }
}

TEST(LineTrajectory, MovesAtSpeedAlongDirectionWithLateralDeviation) {
  LineParams p;
  p.start = Eigen::Vector3d(0.2, 0, 0.05);
  p.direction = Eigen::Vector3d(2, 0, 0);
  p.length = 0.2;
  p.speed = 0.005;
  p.start_time = 1;
  std::string error;
  auto line = MakeLineTrajectory(p, &error);
  ASSERT_TRUE(line) << error;
  const TrajectorySample s = line->Sample(11);
  EXPECT_LT((s.p_des - Eigen::Vector3d(0.25, 0, 0.05)).norm(), 1e-15);
  EXPECT_LT((s.p_des_dot - Eigen::Vector3d(0.005, 0, 0)).norm(), 1e-15);
  EXPECT_DOUBLE_EQ(line->end_time(), 41);
  // deviation in y, as the paper measured it
  EXPECT_NEAR(line->LateralDeviation(Eigen::Vector3d(0.3, -0.004, 0.05)), -0.004, 1e-15);
  EXPECT_NEAR(line->HeadingError(s.p_des, Eigen::Vector3d(1, 1, 0)), M_PI / 4, 1e-15);
}

PolylineParams Square(double blend) {
  PolylineParams p;
  p.waypoints = {Eigen::Vector3d(0, 0, 0.05), Eigen::Vector3d(0.1, 0, 0.05),
                 Eigen::Vector3d(0.1, 0.1, 0.05), Eigen::Vector3d(0, 0.1, 0.05)};
  p.speed = 0.01;
  p.corner_blend = blend;
  return p;
}

TEST(PolylineTrajectory, FollowsSegmentsAtSpeedAndRoundsHeadingAtCorners) {
  std::string error;
  auto poly = MakePolylineTrajectory(Square(0.02), &error);
  ASSERT_TRUE(poly) << error;
  EXPECT_NEAR(poly->length(), 0.3, 1e-15);
  const TrajectorySample a = poly->Sample(5);  // s = 0.05 on the first segment
  EXPECT_LT((a.p_des - Eigen::Vector3d(0.05, 0, 0.05)).norm(), 1e-15);
  EXPECT_LT((a.h_des - Eigen::Vector3d::UnitX()).norm(), 1e-15);
  const TrajectorySample corner = poly->Sample(10);  // at the first corner: half-way turned
  EXPECT_NEAR(std::atan2(corner.h_des.y(), corner.h_des.x()), M_PI / 4, 1e-12);
  // heading rate = v (pi/2) / blend about +z, and matches a central difference
  EXPECT_NEAR(corner.h_des_dot.norm(), 0.01 * (M_PI / 2) / 0.02, 1e-12);
  const Eigen::Vector3d fd = (poly->Sample(10 + 1e-4).h_des - poly->Sample(10 - 1e-4).h_des) / 2e-4;
  EXPECT_LT((corner.h_des_dot - fd).norm(), 1e-6);
  const TrajectorySample b = poly->Sample(15);  // s = 0.15: second segment, heading +y
  EXPECT_LT((b.p_des - Eigen::Vector3d(0.1, 0.05, 0.05)).norm(), 1e-15);
  EXPECT_LT((b.h_des - Eigen::Vector3d::UnitY()).norm(), 1e-15);
  EXPECT_LT((b.p_des_dot - Eigen::Vector3d(0, 0.01, 0)).norm(), 1e-15);
  // lateral deviation to the closest point, + to the left of the direction of travel
  EXPECT_NEAR(poly->LateralDeviation(Eigen::Vector3d(0.05, 0.007, 0.05)), 0.007, 1e-15);
  EXPECT_NEAR(poly->LateralDeviation(Eigen::Vector3d(0.105, 0.05, 0.05)), -0.005, 1e-15);
  EXPECT_NEAR(poly->HeadingError(Eigen::Vector3d(0.105, 0.05, 0.05), Eigen::Vector3d::UnitX()),
              M_PI / 2, 1e-12);
  EXPECT_TRUE(poly->Sample(31).finished);
}

TEST(PolylineTrajectory, ZeroBlendStepsTheHeading) {
  std::string error;
  auto poly = MakePolylineTrajectory(Square(0), &error);
  ASSERT_TRUE(poly) << error;
  EXPECT_LT((poly->Sample(9.999).h_des - Eigen::Vector3d::UnitX()).norm(), 1e-15);
  EXPECT_LT((poly->Sample(10.001).h_des - Eigen::Vector3d::UnitY()).norm(), 1e-15);
}

TEST(Trajectory, RejectsBadParametersNamingTheField) {
  std::string error;
  SineParams s = PaperSine();
  s.wavelength = 0;
  EXPECT_FALSE(MakeSineTrajectory(s, &error));
  EXPECT_THAT(error, HasSubstr("sine.wavelength"));
  s = PaperSine();
  s.direction = Eigen::Vector3d(1, 0, 0.5);  // would leave the barrier
  EXPECT_FALSE(MakeSineTrajectory(s, &error));
  EXPECT_THAT(error, HasSubstr("sine.direction: expected a horizontal vector"));
  s = PaperSine();
  s.speed = -1;
  EXPECT_FALSE(MakeSineTrajectory(s, &error));
  EXPECT_THAT(error, HasSubstr("sine.speed"));
  LineParams l;
  l.length = 0.1;
  l.speed = 0;
  EXPECT_FALSE(MakeLineTrajectory(l, &error));
  EXPECT_THAT(error, HasSubstr("line.speed"));
  PolylineParams p = Square(0);
  p.waypoints[2].z() = 0.06;
  EXPECT_FALSE(MakePolylineTrajectory(p, &error));
  EXPECT_THAT(error, HasSubstr("polyline.waypoints[2]: expected the same z"));
  p = Square(0.2);
  EXPECT_FALSE(MakePolylineTrajectory(p, &error));
  EXPECT_THAT(error, HasSubstr("polyline.corner_blend"));
  p = Square(0);
  p.waypoints[1] = p.waypoints[0];
  EXPECT_FALSE(MakePolylineTrajectory(p, &error));
  EXPECT_THAT(error, HasSubstr("polyline.waypoints[1]: coincides"));
  p.waypoints.resize(1);
  EXPECT_FALSE(MakePolylineTrajectory(p, &error));
  EXPECT_THAT(error, HasSubstr("at least 2 points, got 1"));
}

std::string WriteFile(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

TEST(WaypointsCsv, LoadsHeaderCommentsAndTwoOrThreeColumns) {
  const std::string path = WriteFile("capsim_waypoints_ok.csv",
                                     "x,y,z\n# a comment\n0.1, 0.2\n\n0.3,0.4,0.07\n-1e-2,5E-3\r\n");
  std::vector<Eigen::Vector3d> w;
  std::string error;
  ASSERT_TRUE(LoadWaypointsCsv(path, 0.05, &w, &error)) << error;
  ASSERT_EQ(w.size(), 3u);
  EXPECT_EQ(w[0], Eigen::Vector3d(0.1, 0.2, 0.05));
  EXPECT_EQ(w[1], Eigen::Vector3d(0.3, 0.4, 0.07));
  EXPECT_EQ(w[2], Eigen::Vector3d(-0.01, 0.005, 0.05));
  std::remove(path.c_str());
}

TEST(WaypointsCsv, RejectsBadLinesNamingFileAndLine) {
  std::vector<Eigen::Vector3d> w;
  std::string error;
  const std::string bad = WriteFile("capsim_waypoints_bad.csv", "x,y\n0.1,0.2\n0.3,abc\n");
  EXPECT_FALSE(LoadWaypointsCsv(bad, 0, &w, &error));
  EXPECT_THAT(error, MatchesRegex(".*capsim_waypoints_bad\\.csv:3: expected 2 or 3 "
                                  "comma-separated numbers.*got '0\\.3,abc'"));
  const std::string four = WriteFile("capsim_waypoints_four.csv", "1,2,3,4\n");
  EXPECT_FALSE(LoadWaypointsCsv(four, 0, &w, &error));
  EXPECT_THAT(error, HasSubstr("capsim_waypoints_four.csv:1:"));
  const std::string one = WriteFile("capsim_waypoints_one.csv", "1,2\n");
  EXPECT_FALSE(LoadWaypointsCsv(one, 0, &w, &error));
  EXPECT_THAT(error, HasSubstr("expected at least 2 waypoints, got 1"));
  EXPECT_FALSE(LoadWaypointsCsv("/nonexistent/capsim.csv", 0, &w, &error));
  EXPECT_EQ(error, "/nonexistent/capsim.csv: cannot open file");
  EXPECT_TRUE(w.empty());  // untouched on failure
  for (const std::string& p : {bad, four, one}) std::remove(p.c_str());
}

}  // namespace
}  // namespace capsim::controller
