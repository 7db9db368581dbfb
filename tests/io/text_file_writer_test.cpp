#include "omniloc/io/text_file_writer.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>

#include "omniloc/io/csv_reader.hpp"
#include "omniloc/io/estimate_writer.hpp"

namespace omniloc::io {

namespace {

std::filesystem::path tempPath(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("omniloc_writer_" + std::to_string(::getpid()) + "_" + name);
}

std::string contents(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST(TextFileWriter, NumbersReadBackExactlyAcrossManyBlocks) {
  const auto path = tempPath("numbers.csv");
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  std::vector<double> values;
  for (int k = 0; k < 30'000; ++k) {  // about 700 KB: many 64 KiB blocks
    values.push_back(normal(rng) * std::pow(10.0, static_cast<int>(rng() % 40) - 20));
  }
  values.insert(
      values.end(),
      {0.0, -0.0, std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
       std::numeric_limits<double>::denorm_min(), std::numeric_limits<double>::max()});
  {
    TextFileWriter out(path.string());
    out.text("v\n");
    for (double v : values) {
      out.row({v});
    }
    out.row({std::nan("")});
    out.commit();
  }
  CsvReader in(path.string());
  std::array<double, 1> v{};
  for (double expected : values) {
    ASSERT_TRUE(in.next(v));
    ASSERT_EQ(v[0], expected);
    ASSERT_EQ(std::signbit(v[0]), std::signbit(expected));
  }
  ASSERT_TRUE(in.next(v));
  EXPECT_TRUE(std::isnan(v[0]));
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".tmp"));
}

TEST(TextFileWriter, WithoutCommitNothingIsReplaced) {
  const auto path = tempPath("kept.txt");
  std::ofstream(path) << "earlier\n";
  {
    TextFileWriter out(path.string());
    out.text("half a file");
  }  // an exception on the way: no commit
  EXPECT_EQ(contents(path), "earlier\n");
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".tmp"));
  EXPECT_THROW(TextFileWriter((tempPath("no_such_dir") / "x.txt").string()), std::runtime_error);
}

TEST(EstimateWriter, CsvAndTumRows) {
  const auto csv = tempPath("estimate.csv");
  const auto tum = tempPath("estimate.tum");
  EstimateRow row{1.5, Pose2(1, 2, M_PI / 2), Eigen::Matrix3d::Identity() * 0.25};
  row.covariance(0, 1) = row.covariance(1, 0) = 0.125;
  for (const auto& [path, format] :
       {std::pair{csv, EstimateFormat::kCsv}, std::pair{tum, EstimateFormat::kTum}}) {
    EstimateWriter out(path.string(), format);
    out.write(row);
    EXPECT_EQ(out.rows(), 1u);
    out.commit();
  }
  EXPECT_EQ(contents(csv),
            "t,x,y,psi,cov_xx,cov_xy,cov_xpsi,cov_yy,cov_ypsi,cov_psipsi\n"
            "1.5,1,2,1.5707963267948966,0.25,0.125,0,0.25,0,0.25\n");
  EXPECT_EQ(contents(tum).rfind("# t tx ty tz qx qy qz qw\n1.5 1 2 0 0 0 0.7071067811865", 0), 0u);
}

}  // namespace omniloc::io
