#include "omniloc/io/csv_reader.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>

#include "omniloc/io/csv.hpp"
#include "omniloc/io/input_error.hpp"
#include "omniloc/io/printable_text.hpp"
#include "omniloc/io/sample_reader.hpp"
#include "support/temp_path.hpp"

namespace omniloc::io {

namespace {

/// The InputError that reading every row of `text` (header t,a,b) throws.
InputError errorOf(const std::string& name, const std::string& text) {
  CsvReader reader(testing::writeTempFile(name, text));
  std::array<double, 3> row{};
  try {
    while (reader.next(row)) {
    }
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "expected an InputError for:\n" << text;
  return InputError("", 0, 0, "", "");
}

}  // namespace

TEST(CsvReader, ReadsRowByRowWithTheirLines) {
  CsvReader reader(
      testing::writeTempFile("ok", "\xEF\xBB\xBF# comment\n\nt,a,b\r\n0,1.5,-2e-3\r\n\n1, 2 ,+3"));
  EXPECT_EQ(reader.header(), (std::vector<std::string>{"t", "a", "b"}));
  EXPECT_EQ(reader.headerLine(), 3);
  std::array<double, 3> row{};
  ASSERT_TRUE(reader.next(row));
  EXPECT_EQ(reader.line(), 4);
  EXPECT_EQ(row[2], -2e-3);
  ASSERT_TRUE(reader.next(row));  // no newline at the end, blanks around a field
  EXPECT_EQ(reader.line(), 6);
  EXPECT_EQ(row[1], 2.0);
  EXPECT_EQ(row[2], 3.0);
  EXPECT_FALSE(reader.next(row));
}

TEST(CsvReader, LinesLongerThanTheBufferAndManyChunks) {
  // A row padded past the 64 KiB buffer, then enough rows that lines cross chunk borders.
  std::string text = "t,a,b\n1," + std::string(100'000, ' ') + "2,3\n";
  for (int k = 0; k < 20'000; ++k) {
    text += std::to_string(k + 2) + ",0.125," + std::to_string(k) + "\n";
  }
  text += "20002,bad,1\n";
  const std::string path = testing::writeTempFile("long", text);
  CsvReader reader(path);
  std::array<double, 3> row{};
  ASSERT_TRUE(reader.next(row));
  EXPECT_EQ(row[1], 2.0);
  for (int k = 0; k < 20'000; ++k) {
    ASSERT_TRUE(reader.next(row));
    ASSERT_EQ(row[2], k) << "row " << k;
  }
  try {
    reader.next(row);
    FAIL() << "expected an error at the last row";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 20'003);
    EXPECT_EQ(e.column(), 2);
    EXPECT_EQ(e.field(), "a");
  }
}

TEST(CsvReader, ErrorsNameLineColumnAndFieldAsReadCsvDid) {
  EXPECT_EQ(errorOf("few", "t,a,b\n0,1\n").column(), 3);
  EXPECT_EQ(errorOf("few", "t,a,b\n0,1\n").field(), "b");
  EXPECT_EQ(errorOf("many", "t,a,b\n0,1,2,3\n").column(), 4);
  EXPECT_NE(std::string(errorOf("many", "t,a,b\n0,1,2,3\n").what()).find("row has 4 fields"),
            std::string::npos);
  EXPECT_NE(std::string(errorOf("empty", "t,a,b\n0,,2\n").what()).find("empty field"),
            std::string::npos);
  EXPECT_NE(std::string(errorOf("range", "t,a,b\n0,1e999,2\n").what()).find("out of range"),
            std::string::npos);
  EXPECT_EQ(errorOf("text", "t,a,b\n0,1 2,2\n").column(), 2);
  EXPECT_EQ(errorOf("trailing", "t,a,b\n0,1,2,\n").column(), 4);
}

TEST(CsvReader, BinaryBytesInAMessageAreEscapedAndUtf8Kept) {
  const std::string message =
      errorOf("binary", std::string("t,a,b\n0,\x01\xff\xc3\xa9x,1\n")).what();
  EXPECT_NE(message.find("'\\x01\\xFF\xc3\xa9x'"), std::string::npos) << message;
  EXPECT_EQ(printable(std::string(100, 'a'), 10), "aaaaaaaaaa...");
  EXPECT_EQ(printable("\xe2\x82"), "\\xE2\\x82");  // a cut-off sequence
}

TEST(CsvReader, MissingEmptyAndDirectory) {
  EXPECT_THROW(CsvReader("/nonexistent/omniloc.csv"), InputError);
  EXPECT_THROW(CsvReader(testing::writeTempFile("blank", "\n# only a comment\n")), InputError);
  EXPECT_THROW(CsvReader(std::filesystem::temp_directory_path().string()), InputError);
}

/// The lowest descriptor free now: a reader that leaves a file open takes it.
int lowestFreeDescriptor() {
  const int fd = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  ::close(fd);
  return fd;
}

TEST(CsvReader, AFileWithoutAHeaderIsClosedWhenTheConstructorThrows) {
  const std::string path = testing::writeTempFile("headerless", "# no header\n\n");
  const int free_before = lowestFreeDescriptor();
  for (int i = 0; i < 100; ++i) {
    EXPECT_THROW(CsvReader{path}, InputError);
  }
  EXPECT_EQ(lowestFreeDescriptor(), free_before);  // found by the odometry_csv fuzz target
}

TEST(CsvReader, ReadCsvGivesTheSameRowsAndLines) {
  const std::string path = testing::writeTempFile("same", "t,a,b\n0,nan,inf\n# x\n2,-inf,4\n");
  const CsvTable table = readCsv(path);
  ASSERT_EQ(table.rows.size(), 2u);
  EXPECT_TRUE(std::isnan(table.rows[0][1]));
  EXPECT_EQ(table.rows[1][1], -INFINITY);
  EXPECT_EQ(table.line_numbers, (std::vector<int>{2, 4}));
}

TEST(SampleReader, ChecksHeaderTimeAndStrictValues) {
  const std::string gyro = testing::writeTempFile("gyro", "t,rate\n0,0.1\n0.01,nan\n0.005,0.2\n");
  GyroReader lenient(gyro);
  std::vector<int> lines;
  const std::vector<GyroSample> all = readAll(lenient, &lines);
  ASSERT_EQ(all.size(), 3u);  // a gyro going back is the estimator's to reject and count
  EXPECT_EQ(lines, (std::vector<int>{2, 3, 4}));
  GyroReader strict(gyro, 0, {.reject_non_finite = true, .time_glitch_lead_s = std::nullopt});
  GyroSample s;
  EXPECT_TRUE(strict.next(s));
  try {
    strict.next(s);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 3);
    EXPECT_EQ(e.field(), "rate");
  }
  TwistReader twist(testing::writeTempFile("twist", "t,vx,vy,omega\n0,1,0,0\n0,1,0,0\n"));
  TwistSample v;
  EXPECT_TRUE(twist.next(v));
  EXPECT_THROW(twist.next(v), InputError);  // the increments' time must increase
  EXPECT_THROW(TrackerReader(testing::writeTempFile("tracker", "t,y,x\n")), InputError);
  try {
    OdometryReader(testing::writeTempFile("odometry", "t,drive_1,steer_1,drive_2,steer_2\n"), 4);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("columns of 2 modules"), std::string::npos) << e.what();
  }
}

TEST(SampleReader, PassesAnIncrementRowStampedFarAheadAsATimeGlitchWhenAsked) {
  // The estimator holds a row stamped more than max_lead ahead and rejects it when the next row
  // goes back to the time line; the reader then lets that row back through, and nothing else.
  const auto read = [](const std::string& name, const std::string& times,
                       std::optional<double> lead) {
    std::string text = "t,vx,vy,omega\n";
    std::istringstream list(times);
    for (std::string t; list >> t;) {
      text += t + ",1,0,0\n";
    }
    TwistReader reader(testing::writeTempFile(name, text), 0,
                       {.reject_non_finite = false, .time_glitch_lead_s = lead});
    return readAll(reader, nullptr).size();
  };
  EXPECT_EQ(read("glitch", "0 0.1 1000.1 0.2 0.3", 0.5), 5u);
  EXPECT_EQ(read("glitch_at_start", "0 1000 0.1 0.2", 0.5), 4u);
  EXPECT_THROW(read("glitch_strict", "0 0.1 1000.1 0.2 0.3", std::nullopt), InputError);
  EXPECT_THROW(read("swapped", "0 0.2 0.1 0.3", 0.5), InputError);         // not far ahead
  EXPECT_THROW(read("two_rows", "0 0.1 1000 1001 0.2", 0.5), InputError);  // not one row alone
  EXPECT_THROW(read("behind", "0 0.1 1000 0.05", 0.5), InputError);  // before the row before it
  EXPECT_THROW(read("same", "0 0.1 1000 1000", 0.5), InputError);
  EXPECT_THROW(read("back_again", "0 0.1 1000 0.2 0.15", 0.5), InputError);
}

}  // namespace omniloc::io
