// Linked into every agent unit test: the process has no DDS library mapped (the tests
// link the DDS-free cefc_agent only), and no source under agent/ includes anything of
// DDS, logging, JSON or the daemon (agent_dds/).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace {

TEST(AgentLibraryDependencies, NoDdsLibraryInTheProcess) {
  std::ifstream maps("/proc/self/maps");
  ASSERT_TRUE(maps.good());
  std::string line;
  int lines = 0;
  while (std::getline(maps, line)) {
    ++lines;
    EXPECT_EQ(line.find("libddsc"), std::string::npos) << line;
    EXPECT_EQ(line.find("libspdlog"), std::string::npos) << line;
  }
  EXPECT_GT(lines, 0);
}

// agent/ holds the DDS-free library only (the daemon is agent_dds/): every source there.
TEST(AgentLibraryDependencies, LibrarySourcesIncludeNoMiddleware) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(CEFC_SOURCE_DIR) / "agent";
  const std::vector<std::string> forbidden = {"dds", "idl/", "runtime/", "spdlog", "nlohmann",
                                              "io/", "sim/", "yaml"};
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string ext = entry.path().extension().string();
    if (ext != ".hpp" && ext != ".cpp") continue;
    ++files;
    const std::string f = entry.path().filename().string();
    std::ifstream in(entry.path());
    ASSERT_TRUE(in.good()) << f;
    std::string line;
    for (int no = 1; std::getline(in, line); ++no) {
      if (line.rfind("#include", 0) != 0) continue;
      // The bounded latency histogram is plain C++ (no logging, no DDS).
      if (line.find("runtime/latency_histogram.hpp") != std::string::npos) continue;
      for (const auto& w : forbidden) {
        EXPECT_EQ(line.find(w), std::string::npos) << f << ":" << no << ": " << line;
      }
    }
  }
  EXPECT_GE(files, 16);  // the library's sources were found
}

}  // namespace
