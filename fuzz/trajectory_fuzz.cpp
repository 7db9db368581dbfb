// libFuzzer target: trajectories for `omniloc evaluate` (readTrajectory in each format, which
// covers readTum and the plain t,x,y,psi CSV; docs/run-format.md). Errors are an InputError; a
// trajectory read has rows, finite poses at increasing times, and a covariance only from the
// omniloc format.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "omniloc/io/input_error.hpp"
#include "omniloc/io/trajectory_files.hpp"

using namespace omniloc;

namespace {

void checkTrajectory(const io::Trajectory& trajectory, io::TrajectoryFormat asked) {
  const std::string what = std::string("readTrajectory(") + io::toString(asked) + ")";
  if (trajectory.rows.empty() || trajectory.format == io::TrajectoryFormat::kAuto ||
      (asked != io::TrajectoryFormat::kAuto && trajectory.format != asked) ||
      trajectory.has_covariance != (trajectory.format == io::TrajectoryFormat::kOmniloc)) {
    fuzz::finding(what + ": no rows, or the wrong format or covariance flag");
  }
  std::vector<double> times;
  for (const EstimateRow& row : trajectory.rows) {
    fuzz::requireFinite(row.t_s, what + ": t");
    fuzz::requireFinite(row.T_world_platform.x(), what + ": x");
    fuzz::requireFinite(row.T_world_platform.y(), what + ": y");
    fuzz::requireFinite(row.T_world_platform.heading(), what + ": psi");
    fuzz::requireFinite(row.covariance, what + ": covariance");
    times.push_back(row.t_s);
  }
  fuzz::requireOrderedTimes(times, false, what);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz::writeScratchFile("trajectory.txt", fuzz::asText(data, size));
  for (const io::TrajectoryFormat format :
       {io::TrajectoryFormat::kAuto, io::TrajectoryFormat::kOmniloc, io::TrajectoryFormat::kTum,
        io::TrajectoryFormat::kCsv}) {
    fuzz::expectOnly<io::InputError>(
        [&] { checkTrajectory(io::readTrajectory(path, format), format); });
  }
  // Detection alone names a format readTrajectory(kAuto) then reads (or fails on a row).
  fuzz::expectOnly<io::InputError>([&] {
    const io::TrajectoryFormat detected = io::detectTrajectoryFormat(path);
    if (detected == io::TrajectoryFormat::kAuto) {
      fuzz::finding("detectTrajectoryFormat returned auto");
    }
  });
  return 0;
}
