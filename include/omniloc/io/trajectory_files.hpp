#pragma once
// Trajectories written by any tool, for `omniloc evaluate` (docs/run-format.md, "Evaluating a
// trajectory"): omniloc's estimate CSV (with covariance), TUM files and plain t,x,y,psi CSV.

#include <string>
#include <vector>

#include "omniloc/eval/trajectory_metrics.hpp"
#include "omniloc/geometry/timed_pose.hpp"

namespace omniloc::io {

/// How a trajectory file is laid out.
enum class TrajectoryFormat {
  kAuto,     ///< found from the file's first data line (detectTrajectoryFormat)
  kOmniloc,  ///< estimate CSV: t,x,y,psi,cov_xx,cov_xy,cov_xpsi,cov_yy,cov_ypsi,cov_psipsi
  kTum,      ///< "t x y z qx qy qz qw", whitespace separated, '#' comments; no covariance
  kCsv,      ///< CSV whose header starts t,x,y,psi; later columns are ignored; no covariance
};

/// "auto" | "omniloc" | "tum" | "csv"; std::invalid_argument otherwise.
TrajectoryFormat parseTrajectoryFormat(const std::string& text);
const char* toString(TrajectoryFormat format);

/// A trajectory as read. Without a covariance each row's covariance is zero (which `nees`
/// refuses, so no row is counted for NEES).
struct Trajectory {
  TrajectoryFormat format = TrajectoryFormat::kOmniloc;  ///< the format read, never kAuto
  std::vector<EstimateRow> rows;
  bool has_covariance = false;
  std::vector<std::string> ignored_columns;  ///< kCsv: the header's columns after psi
};

/// The format of the file's first line that is not blank or a '#' comment: a CSV header equal
/// to the estimate header is kOmniloc, one starting t,x,y,psi is kCsv, eight numbers separated
/// by blanks are kTum. Throws InputError naming the file and line otherwise, and for a CSV
/// header that starts t,x,y,psi and has cov_ columns but is not the estimate header (rather
/// than drop a covariance the file meant to give).
TrajectoryFormat detectTrajectoryFormat(const std::string& path);

/// Reads a trajectory in `format` (kAuto: detected). Times must increase and the pose values
/// be finite; errors are InputError naming file, line, column and field.
Trajectory readTrajectory(const std::string& path,
                          TrajectoryFormat format = TrajectoryFormat::kAuto);

/// A TUM trajectory ("t tx ty tz qx qy qz qw"): the heading is the quaternion's yaw about z
/// (tz, roll and pitch are ignored). A quaternion whose norm is not 1 within 1% is an error:
/// it is no rotation, or its components are in another order (qw first).
std::vector<TimedPose> readTum(const std::string& path);

/// The yaw of a quaternion (x, y, z, w) [rad]: the heading of its rotated x axis in the x-y
/// plane. Independent of the quaternion's norm.
double yawFromQuaternion(double qx, double qy, double qz, double qw);

}  // namespace omniloc::io
