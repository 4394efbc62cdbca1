// runtime::ProcessSupervisor: respawn of an ended child (cefc run --supervise restart):
// same name and argv, a new pid, the log appended after a marker line, the ended
// incarnation's exit kept in `earlier`; refused while the child runs.
#include "runtime/supervisor.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>

namespace cefc::runtime {
namespace {

namespace fs = std::filesystem;
using std::chrono::milliseconds;

std::string text_of(const fs::path& f) {
  std::ifstream in(f);
  return {std::istreambuf_iterator<char>(in), {}};
}

TEST(ProcessSupervisor, RespawnKeepsTheChildAndAppendsItsLog) {
  const fs::path dir = fs::temp_directory_path() / ("cefc_supervisor_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path log = dir / "child.log";
  ProcessSupervisor sup;
  const size_t c = sup.spawn("agent_2", {"/bin/sh", "-c", "echo incarnation $$; exit 3"}, log);
  ASSERT_TRUE(sup.wait(c, milliseconds(5000)));
  const pid_t first = sup.child(c).pid;
  EXPECT_EQ(sup.child(c).exit->code, 3);
  EXPECT_TRUE(sup.child(c).earlier.empty());

  sup.respawn(c, "restart 1 by the test");
  EXPECT_TRUE(sup.child(c).running());
  EXPECT_NE(sup.child(c).pid, first);
  ASSERT_EQ(sup.child(c).earlier.size(), 1u);
  EXPECT_EQ(sup.child(c).earlier[0].code, 3);
  EXPECT_EQ(sup.child(c).name, "agent_2");
  ASSERT_TRUE(sup.wait(c, milliseconds(5000)));
  EXPECT_EQ(sup.children().size(), 1u);

  const std::string t = text_of(log);
  EXPECT_NE(t.find("incarnation " + std::to_string(first) + "\n--- restart 1 by the test ---\nincarnation "),
            std::string::npos)
      << t;

  const size_t sleeper = sup.spawn("sleeper", {"/bin/sleep", "30"}, dir / "sleeper.log");
  EXPECT_THROW(sup.respawn(sleeper, "not allowed"), std::logic_error);
  sup.stop(sleeper, milliseconds(1000));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cefc::runtime
