// Readiness over DDS (idl/ready.hpp) on loopback, domain 228: announcements made before a
// reader exists still reach it (transient-local), the watch reports exactly who is
// missing, and an announcement ends with its owner.
#include <gtest/gtest.h>

#include <vector>

#include "idl/ready.hpp"
#include "test_support.hpp"

namespace cefc::idl {
namespace {

using dds::Participant;
using dds::test::eventually;
using dds::test::loopback_config;

TEST(Ready, LateReaderSeesEarlierAnnouncementsAndNamesTheMissing) {
  constexpr int kDomain = 228;
  Participant announcer(kDomain, loopback_config(kDomain));
  auto a1 = announce_ready(announcer, ReadyRole::kAgent, 1);
  auto a2 = announce_ready(announcer, ReadyRole::kAgent, 2);
  {
    Participant reader(kDomain, loopback_config(kDomain));
    ReadyWatch w(reader);
    ASSERT_TRUE(eventually([&] {
      w.poll();
      return w.agent_ready(1) && w.agent_ready(2);
    }));
    EXPECT_FALSE(w.plant_ready());
    EXPECT_EQ(w.missing_agents(3), std::vector<int>{3});
    EXPECT_EQ(w.missing_agents(std::vector<int>{2, 3, 5}), (std::vector<int>{3, 5}));
    auto p = announce_ready(announcer, ReadyRole::kPlant, 0);
    auto a3 = announce_ready(announcer, ReadyRole::kAgent, 3);
    ASSERT_TRUE(eventually([&] {
      w.poll();
      return w.plant_ready() && w.missing_agents(3).empty();
    }));
    EXPECT_EQ(w.poll(), 0);  // nothing new: every announcement counted once
  }
}

TEST(Ready, NoAnnouncementNoReadiness) {
  constexpr int kDomain = 228;
  Participant reader(kDomain, loopback_config(kDomain));
  ReadyWatch w(reader);
  // The previous test's writers are gone with their participant: nothing is left.
  EXPECT_FALSE(eventually([&] {
    w.poll();
    return w.plant_ready() || w.agent_ready(1);
  }, std::chrono::milliseconds(300)));
  EXPECT_EQ(w.missing_agents(2), (std::vector<int>{1, 2}));
}

}  // namespace
}  // namespace cefc::idl
