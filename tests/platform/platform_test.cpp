#include "omniloc/platform/platform.hpp"

#include <gtest/gtest.h>

namespace omniloc {

TEST(Platform, ThesisPlatformIsTheRectangleWithThesisEncoders) {
  const Platform p = thesisPlatform();
  ASSERT_EQ(p.moduleCount(), 4);
  const auto r = p.rectangle();
  ASSERT_TRUE(r.has_value());
  EXPECT_DOUBLE_EQ(r->half_length_m, 0.25);
  EXPECT_DOUBLE_EQ(r->half_width_m, 0.20);
  EXPECT_EQ(p.modules[0].drive_encoder_periods * p.modules[0].drive_gear_ratio, 15000);
  EXPECT_EQ(p.modules[0].steer_encoder_periods * p.modules[0].steer_gear_ratio, 63750);
  EXPECT_NO_THROW(p.validate());
}

TEST(Platform, DifferentialDriveIsNotARectangle) {
  const Platform p = differentialDrivePlatform(0.2, 0.05);
  EXPECT_FALSE(p.rectangle().has_value());
  EXPECT_NO_THROW(p.validate());
}

TEST(Platform, ValidateNamesTheBadModuleAndField) {
  Platform p = thesisPlatform();
  p.modules[2].wheel_radius_m = -1.0;
  try {
    p.validate();
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("WM3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("wheel_radius"), std::string::npos) << e.what();
  }
}

TEST(Platform, RejectsTooFewModulesAndCoincidentContacts) {
  Platform one = thesisPlatform();
  one.modules.resize(1);
  EXPECT_THROW(one.validate(), std::invalid_argument);
  Platform stacked = differentialDrivePlatform(0.0, 0.05);
  EXPECT_THROW(stacked.validate(), std::invalid_argument);
}

}  // namespace omniloc
