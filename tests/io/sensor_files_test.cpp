#include "omniloc/io/sensor_files.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "omniloc/io/input_error.hpp"
#include "support/temp_path.hpp"

namespace omniloc::io {

TEST(SurveyFile, GridAndCheckPointsRoundTrip) {
  const std::string path =
      testing::writeTempFile("survey.csv",
                             "point,check,x_true,y_true,x,y\n"
                             "0,0,0,0,0.01,0.02\n1,0,1,0,1.01,0\n2,0,0,1,0,1.02\n"
                             "3,0,1,1,1,1\n3,0,1,1,1.002,1.001\n0,1,0.5,0.5,0.51,0.5\n");
  const SurveyFile survey = readSurvey(path);
  EXPECT_EQ(survey.xs, (std::vector<double>{0, 1}));
  ASSERT_EQ(survey.grid_points.size(), 4u);
  EXPECT_EQ(survey.grid_points[3].readings.size(), 2u);
  ASSERT_EQ(survey.check_points.size(), 1u);
  const std::string again = testing::writeTempFile("again.csv", "");
  writeSurvey(again, survey);
  EXPECT_EQ(readSurvey(again).grid_points[3].readings, survey.grid_points[3].readings);
}

TEST(SurveyFile, PointIndexOutOfRangeIsAnErrorNotAnOverflow) {
  for (const char* index : {"3e9", "-1", "1.5", "inf"}) {
    const std::string path = testing::writeTempFile(
        "bad.csv", std::string("point,check,x_true,y_true,x,y\n") + index + ",0,0,0,0,0\n");
    try {
      readSurvey(path);
      FAIL() << index;
    } catch (const InputError& e) {
      EXPECT_EQ(e.line(), 2) << e.what();
      EXPECT_EQ(e.column(), 1) << e.what();
    }
  }
}

}  // namespace omniloc::io
