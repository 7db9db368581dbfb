#include "omniloc/geometry/small_angle.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "omniloc/geometry/angle.hpp"

namespace omniloc {

TEST(Sinc, IsOneAtZeroAndStableNearIt) {
  EXPECT_EQ(sinc(0.0), 1.0);
  EXPECT_DOUBLE_EQ(sinc(1e-8), 1.0);
  EXPECT_NEAR(sinc(-1e-8), 1.0, 1e-16);
}

TEST(Sinc, SeriesAndClosedFormAgreeAtTheSwitchOver) {
  for (double a : {0.999e-3, 1.001e-3, 0.5e-3, 2e-3}) {
    EXPECT_NEAR(sinc(a), std::sin(a) / a, 1e-15) << a;
  }
}

TEST(Sinc, NearPi) {
  EXPECT_NEAR(sinc(kPi - 1e-6), std::sin(kPi - 1e-6) / (kPi - 1e-6), 1e-15);
  EXPECT_NEAR(sinc(kPi), 0.0, 1e-15);
}

TEST(SincDerivative, MatchesCentralDifferences) {
  for (double a : {0.0, 1e-8, -1e-8, 5e-4, 1.2e-3, 0.3, -1.0, 3.0}) {
    const double h = 1e-6;
    const double numerical = (sinc(a + h) - sinc(a - h)) / (2.0 * h);
    EXPECT_NEAR(sincDerivative(a), numerical, 1e-9) << a;
  }
}

TEST(ArcTerms, MatchesTheLibraryFunctionsOnBothSidesOfTheSeriesSwitch) {
  for (double a : {0.0, 1e-9, -3e-4, 0.012, -0.0299999, 0.03, -0.0300001, 0.1, 0.7, -2.5, 3.1}) {
    const ArcTerms t = arcTerms(a);
    EXPECT_NEAR(t.sin, std::sin(a), 2e-16) << a;
    EXPECT_NEAR(t.cos, std::cos(a), 2e-16) << a;
    EXPECT_NEAR(t.sinc, a == 0.0 ? 1.0 : std::sin(a) / a, 2e-16) << a;
  }
}

}  // namespace omniloc
