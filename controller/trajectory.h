#pragma once
// Desired capsule paths on the barrier plane, followed at a commanded speed (paper Section IV):
// a straight line, a sine (amplitude, wavelength, start point, direction) and a polyline of
// waypoints. Every path lies in the horizontal plane z = start.z of world W (the barrier's normal is
// world z) and is parametrised by arc length s = speed (t - start_time), clamped to [0, length]: the
// desired point holds at the start before start_time and at the end after it. The desired heading
// is the path tangent (a polyline may round its corners in heading, see PolylineParams).
// Construction validates and may allocate; Sample and the metrics never allocate or throw.
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace capsim::controller {

struct TrajectorySample {
  Eigen::Vector3d p_des = Eigen::Vector3d::Zero();      // desired capsule position, m, W
  Eigen::Vector3d p_des_dot = Eigen::Vector3d::Zero();  // its rate, m/s, W
  Eigen::Vector3d h_des = Eigen::Vector3d::UnitX();     // desired heading, unit, W
  Eigen::Vector3d h_des_dot = Eigen::Vector3d::Zero();  // its rate, 1/s, W (perpendicular to h_des)
  double s = 0;                                         // arc length reached, m
  bool finished = false;                                // s has reached the path's length
};

class Trajectory {
 public:
  virtual ~Trajectory() = default;
  // The desired pose and its rate at time t (s).
  virtual TrajectorySample Sample(double t) const = 0;
  // Signed deviation (m) of p from the path, positive toward the left normal z x tangent, measured
  // as the paper does: for the line and the sine along the fixed lateral axis (z x direction) at
  // the same along-track coordinate; for a polyline to the closest point of the path.
  virtual double LateralDeviation(const Eigen::Vector3d& p) const = 0;
  // Commanded heading (unit) at the path point LateralDeviation compares p with.
  virtual Eigen::Vector3d PathHeadingAt(const Eigen::Vector3d& p) const = 0;
  // Angle (rad, [0, pi]) between heading h and PathHeadingAt(p).
  double HeadingError(const Eigen::Vector3d& p, const Eigen::Vector3d& h) const;

  double length() const { return length_; }            // total arc length, m
  double speed() const { return speed_; }              // m/s
  double start_time() const { return start_time_; }    // s
  double end_time() const { return start_time_ + length_ / speed_; }  // s

 protected:
  // arc length reached at t and its rate ds/dt (0 while holding)
  void ArcLengthAt(double t, double* s, double* s_dot) const;
  double length_ = 0;
  double speed_ = 1;
  double start_time_ = 0;
};

// Angle between two non-zero vectors, rad in [0, pi] (atan2 form: accurate near 0 and pi).
double AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

struct LineParams {
  Eigen::Vector3d start = Eigen::Vector3d::Zero();       // m, W
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  // horizontal, any length > 0
  double length = 0;                                     // m, > 0
  double speed = 0;                                      // m/s, > 0
  double start_time = 0;                                 // s
};

// r(u) = start + u d + amplitude sin(2 pi u / wavelength) n, u in [0, along_track_length],
// d = unit direction, n = z x d (lateral). Heading tangent; arc length by quadrature.
struct SineParams {
  Eigen::Vector3d start = Eigen::Vector3d::Zero();       // m, W
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  // horizontal, any length > 0
  double amplitude = 0;                                  // m, >= 0 (0 gives the line)
  double wavelength = 0;                                 // m, > 0
  double along_track_length = 0;                         // extent along direction, m, > 0
  double speed = 0;                                      // along the path, m/s, > 0
  double start_time = 0;                                 // s
};

struct PolylineParams {
  std::vector<Eigen::Vector3d> waypoints;  // m, W; >= 2, equal z, consecutive points distinct
  double speed = 0;                        // m/s, > 0
  double start_time = 0;                   // s
  // Arc length (m, >= 0) over which the heading turns at a constant rate, centred on each interior
  // waypoint; 0 gives a heading step there. Must not exceed any segment's length.
  double corner_blend = 0;
};

// Each returns nullptr and sets *error to a one-line reason naming the field on bad input.
std::unique_ptr<Trajectory> MakeLineTrajectory(const LineParams& params, std::string* error);
std::unique_ptr<Trajectory> MakeSineTrajectory(const SineParams& params, std::string* error);
std::unique_ptr<Trajectory> MakePolylineTrajectory(const PolylineParams& params,
                                                   std::string* error);

// Waypoints from a CSV file: one point per line, "x,y" (z = default_z) or "x,y,z", metres;
// blank lines and lines starting with '#' are skipped, and so is a first line that is a header
// (its first field is not a number). Returns false with "<path>:<line>: <reason>" on bad input.
// For configuration time only (file I/O), never from the control loop.
bool LoadWaypointsCsv(const std::string& path, double default_z,
                      std::vector<Eigen::Vector3d>* waypoints, std::string* error);

}  // namespace capsim::controller
