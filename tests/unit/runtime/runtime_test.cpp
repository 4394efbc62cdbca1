// runtime/: the latency statistics the benches compare with ddsperf, and the
// realtime scheduling the agents and the plant ask for. Hand-checked numbers.
#include <sched.h>
#include <unistd.h>

#include <cstdint>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "runtime/percentiles.hpp"
#include "runtime/scheduling.hpp"

namespace cefc::runtime {
namespace {

constexpr std::int64_t kS = 1000000000LL;

TEST(Percentiles, NearestRankOfMicroseconds) {
  std::vector<std::int64_t> ns;
  for (int k = 100; k >= 1; --k) ns.push_back(k * 1000LL);  // 1..100 us, unsorted
  const LatencyPercentiles p = percentiles_us(ns);
  EXPECT_EQ(p.samples, 100u);
  EXPECT_DOUBLE_EQ(p.p50_us, 50.0);  // rank ceil(0.50 * 100) = 50
  EXPECT_DOUBLE_EQ(p.p90_us, 90.0);
  EXPECT_DOUBLE_EQ(p.p99_us, 99.0);
  EXPECT_DOUBLE_EQ(p.max_us, 100.0);
  EXPECT_EQ(percentiles_us({}).samples, 0u);
  EXPECT_DOUBLE_EQ(percentiles_us({7000}).p99_us, 7.0);
}

TEST(PerSecondTail, MedianOfEachSecondsP99WithoutTheFirstSecond) {
  std::vector<std::int64_t> t, ns;
  const auto add = [&](std::int64_t at, std::int64_t us) {
    t.push_back(at);
    ns.push_back(us * 1000);
  };
  add(0, 900000);                                                   // second 0: dropped
  add(kS / 2, 800000);
  for (int k = 1; k <= 100; ++k) add(kS + k * 9000000LL, k);        // second 1: p99 = 99 us
  for (int k = 1; k <= 10; ++k) add(2 * kS + k * 90000000LL, 10 * k);  // second 2: rank 10 -> 100 us
  add(3 * kS + 5, 5);                                               // second 3: 5 us
  PerSecondTail r = per_second_p99_median_us(t, ns);
  EXPECT_EQ(r.seconds, 3u);
  EXPECT_DOUBLE_EQ(r.p99_median_us, 99.0);  // median of {5, 99, 100}
  add(6 * kS, 7);                           // seconds 4 and 5 empty; second 6: ranks of {7, 8}
  add(6 * kS + 1, 8);
  r = per_second_p99_median_us(t, ns);
  EXPECT_EQ(r.seconds, 4u);
  EXPECT_DOUBLE_EQ(r.p99_median_us, 8.0);  // lower median of {5, 8, 99, 100}
  EXPECT_EQ(per_second_p99_median_us({}, {}).seconds, 0u);
  EXPECT_EQ(per_second_p99_median_us({0, 1}, {5}).seconds, 0u);   // sizes differ
  EXPECT_EQ(per_second_p99_median_us({0, 10}, {5, 6}).seconds, 0u);  // all in second 0
}

// realtime.priority: SCHED_FIFO for the creating thread, inherited by the threads it
// starts afterwards (as Cyclone's are); refused with a reason without the privilege.
TEST(FifoScheduling, AppliedToTheThreadAndInheritedOrRefusedWithAReason) {
  std::thread th([] {
    const FifoScheduling none(0);
    EXPECT_FALSE(none.applied);
    EXPECT_TRUE(none.error.empty());
    EXPECT_EQ(sched_getscheduler(0), SCHED_OTHER);
    const FifoScheduling s(3);
    EXPECT_EQ(s.requested, 3);
    if (geteuid() == 0) {
      ASSERT_TRUE(s.applied) << s.error;
      EXPECT_TRUE(s.error.empty());
      EXPECT_EQ(sched_getscheduler(0), SCHED_FIFO);
      sched_param sp{};
      ASSERT_EQ(sched_getparam(0, &sp), 0);
      EXPECT_EQ(sp.sched_priority, 3);
      int child_policy = -1;
      std::thread([&] { child_policy = sched_getscheduler(0); }).join();
      EXPECT_EQ(child_policy, SCHED_FIFO);
    } else {
      EXPECT_FALSE(s.applied);
      EXPECT_NE(s.error.find("SCHED_FIFO, 3"), std::string::npos) << s.error;
    }
  });
  th.join();
  EXPECT_EQ(sched_getscheduler(0), SCHED_OTHER);  // only that thread was changed
}

}  // namespace
}  // namespace cefc::runtime
