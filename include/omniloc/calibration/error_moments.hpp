#pragma once
// Sample statistics of repeated-run errors (thesis Appendix A).

#include <vector>

namespace omniloc {

/// Mean, unbiased variance, standard deviation and second-order moment m2 = mean(e^2) of a
/// series of errors (A.1): m2 treats the systematic part as random too.
struct ErrorMoments {
  int count = 0;
  double mean = 0.0;
  double variance = 0.0;
  double std = 0.0;
  double m2 = 0.0;
};

/// Throws std::invalid_argument for fewer than 2 values (no variance).
ErrorMoments errorMoments(const std::vector<double>& errors);

}  // namespace omniloc
