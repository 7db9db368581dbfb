#include "omniloc/io/stereo_files.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "omniloc/io/input_error.hpp"
#include "support/temp_path.hpp"

namespace omniloc::io {

namespace {

namespace fs = std::filesystem;

std::string writeText(const fs::path& path, const std::string& text) {
  std::ofstream(path) << text;
  return path.string();
}

/// Runs `read`, expects an InputError whose message names `where` ("FILE:LINE:COLUMN") and
/// holds `what`.
template <typename Read>
void expectInputError(Read read, const std::string& where, const std::string& what = "") {
  try {
    read();
    FAIL() << "expected an InputError at " << where;
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(where), std::string::npos) << message;
    EXPECT_NE(message.find(what), std::string::npos) << message;
  }
}

const std::string kHeader = "t,frame,landmark_id,u_left,v_left,u_right,v_right\n";

}  // namespace

TEST(StereoFiles, ReadingsRoundTripEveryDigit) {
  const fs::path dir = testing::freshTempFolder("roundtrip");
  const std::vector<StereoReading> readings{
      {0.5, 1, -1, {320.0 + 1.0 / 3.0, 240.125, 301.0 / 7.0, 240.0}},
      {0.5, 1, 4, {1e-9, 479.999999999, 0.1, 0.2}},
      {1.0, 2, 9007199254740992, {-3.5, 2.0, std::nextafter(5.0, 6.0), 7.0}}};
  const std::string path = (dir / "stereo.csv").string();
  writeStereoReadings(path, readings);
  std::vector<int> lines;
  const std::vector<StereoReading> back = readStereoReadings(path, &lines);
  ASSERT_EQ(back.size(), readings.size());
  for (std::size_t i = 0; i < readings.size(); ++i) {
    EXPECT_EQ(back[i].t_s, readings[i].t_s);
    EXPECT_EQ(back[i].frame, readings[i].frame);
    EXPECT_EQ(back[i].landmark_id, readings[i].landmark_id);
    EXPECT_EQ(back[i].pixels.u_left, readings[i].pixels.u_left);
    EXPECT_EQ(back[i].pixels.v_left, readings[i].pixels.v_left);
    EXPECT_EQ(back[i].pixels.u_right, readings[i].pixels.u_right);
    EXPECT_EQ(back[i].pixels.v_right, readings[i].pixels.v_right);
  }
  EXPECT_EQ(lines, (std::vector<int>{2, 3, 4}));
}

TEST(StereoFiles, NonFiniteValuesInAWellFormedRowAreKept) {
  const fs::path dir = testing::freshTempFolder("nonfinite");
  const std::string path =
      writeText(dir / "stereo.csv", kHeader + "0.5,1,-1,nan,240,300,240\n" +
                                        "nan,1,2,310,inf,300,240\n" + "0.5,1,3,310,240,300,-inf\n");
  const std::vector<StereoReading> r = readStereoReadings(path);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_TRUE(std::isnan(r[0].pixels.u_left));
  EXPECT_TRUE(std::isnan(r[1].t_s));
  EXPECT_TRUE(std::isinf(r[1].pixels.v_left));
  EXPECT_TRUE(std::isinf(r[2].pixels.v_right));
}

TEST(StereoFiles, MalformedReadingsNameFileLineAndColumn) {
  const fs::path dir = testing::freshTempFolder("malformed");
  const auto bad = [&](const std::string& name, const std::string& text) {
    return writeText(dir / name, text);
  };
  const std::string header = bad("header.csv", "t,frame,id,u_left,v_left,u_right,v_right\n");
  expectInputError([&] { readStereoReadings(header); }, "header.csv:1:3", "'landmark_id'");
  const std::string text = bad("text.csv", kHeader + "0.5,1,-1,abc,240,300,240\n");
  expectInputError([&] { readStereoReadings(text); }, "text.csv:2:4", "expected a number");
  const std::string short_row = bad("short.csv", kHeader + "0.5,1,-1,310,240,300\n");
  expectInputError([&] { readStereoReadings(short_row); }, "short.csv:2:7", "missing");
  const std::string fraction = bad("fraction.csv", kHeader + "0.5,1.5,-1,310,240,300,240\n");
  expectInputError([&] { readStereoReadings(fraction); }, "fraction.csv:2:2", "integer");
  const std::string nan_id = bad("nan_id.csv", kHeader + "0.5,1,nan,310,240,300,240\n");
  expectInputError([&] { readStereoReadings(nan_id); }, "nan_id.csv:2:3", "integer");
  const std::string huge = bad("huge.csv", kHeader + "0.5,1e300,-1,310,240,300,240\n");
  expectInputError([&] { readStereoReadings(huge); }, "huge.csv:2:2", "integer");
  const std::string negative_id = bad("neg_id.csv", kHeader + "0.5,1,-2,310,240,300,240\n");
  expectInputError([&] { readStereoReadings(negative_id); }, "neg_id.csv:2:3", ">= -1");
  const std::string negative_frame = bad("neg_frame.csv", kHeader + "0.5,-1,3,310,240,300,240\n");
  expectInputError([&] { readStereoReadings(negative_frame); }, "neg_frame.csv:2:2", ">= 0");
}

TEST(StereoFiles, ReadingsMayShareAFrameButNotGoBack) {
  const fs::path dir = testing::freshTempFolder("order");
  const std::string shared =
      writeText(dir / "shared.csv", kHeader + "0.5,1,1,310,240,300,240\n0.5,1,2,330,240,320,240\n" +
                                        "1,2,1,311,240,301,240\n");
  EXPECT_EQ(readStereoReadings(shared).size(), 3u);
  const std::string back_t = writeText(
      dir / "back_t.csv", kHeader + "1,1,1,310,240,300,240\n# comment\n0.5,2,2,330,240,320,240\n");
  expectInputError([&] { readStereoReadings(back_t); }, "back_t.csv:4:1", "goes backwards");
  const std::string back_frame = writeText(
      dir / "back_frame.csv", kHeader + "0.5,2,1,310,240,300,240\n1,1,2,330,240,320,240\n");
  expectInputError([&] { readStereoReadings(back_frame); }, "back_frame.csv:3:2", "goes backwards");
  const std::string two_times = writeText(
      dir / "two_times.csv", kHeader + "0.5,1,1,310,240,300,240\n0.6,1,2,330,240,320,240\n");
  expectInputError([&] { readStereoReadings(two_times); }, "two_times.csv:3:1", "two times");
}

TEST(StereoFiles, FramesRoundTripExactly) {
  const fs::path dir = testing::freshTempFolder("frames");
  const std::vector<StereoFrameFiles> frames{
      {0.1 + 0.2, 0, "images/left_000000.png", "images/right_000000.png"},
      {2.0 / 3.0, 7, "images/left_000007.png", "images/right_000007.png"}};
  const std::string path = (dir / "stereo_frames.csv").string();
  writeStereoFrames(path, frames);
  const std::vector<StereoFrameFiles> back = readStereoFrames(path);
  ASSERT_EQ(back.size(), frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(back[i].t_s, frames[i].t_s);
    EXPECT_EQ(back[i].frame, frames[i].frame);
    EXPECT_EQ(back[i].left_file, frames[i].left_file);
    EXPECT_EQ(back[i].right_file, frames[i].right_file);
  }
  EXPECT_THROW(writeStereoFrames(path, {{0.0, 0, "a,b.png", "c.png"}}), std::invalid_argument);
}

TEST(StereoFiles, MalformedFramesNameFileLineAndColumn) {
  const fs::path dir = testing::freshTempFolder("frames_bad");
  const std::string header = "t,frame,left_file,right_file\n";
  const auto bad = [&](const std::string& name, const std::string& text) {
    return writeText(dir / name, text);
  };
  expectInputError([&] { readStereoFrames((dir / "missing.csv").string()); }, "missing.csv",
                   "no such file");
  expectInputError([&] { readStereoFrames(bad("empty.csv", "")); }, "empty.csv", "no header");
  expectInputError([&] { readStereoFrames(bad("hdr.csv", "t,frame,left,right\n")); }, "hdr.csv:1:3",
                   "'left_file'");
  expectInputError([&] { readStereoFrames(bad("t.csv", header + "x,1,l.png,r.png\n")); },
                   "t.csv:2:1", "expected a number");
  expectInputError([&] { readStereoFrames(bad("nan.csv", header + "nan,1,l.png,r.png\n")); },
                   "nan.csv:2:1", "finite");
  expectInputError([&] { readStereoFrames(bad("f.csv", header + "0,1.5,l.png,r.png\n")); },
                   "f.csv:2:2", "integer");
  expectInputError([&] { readStereoFrames(bad("e.csv", header + "0,1,,r.png\n")); }, "e.csv:2:3",
                   "empty file name");
  expectInputError([&] { readStereoFrames(bad("abs.csv", header + "0,1,l.png,/tmp/r.png\n")); },
                   "abs.csv:2:4", "relative");
  expectInputError([&] { readStereoFrames(bad("few.csv", header + "0,1,l.png\n")); }, "few.csv:2:4",
                   "missing");
  expectInputError([&] { readStereoFrames(bad("many.csv", header + "0,1,l.png,r.png,x\n")); },
                   "many.csv:2:5", "5 fields");
  expectInputError(
      [&] { readStereoFrames(bad("same_t.csv", header + "0,1,l.png,r.png\n0,2,l.png,r.png\n")); },
      "same_t.csv:3:1", "does not increase");
  expectInputError(
      [&] { readStereoFrames(bad("same_f.csv", header + "0,1,l.png,r.png\n1,1,l.png,r.png\n")); },
      "same_f.csv:3:2", "does not increase");
}

}  // namespace omniloc::io
