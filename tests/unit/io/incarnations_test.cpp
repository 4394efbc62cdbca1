// io/incarnations.hpp: a restarted agent's earlier records are moved aside, never lost.
#include "io/incarnations.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

namespace cefc::io {
namespace {

namespace fs = std::filesystem;

struct Dir {
  fs::path p = fs::temp_directory_path() / ("cefc_incarnations_" + std::to_string(::getpid()));
  Dir() {
    fs::remove_all(p);
    fs::create_directories(p);
  }
  ~Dir() { fs::remove_all(p); }
};

void put(const fs::path& f, const std::string& text) { std::ofstream(f) << text; }
std::string text(const fs::path& f) {
  std::ifstream in(f);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(Incarnations, Names) {
  EXPECT_EQ(incarnation_file("robot_2.csv", 1), "robot_2.run1.csv");
  EXPECT_EQ(incarnation_file("agent_12.json", 3), "agent_12.run3.json");
}

TEST(Incarnations, NothingThereMovesNothing) {
  Dir d;
  EXPECT_EQ(set_aside_earlier(d.p, 2), 0);
  EXPECT_TRUE(fs::is_empty(d.p));
}

TEST(Incarnations, ATornCsvOfAKilledAgentBecomesRunOneThenRunTwo) {
  Dir d;
  put(d.p / "robot_2.csv", "t,robot\n0.02,2\n0.0");  // killed mid-row: no agent_2.json
  put(d.p / "robot_1.csv", "robot 1's");              // another robot's: untouched
  EXPECT_EQ(set_aside_earlier(d.p, 2), 1);
  EXPECT_FALSE(fs::exists(d.p / "robot_2.csv"));
  EXPECT_EQ(text(d.p / "robot_2.run1.csv"), "t,robot\n0.02,2\n0.0");
  EXPECT_EQ(text(d.p / "robot_1.csv"), "robot 1's");
  // The second incarnation ended cleanly (both files); the third start keeps it as run2.
  put(d.p / "robot_2.csv", "second");
  put(d.p / "agent_2.json", "{}");
  EXPECT_EQ(set_aside_earlier(d.p, 2), 2);
  EXPECT_EQ(text(d.p / "robot_2.run1.csv"), "t,robot\n0.02,2\n0.0");
  EXPECT_EQ(text(d.p / "robot_2.run2.csv"), "second");
  EXPECT_EQ(text(d.p / "agent_2.run2.json"), "{}");
  EXPECT_FALSE(fs::exists(d.p / "agent_2.run1.json"));
}

TEST(Incarnations, AGapInTheNumbersIsNotReused) {
  Dir d;  // run1's json only (its csv was removed by hand): k = 2, nothing overwritten
  put(d.p / "agent_3.run1.json", "one");
  put(d.p / "agent_3.json", "two");
  EXPECT_EQ(set_aside_earlier(d.p, 3), 2);
  EXPECT_EQ(text(d.p / "agent_3.run1.json"), "one");
  EXPECT_EQ(text(d.p / "agent_3.run2.json"), "two");
}

}  // namespace
}  // namespace cefc::io
