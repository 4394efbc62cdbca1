// dds/admission.hpp over loopback, domain 229: what a reader's admission lets into its
// history. A pinned robot's samples from a second writer never enter it (a flood of
// 1000 cannot push the pinned writer's one sample out of a keep-last-1 history) and are
// counted per writer; samples of ids the reader may not see make no instance and are
// counted; before a pin every writer of an allowed id is admitted.
#include <gtest/gtest.h>

#include <vector>

#include "dds/admission.hpp"
#include "idl/adapter.hpp"
#include "idl/keys.hpp"
#include "test_support.hpp"

namespace cefc::dds {
namespace {

using namespace std::chrono_literals;
using idl::robot_partition;
using idl::StateReader;
using idl::StateTopic;
using idl::StateWriter;
using test::eventually;
using test::loopback_config;

constexpr int kDomain = 229;

agent::StateSample state(int robot, std::int64_t tick) {
  agent::StateSample s;
  s.robot_id = robot;
  s.tick = tick;
  return s;
}

// The reader's handle of the writer of participant `p`.
InstanceHandle handle_of(const ReaderBase& r, const Participant& p) {
  for (const auto ih : r.matched_publications()) {
    if (const auto info = r.matched_publication(ih); info && info->participant_guid == p.guid()) return ih;
  }
  return 0;
}

TEST(Admission, OnlyThePinnedWriterEntersTheHistoryAndForeignIdsMakeNoInstance) {
  Participant reader_p(kDomain, loopback_config(kDomain));
  Participant a(kDomain, loopback_config(kDomain)), b(kDomain, loopback_config(kDomain));
  Admission gate({1, 3});
  StateTopic topic(reader_p);
  Subscriber sub(reader_p, {robot_partition(1)});
  const Qos qos = Qos().best_effort().keep_last(1).resource_limits(2, 1);
  StateReader reader(sub, gated(gate, topic, idl::state_key()), qos);
  StateTopic ta(a), tb(b);
  Publisher pa(a, {robot_partition(1)}), pb(b, {robot_partition(1)});
  StateWriter wa(pa, ta, Qos().best_effort().keep_last(1)), wb(pb, tb, Qos().best_effort().keep_last(1));
  ASSERT_TRUE(eventually([&] { return handle_of(reader, a) != 0 && handle_of(reader, b) != 0; }));
  const InstanceHandle ha = handle_of(reader, a), hb = handle_of(reader, b);

  // Not pinned: both writers' samples of robot 1 are admitted.
  ASSERT_EQ(wb.write(state(1, 1)), kRetOk);
  agent::StateSample out;
  SampleInfo info;
  ASSERT_TRUE(eventually([&] { return reader.take_one(out, info) == 1; }));
  EXPECT_EQ(info.publication_handle, hb);

  // Pinned to a: a's one sample, then b's flood of 1000 for robot 1; the history holds a's.
  gate.pin(1, ha);
  EXPECT_EQ(gate.pinned(1), ha);
  ASSERT_EQ(wa.write(state(1, 7)), kRetOk);
  for (int j = 0; j < 1000; ++j) wb.write(state(1, 100 + j));
  std::vector<Admission::Drop> drops;
  ASSERT_TRUE(eventually([&] {
    for (const auto& d : gate.take_drops()) drops.push_back(d);
    std::int64_t n = 0;
    for (const auto& d : drops) n += d.count;
    return n == 1000;
  }));
  ASSERT_EQ(drops.size(), 1u);
  EXPECT_EQ(drops[0].writer, hb);
  EXPECT_EQ(drops[0].id, 1);
  ASSERT_EQ(reader.take_one(out, info), 1);
  EXPECT_EQ(out.tick, 7);
  EXPECT_EQ(info.publication_handle, ha);
  EXPECT_EQ(reader.take_one(out, info), 0);

  // Ids the reader may not see: dropped before an instance exists, counted.
  for (int j = 0; j < 1000; ++j) wb.write(state(1000 + j, j));
  std::int64_t foreign = 0;
  ASSERT_TRUE(eventually([&] {
    foreign += gate.take_foreign_ids();
    return foreign == 1000;
  }));
  EXPECT_EQ(reader.take_one(out, info), 0);
  // Robot 3 (allowed, not pinned) still enters.
  ASSERT_EQ(wb.write(state(3, 1)), kRetOk);
  ASSERT_TRUE(eventually([&] { return reader.take_one(out, info) == 1; }));
  EXPECT_EQ(out.robot_id, 3);
  // Unpinned again: b's robot 1 is admitted.
  gate.unpin(1);
  ASSERT_EQ(wb.write(state(1, 2000)), kRetOk);
  ASSERT_TRUE(eventually([&] { return reader.take_one(out, info) == 1; }));
  EXPECT_EQ(out.tick, 2000);
}

TEST(Admission, CountsBeyondSixteenWritersShareOneEntry) {
  Admission gate({1});
  gate.pin(1, 1);
  for (InstanceHandle w = 2; w < 40; ++w) EXPECT_FALSE(gate.admit(1, w));
  EXPECT_TRUE(gate.admit(1, 1));
  EXPECT_FALSE(gate.admit(2, 1));
  const auto drops = gate.take_drops();
  std::int64_t total = 0, shared = 0;
  for (const auto& d : drops) {
    total += d.count;
    if (d.writer == 0) shared = d.count;
  }
  EXPECT_EQ(total, 38);
  EXPECT_EQ(shared, 38 - static_cast<std::int64_t>(Admission::kMaxDropWriters));
  EXPECT_EQ(drops.size(), Admission::kMaxDropWriters + 1);
  EXPECT_EQ(gate.take_foreign_ids(), 1);
  EXPECT_TRUE(gate.take_drops().empty());
  EXPECT_THROW(Admission({-1}), std::invalid_argument);
}

}  // namespace
}  // namespace cefc::dds
