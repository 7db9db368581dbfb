// libFuzzer target: survey.csv (readSurvey, docs/run-format.md): finite readings, grid axes of
// distinct increasing values, and one grid entry per axis pair.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "omniloc/io/input_error.hpp"
#include "omniloc/io/sensor_files.hpp"

using namespace omniloc;

namespace {

void checkAxis(const std::vector<double>& axis, const char* name) {
  for (std::size_t k = 0; k < axis.size(); ++k) {
    fuzz::requireFinite(axis[k], std::string("readSurvey: ") + name);
    if (k > 0 && !(axis[k] > axis[k - 1])) {
      fuzz::finding(std::string("readSurvey: ") + name + " not increasing");
    }
  }
}

void checkPoints(const std::vector<SurveyReadings>& points, const char* what) {
  for (const SurveyReadings& p : points) {
    fuzz::requireFinite(p.p_true, std::string("readSurvey: true position of a ") + what);
    for (const Eigen::Vector2d& r : p.readings) {
      fuzz::requireFinite(r, std::string("readSurvey: reading of a ") + what);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz::writeScratchFile("survey.csv", fuzz::asText(data, size));
  fuzz::expectOnly<io::InputError>([&] {
    const io::SurveyFile survey = io::readSurvey(path);
    checkAxis(survey.xs, "xs");
    checkAxis(survey.ys, "ys");
    if (survey.grid_points.size() != survey.xs.size() * survey.ys.size()) {
      fuzz::finding("readSurvey: grid of " + std::to_string(survey.grid_points.size()) +
                    " points for the axes' " + std::to_string(survey.xs.size()) + " x " +
                    std::to_string(survey.ys.size()));
    }
    checkPoints(survey.grid_points, "grid point");
    checkPoints(survey.check_points, "check point");
  });
  return 0;
}
