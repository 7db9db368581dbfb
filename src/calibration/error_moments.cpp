#include "omniloc/calibration/error_moments.hpp"

#include <cmath>
#include <stdexcept>

namespace omniloc {

ErrorMoments errorMoments(const std::vector<double>& errors) {
  if (errors.size() < 2) {
    throw std::invalid_argument("a variance needs at least 2 runs, got " +
                                std::to_string(errors.size()));
  }
  ErrorMoments m;
  m.count = static_cast<int>(errors.size());
  for (double e : errors) {
    m.mean += e;
    m.m2 += e * e;
  }
  m.mean /= m.count;
  m.m2 /= m.count;
  for (double e : errors) {
    m.variance += (e - m.mean) * (e - m.mean);
  }
  m.variance /= (m.count - 1);
  m.std = std::sqrt(m.variance);
  return m;
}

}  // namespace omniloc
