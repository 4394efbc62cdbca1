#include "netem/dist_tables.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace cefc::netem {
namespace {

const char* kTcLib = "/usr/lib/x86_64-linux-gnu/tc";

std::vector<int> read_dist(const std::string& path) {
  std::ifstream in(path);
  std::vector<int> v;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    int x;
    while (ls >> x) v.push_back(x);
  }
  return v;
}

void expect_matches_file(Distribution d, const std::string& name) {
  const std::string path = std::string(kTcLib) + "/" + name + ".dist";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not installed (iproute2)";
  const std::vector<int> file = read_dist(path);
  const auto& table = distribution_table(d);
  ASSERT_EQ(file.size(), kDistTableSize);
  ASSERT_EQ(table.size(), kDistTableSize);
  int mismatches = 0;
  for (std::size_t i = 0; i < kDistTableSize; ++i) {
    if (table[i] != file[i] && ++mismatches <= 5)
      ADD_FAILURE() << name << "[" << i << "] = " << table[i] << ", file has " << file[i];
  }
  EXPECT_EQ(mismatches, 0);
}

TEST(DistTables, NormalMatchesIproute2) { expect_matches_file(Distribution::kNormal, "normal"); }
TEST(DistTables, ParetoMatchesIproute2) { expect_matches_file(Distribution::kPareto, "pareto"); }
TEST(DistTables, ParetoNormalMatchesIproute2) {
  expect_matches_file(Distribution::kParetoNormal, "paretonormal");
}

TEST(DistTables, ShapeWithoutTheFiles) {
  EXPECT_TRUE(distribution_table(Distribution::kUniform).empty());
  const auto& n = distribution_table(Distribution::kNormal);
  double mean = 0.0, var = 0.0;
  for (auto v : n) mean += v;
  mean /= static_cast<double>(n.size());
  for (auto v : n) var += (v - mean) * (v - mean);
  var /= static_cast<double>(n.size());
  // N(0,1) * 8192, clipped to int16 (|x| < 4): mean 0, std just under 8192.
  EXPECT_NEAR(mean / 8192.0, 0.0, 0.01);
  EXPECT_NEAR(std::sqrt(var) / 8192.0, 1.0, 0.02);
  // The inverse CDF is non-decreasing.
  for (const auto* t : {&n, &distribution_table(Distribution::kPareto),
                        &distribution_table(Distribution::kParetoNormal)})
    for (std::size_t i = 1; i < t->size(); ++i) ASSERT_LE((*t)[i - 1], (*t)[i]) << i;
  // Pareto a = 3 shifted by its mean 1.5 and scaled 4/3: first entry (1 - 1.5) * 4/3 * 8192.
  EXPECT_EQ(distribution_table(Distribution::kPareto).front(), -5461);
  EXPECT_EQ(distribution_table(Distribution::kPareto).back(), 32767);
}

}  // namespace
}  // namespace cefc::netem
