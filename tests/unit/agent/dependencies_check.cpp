// Linked into every agent unit test: the process has no DDS library mapped (the tests
// link the DDS-free cefc_agent only), and cefc_agent's sources include nothing of DDS,
// logging, JSON or the daemon.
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

TEST(AgentLibraryDependencies, LibrarySourcesIncludeNoMiddleware) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(CEFC_SOURCE_DIR) / "agent";
  const std::vector<std::string> lib = {
      "samples.hpp", "transport.hpp", "transport.cpp", "diagnostics.hpp",
      "neighbour_tracker.hpp", "neighbour_tracker.cpp", "chain_follower.hpp",
      "chain_follower.cpp", "loop_shell.hpp", "loop_shell.cpp", "lockstep_driver.hpp", "lockstep_driver.cpp",
      "realtime_loop.hpp", "realtime_loop.cpp", "in_memory_transport.hpp",
      "in_memory_transport.cpp"};
  const std::vector<std::string> forbidden = {"dds", "idl/", "runtime/", "spdlog", "nlohmann",
                                              "io/", "sim/", "yaml"};
  for (const auto& f : lib) {
    std::ifstream in(dir / f);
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
}

}  // namespace
