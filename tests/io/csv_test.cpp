#include "omniloc/io/csv.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "omniloc/io/input_error.hpp"
#include "support/temp_path.hpp"

namespace omniloc::io {

namespace {

/// Expects readCsv (and the checks) to throw an InputError at line/column naming the field.
void expectError(const std::string& text, int line, int column, const std::string& field) {
  const std::string path =
      testing::writeTempFile(std::to_string(line) + "_" + std::to_string(column), text);
  try {
    const CsvTable t = readCsv(path);
    requireHeader(t, {"t", "a", "b"});
    requireIncreasingTime(t);
    FAIL() << "expected an error for:\n" << text;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.column(), column) << e.what();
    EXPECT_EQ(e.field(), field) << e.what();
    EXPECT_NE(std::string(e.what()).find(path + ":" + std::to_string(line)), std::string::npos);
  }
}

}  // namespace

TEST(Csv, ReadsNumbersSkippingBlankAndCommentLines) {
  const CsvTable t =
      readCsv(testing::writeTempFile("ok", "t,a,b\n# note\n0,1.5,-2e-3\n\n1, 2 ,+3\n"));
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_DOUBLE_EQ(t.rows[1][1], 2.0);
  EXPECT_EQ(t.line_numbers[1], 5);
}

TEST(Csv, NonFiniteValuesAreReadForTheCallerToReject) {
  const CsvTable t = readCsv(testing::writeTempFile("nan", "t,a,b\n0,nan,inf\n"));
  EXPECT_TRUE(std::isnan(t.rows[0][1]));
  EXPECT_TRUE(std::isinf(t.rows[0][2]));
}

TEST(Csv, ErrorsNameFileLineColumnAndField) {
  expectError("t,a,b\n0,1,2\n1,2\n", 3, 3, "b");               // short row
  expectError("t,a,b\n0,1,2,3\n", 2, 4, "");                   // long row
  expectError("t,a,b\n0,x1,2\n", 2, 2, "a");                   // not a number
  expectError("t,a,b\n0,,2\n", 2, 2, "a");                     // empty field
  expectError("t,a\n0,1\n", 1, 3, "b");                        // missing column
  expectError("t,a,c\n0,1,2\n", 1, 3, "b");                    // wrong column
  expectError("# run 7\n\nt,a,c\n0,1,2\n", 3, 3, "b");         // header after comments
  expectError("# run 7\nt,a,b,d\n0,1,2,3\n", 2, 4, "d");       // extra column
  expectError("t,a,b\n0,1,2\n0.5,1,2\n0.4,1,2\n", 4, 1, "t");  // time backwards
  expectError("t,a,b\n0,1,2\n0,1,2\n", 3, 1, "t");             // duplicate time
}

TEST(Csv, MissingAndEmptyFiles) {
  EXPECT_THROW(readCsv("/nonexistent/omniloc.csv"), InputError);
  EXPECT_THROW(readCsv(testing::writeTempFile("empty", "")), InputError);
}

TEST(Csv, FormatNumberRoundTrips) {
  for (double v : {0.1, 1.0 / 3.0, -2.5e-300, 123456789.123}) {
    EXPECT_EQ(std::stod(formatNumber(v)), v);
  }
}

TEST(Csv, AtomicWriteLeavesNoTemporary) {
  const auto path = (omniloc::testing::tempPath("atomic.txt")).string();
  writeFileAtomically(path, "hello\n");
  EXPECT_TRUE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  EXPECT_THROW(writeFileAtomically("/nonexistent/dir/x.csv", "x"), std::runtime_error);
}

TEST(Csv, NumbersForReadingHaveFourSignificantDigits) {
  EXPECT_EQ(formatForReading(-152.36009846646942), "-152.4");
  EXPECT_EQ(formatForReading(0.00013470096580377866), "0.0001347");
  EXPECT_EQ(formatForReading(20.0), "20");
  EXPECT_EQ(formatNumber(0.1), "0.1");  // files keep every digit: the shortest round trip
}

}  // namespace omniloc::io
