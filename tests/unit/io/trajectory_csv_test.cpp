// trajectory.csv: the header, row order, and doubles that read back bit for bit.
#include "io/trajectory_csv.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace cefc::io {
namespace {

namespace fs = std::filesystem;

fs::path temp_file(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("cefc_io_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

std::vector<std::string> lines_of(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(TrajectoryCsv, HeaderAndRowOrder) {
  const fs::path f = temp_file("order.csv");
  {
    TrajectoryCsvWriter w(f);
    for (int k = 0; k < 3; ++k) {
      for (int i = 0; i <= 2; ++i) {
        w.write_row(0.5 * k, i, {1.0 * i, 2.0, 0.0}, core::Vec2(0.25, -0.5), core::LawOutput{});
      }
    }
    EXPECT_EQ(w.rows(), 9);
  }  // the destructor flushes
  const auto lines = lines_of(f);
  ASSERT_EQ(lines.size(), 10u);
  EXPECT_EQ(lines[0], "t,robot,x,y,theta,vx,vy,ex,ey,Ex,Ey,q,V");
  EXPECT_EQ(lines[1], "0,0,0,2,0,0.25,-0.5,0,0,0,0,0,0");
  EXPECT_EQ(lines[6], "0.5,2,2,2,0,0.25,-0.5,0,0,0,0,0,0");
}

TEST(TrajectoryCsv, DoublesRoundTripBitForBit) {
  const std::vector<double> values{0.1, 1.0 / 3.0, -0.0, 1e-300, 5e-324,
                                   std::numeric_limits<double>::max(), 3.141592653589793,
                                   -2.5e-17, 123456789.123456789, std::nextafter(1.0, 2.0),
                                   0.30000000000000004};
  const fs::path f = temp_file("bits.csv");
  {
    TrajectoryCsvWriter w(f);
    for (size_t j = 0; j < values.size(); ++j) {
      const double v = values[j];
      core::LawOutput law;
      law.e = core::Vec2(v, -v);
      law.E = core::Vec2(v / 7.0, v * 3.0);
      law.q = std::fabs(v);
      w.write_row(v, static_cast<int>(j), {v, -v, v / 3.0}, core::Vec2(v * 0.1, -v), law);
    }
    w.flush();
  }
  // Parsed by hand with strtod: every field, bit for bit.
  const auto lines = lines_of(f);
  ASSERT_EQ(lines.size(), values.size() + 1);
  for (size_t j = 0; j < values.size(); ++j) {
    const double v = values[j];
    const double expected[12] = {v, static_cast<double>(j), v, -v, v / 3.0, v * 0.1, -v, v, -v,
                                 v / 7.0, v * 3.0, std::fabs(v)};
    const char* p = lines[j + 1].c_str();
    for (int c = 0; c < 12; ++c) {
      char* end = nullptr;
      const double got = std::strtod(p, &end);
      EXPECT_TRUE(same_bits(got, expected[c])) << "row " << j << " col " << c << ": " << lines[j + 1];
      p = end + 1;
    }
  }
  // And through the reader the tests and tools share.
  const auto rows = read_trajectory_csv(f);
  ASSERT_EQ(rows.size(), values.size());
  EXPECT_TRUE(same_bits(rows[2].pose.x, -0.0));
  EXPECT_TRUE(same_bits(rows[4].E.x(), 5e-324 / 7.0));
  EXPECT_EQ(rows[10].robot, 10);
}

TEST(TrajectoryCsv, ManyRowsCrossTheBuffer) {
  const fs::path f = temp_file("many.csv");
  constexpr int kRows = 40000;  // > 1 MiB of text
  {
    TrajectoryCsvWriter w(f);
    for (int r = 0; r < kRows; ++r) {
      w.write_row(r * 0.01, r % 3, {r / 7.0, r / 11.0, 0}, core::Vec2(r / 13.0, 0), core::LawOutput{});
    }
  }
  const auto rows = read_trajectory_csv(f);
  ASSERT_EQ(rows.size(), static_cast<size_t>(kRows));
  EXPECT_TRUE(same_bits(rows[kRows - 1].pose.x, (kRows - 1) / 7.0));
}

TEST(TrajectoryCsv, ReaderRejectsAWrongHeader) {
  const fs::path f = temp_file("bad.csv");
  std::ofstream(f) << "t,x\n1,2\n";
  EXPECT_THROW((void)read_trajectory_csv(f), std::runtime_error);
}

// A killed writer's file: the last row without its newline is dropped only when asked
// (a restarted agent's earlier incarnation); otherwise it is an error naming the line.
TEST(TrajectoryCsv, TornLastRowDroppedOnlyWhenAsked) {
  const fs::path f = temp_file("torn.csv");
  {
    TrajectoryCsvWriter w(f.string());
    w.write_row(0.5, 2, {1.0, 2.0, 0}, core::Vec2(0.25, 0), core::LawOutput{});
    w.write_row(1.0, 2, {1.5, 2.0, 0}, core::Vec2(0.25, 0), core::LawOutput{});
  }
  std::string text;
  {
    std::ifstream in(f);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  std::ofstream(f, std::ios::trunc) << text.substr(0, text.size() - 9);  // the second row cut short
  EXPECT_THROW((void)read_trajectory_csv(f), std::runtime_error);
  const auto rows = read_trajectory_csv(f, TornTail::kDrop);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].t, 0.5);
  std::ofstream(f, std::ios::trunc) << "";  // killed before the header was flushed
  EXPECT_TRUE(read_trajectory_csv(f, TornTail::kDrop).empty());
  EXPECT_THROW((void)read_trajectory_csv(f), std::runtime_error);
}

TEST(TrajectoryCsv, UnwritablePathThrows) {
  EXPECT_THROW(TrajectoryCsvWriter("/nonexistent/dir/t.csv"), std::runtime_error);
}

}  // namespace
}  // namespace cefc::io
