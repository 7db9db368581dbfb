#include "import_checks.hpp"

#include <filesystem>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "omniloc/io/input_error.hpp"
#include "omniloc/io/landmark_files.hpp"
#include "omniloc/io/run_directory.hpp"

namespace omniloc::fuzz {

namespace {

void checkTwist(const std::vector<TwistSample>& twist) {
  std::vector<double> times;
  for (const TwistSample& s : twist) {
    for (const double v : {s.t_s, s.vx_mps, s.vy_mps, s.omega_radps}) {
      requireFinite(v, "import: twist");
    }
    times.push_back(s.t_s);
  }
  requireOrderedTimes(times, false, "import: twist");
}

void checkSightings(const std::vector<LandmarkObservation>& sightings, const LandmarkMap& map) {
  std::vector<double> times;
  for (const LandmarkObservation& o : sightings) {
    for (const double v : {o.t_s, o.range_m, o.bearing_rad}) {
      requireFinite(v, "import: sighting");
    }
    if (!map.find(o.id)) {
      finding("import: a sighting of landmark " + std::to_string(o.id) + ", not in the map");
    }
    times.push_back(o.t_s);
  }
  requireOrderedTimes(times, true, "import: sightings");
}

void checkTruth(const std::vector<TimedPose>& truth) {
  std::vector<double> times;
  for (const TimedPose& p : truth) {
    const Pose2& T = p.T_world_platform;
    for (const double v : {p.t_s, T.x(), T.y(), T.heading()}) {
      requireFinite(v, "import: ground truth");
    }
    times.push_back(p.t_s);
  }
  requireOrderedTimes(times, false, "import: ground truth");
}

void checkReport(const io::ImportedRun& run) {
  const io::ImportReport& r = run.report;
  requireFinite(r.time_origin_s, "import: time origin");
  if (r.twist_rows != run.twist.size() || r.observations != run.observations.size() ||
      r.landmarks != run.landmarks.size() || r.groundtruth_rows != run.groundtruth.size()) {
    finding("import: the report's counts differ from the run's");
  }
}

}  // namespace

void checkImportedRun(const io::ImportedRun& run) {
  checkTwist(run.twist);
  for (const Landmark& l : run.landmarks.landmarks()) {
    requireFinite(l.p_world, "import: landmark position");
  }
  checkSightings(run.observations, run.landmarks);
  checkTruth(run.groundtruth);
  checkReport(run);
  expectOnly<>([&] {
    validate(run.info.twist.value());
    validate(run.info.landmark_sensor.value());
  });
}

void checkImportedRunReadsBack(const io::ImportedRun& run) {
  const std::string dir = scratchDir() + "/imported";
  expectOnly<>([&] {
    io::writeImportedRun(dir, run);
    const auto in = [&](const char* file) { return dir + "/" + file; };
    const io::RunInfo info = io::readRunInfo(dir);
    if (io::readTwist(in("twist.csv")).size() != run.twist.size() ||
        io::readLandmarkMap(in("landmarks.csv")).size() != run.landmarks.size() ||
        io::readLandmarkObservations(in("landmark_obs.csv")).size() != run.observations.size() ||
        io::readGroundtruth(in("groundtruth.csv")).size() != run.groundtruth.size() ||
        info.odometry != "twist") {
      finding("import: the written run reads back other row counts");
    }
  });
}

}  // namespace omniloc::fuzz
