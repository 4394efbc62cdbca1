// core/ is the method itself: Eigen and the standard library only (docs/design.md, "Layers and the dependency rule"). This test
// reads the source tree at test time and fails on any include of DDS, spdlog, yaml-cpp
// or nlohmann/json, any include of another project folder, and any such link in core's
// CMakeLists.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#ifndef CEFC_SOURCE_DIR
#error "CEFC_SOURCE_DIR must name the source tree"
#endif

namespace {

namespace fs = std::filesystem;

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

const std::vector<std::string> kForbidden = {"dds", "spdlog", "yaml", "nlohmann", "json"};

TEST(CoreDependencies, NoMiddlewareLoggingOrFileFormatIncludes) {
  const fs::path core = fs::path(CEFC_SOURCE_DIR) / "core";
  ASSERT_TRUE(fs::is_directory(core)) << core;
  int sources = 0;
  for (const auto& entry : fs::recursive_directory_iterator(core)) {
    const std::string ext = entry.path().extension().string();
    if (!entry.is_regular_file() || (ext != ".hpp" && ext != ".cpp" && ext != ".h")) continue;
    ++sources;
    std::ifstream in(entry.path());
    std::string line;
    for (int number = 1; std::getline(in, line); ++number) {
      const auto hash = line.find_first_not_of(" \t");
      if (hash == std::string::npos || line.compare(hash, 1, "#") != 0) continue;
      const std::string l = lower(line);
      if (l.find("include") == std::string::npos) continue;
      const std::string where = entry.path().string() + ":" + std::to_string(number) + ": " + line;
      for (const auto& word : kForbidden) {
        EXPECT_EQ(l.find(word), std::string::npos) << where;
      }
      // Project headers come from core/ only.
      const auto quote = l.find('"');
      if (quote != std::string::npos) {
        EXPECT_EQ(l.compare(quote + 1, 5, "core/"), 0) << where;
      }
    }
  }
  EXPECT_GE(sources, 10) << "the scan found too few files under " << core;
}

TEST(CoreDependencies, CMakeLinksEigenOnly) {
  std::ifstream in(fs::path(CEFC_SOURCE_DIR) / "core" / "CMakeLists.txt");
  ASSERT_TRUE(in.good());
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const std::string l = lower(line);
    if (l.find("target_link_libraries") == std::string::npos) continue;
    for (const auto& word : {"dds", "spdlog", "yaml", "nlohmann"}) {
      EXPECT_EQ(l.find(word), std::string::npos) << "core/CMakeLists.txt:" << number << ": "
                                                 << line;
    }
  }
}

}  // namespace
