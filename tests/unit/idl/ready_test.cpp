// Readiness over DDS (idl/ready.hpp) on loopback, domain 228: announcements made before a
// reader exists still reach it (transient-local), the watch reports exactly who is
// missing, a plant is ready only once it started, every announcer is known by its
// participant with its method hash, an announcement ends with its owner, and keys
// outside the run (another role, an id beyond n) never enter the watch.
#include <gtest/gtest.h>

#include <vector>

#include "idl/ready.hpp"
#include "test_support.hpp"

namespace cefc::idl {
namespace {

using dds::Participant;
using dds::test::eventually;
using dds::test::loopback_config;

constexpr int kDomain = 228;

TEST(Ready, LateReaderSeesEarlierAnnouncementsAndNamesTheMissing) {
  Participant announcer(kDomain, loopback_config(kDomain));
  auto a1 = announce_ready(announcer, ReadyRole::kAgent, {1}, 0x1111);
  auto a2 = announce_ready(announcer, ReadyRole::kAgent, {2}, 0x1111);
  {
    Participant reader(kDomain, loopback_config(kDomain));
    ReadyWatch w(reader, 5);
    ASSERT_TRUE(eventually([&] {
      w.poll();
      return w.agent_ready(1) && w.agent_ready(2);
    }));
    EXPECT_FALSE(w.plant_ready());
    EXPECT_EQ(w.missing_agents(3), std::vector<int>{3});
    EXPECT_EQ(w.missing_agents(std::vector<int>{2, 3, 5}), (std::vector<int>{3, 5}));
    // A plant that exists but waits for its agents is not ready; once it starts it is.
    auto p = announce_ready(announcer, ReadyRole::kPlant, {0, 1, 2, 3}, 0x1111, false);
    auto a3 = announce_ready(announcer, ReadyRole::kAgent, {3}, 0x2222);
    ASSERT_TRUE(eventually([&] {
      w.poll();
      return w.announcers(ReadyRole::kPlant, 3).size() == 1 && w.missing_agents(3).empty();
    }));
    EXPECT_FALSE(w.plant_ready());
    p->start();
    ASSERT_TRUE(eventually([&] {
      w.poll();
      return w.plant_ready();
    }));
    EXPECT_EQ(w.poll(), 0);  // nothing new: every announcement counted once
    EXPECT_TRUE(w.all_heard());  // every matched announcement writer has been read
    // Who announced, with what: the announcer's participant and each one's hash.
    const auto who = w.announcers(ReadyRole::kAgent, 3);
    ASSERT_EQ(who.size(), 1u);
    EXPECT_EQ(who[0].participant, announcer.guid());
    EXPECT_EQ(who[0].method_hash, 0x2222u);
    EXPECT_TRUE(w.announced(announcer.guid(), ReadyRole::kAgent, 1));
    EXPECT_FALSE(w.announced(reader.guid(), ReadyRole::kAgent, 1));
    EXPECT_EQ(w.announcers(ReadyRole::kPlant, 2).at(0).method_hash, 0x1111u);
  }
}

// Two participants announcing one robot are two announcers; when one ends, one is left.
TEST(Ready, TwoAnnouncersOfOneRobotAreBothSeenUntilOneEnds) {
  Participant reader(kDomain, loopback_config(kDomain));
  ReadyWatch w(reader, 3);
  Participant first(kDomain, loopback_config(kDomain));
  auto a = announce_ready(first, ReadyRole::kAgent, {2}, 7);
  {
    Participant second(kDomain, loopback_config(kDomain));
    auto b = announce_ready(second, ReadyRole::kAgent, {2}, 8);
    ASSERT_TRUE(eventually([&] {
      w.poll();
      return w.announcers(ReadyRole::kAgent, 2).size() == 2;
    }));
  }
  ASSERT_TRUE(eventually([&] {
    w.poll();
    return w.announcers(ReadyRole::kAgent, 2).size() == 1;
  }));
  EXPECT_EQ(w.announcers(ReadyRole::kAgent, 2).at(0).participant, first.guid());
  EXPECT_EQ(w.announcers(ReadyRole::kAgent, 2).at(0).method_hash, 7u);
}

// Ids beyond the run's n and agents 0 are dropped before they enter the reader.
TEST(Ready, AnnouncementsOutsideTheRunAreDroppedAndCounted) {
  Participant reader(kDomain, loopback_config(kDomain));
  ReadyWatch w(reader, 2);
  Participant other(kDomain, loopback_config(kDomain));
  auto far = announce_ready(other, ReadyRole::kAgent, {3, 99, 100000, 0}, 1);
  auto ok = announce_ready(other, ReadyRole::kAgent, {2}, 1);
  ASSERT_TRUE(eventually([&] {
    w.poll();
    return w.agent_ready(2) && w.foreign_announcements() >= 4;
  }));
  EXPECT_FALSE(w.agent_ready(3));
  EXPECT_FALSE(w.agent_ready(0));
  EXPECT_EQ(w.foreign_announcements(), 4);
}

TEST(Ready, NoAnnouncementNoReadiness) {
  Participant reader(kDomain, loopback_config(kDomain));
  ReadyWatch w(reader, 2);
  // The previous tests' writers are gone with their participants: nothing is left.
  EXPECT_FALSE(eventually([&] {
    w.poll();
    return w.plant_ready() || w.agent_ready(1) || w.agent_ready(2);
  }, std::chrono::milliseconds(300)));
  EXPECT_EQ(w.missing_agents(2), (std::vector<int>{1, 2}));
}

}  // namespace
}  // namespace cefc::idl
