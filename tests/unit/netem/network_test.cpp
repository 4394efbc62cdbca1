#include "netem/network.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "netem/delivery_queue.hpp"

namespace cefc::netem {
namespace {

std::string error_of(const NetworkConfig& c, int n) {
  try {
    Network net(c, n);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "<no error>";
}

TEST(DelaySteps, CeilWithTolerance) {
  const double dt = 0.02;
  EXPECT_EQ(delay_steps(0.0, dt), 0);
  EXPECT_EQ(delay_steps(0.001, dt), 1);   // arrives between steps: read at the next one
  EXPECT_EQ(delay_steps(0.02, dt), 1);
  EXPECT_EQ(delay_steps(0.04, dt), 2);    // 0.04 / 0.02 is 2 exactly, not 3
  EXPECT_EQ(delay_steps(0.05, dt), 3);
  EXPECT_EQ(delay_steps(0.1, dt), 5);
  EXPECT_EQ(delay_steps(0.06, 0.02), 3);  // 0.06 / 0.02 = 2.9999999999999996
  EXPECT_EQ(delay_steps(-1.0, dt), 0);
}

TEST(LinkKey, ParseAndValidate) {
  EXPECT_EQ(parse_link_key("2->1", 4), (std::pair<int, int>{2, 1}));
  EXPECT_EQ(parse_link_key("0->1", 4), (std::pair<int, int>{0, 1}));
  EXPECT_EQ(link_key(3, 4), "3->4");
  auto err = [](const char* k) {
    try {
      parse_link_key(k, 4);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("<no error>");
  };
  EXPECT_EQ(err("2-1"), "link \"2-1\": expected \"from->to\" such as \"2->1\"");
  EXPECT_EQ(err("a->b"), "link \"a->b\": expected \"from->to\" such as \"2->1\"");
  EXPECT_EQ(err("2 -> 1"), "link \"2 -> 1\": expected \"from->to\" such as \"2->1\"");
  EXPECT_EQ(err("3->1"),
            "link \"3->1\": robots 3 and 1 are not chain neighbours (|from - to| must be 1)");
  EXPECT_EQ(err("5->4"), "link \"5->4\": robot 5 does not exist (robots are 0..4)");
  EXPECT_EQ(err("1->1"),
            "link \"1->1\": robots 1 and 1 are not chain neighbours (|from - to| must be 1)");
}

TEST(Network, ConfigErrorsNameTheField) {
  NetworkConfig c;
  c.links["2-1"] = "loss 1%";
  EXPECT_EQ(error_of(c, 3),
            "network config: links: link \"2-1\": expected \"from->to\" such as \"2->1\"");
  c.links.clear();
  c.links["2->1"] = "loss 1%%";
  EXPECT_EQ(error_of(c, 3),
            "network config: links[\"2->1\"]: netem spec \"loss 1%%\": token 2 \"1%%\": expected "
            "a probability such as 1%");
  c.links.clear();
  c.default_spec = "delay 5xs";
  EXPECT_EQ(error_of(c, 3),
            "network config: default_spec: netem spec \"delay 5xs\": token 2 \"5xs\": expected a "
            "time such as 50ms");
  c.default_spec = "";
  c.windows.push_back({5.0, 2.0, {"all"}, "loss 100%"});
  EXPECT_EQ(error_of(c, 3),
            "network config: windows[0]: from_s = 5.000000, to_s = 2.000000: expected finite "
            "times with from_s < to_s");
  c.windows = {{1.0, 2.0, {"0->2"}, "loss 100%"}};
  EXPECT_EQ(error_of(c, 3),
            "network config: windows[0].links: link \"0->2\": robots 0 and 2 are not chain "
            "neighbours (|from - to| must be 1)");
}

TEST(Network, SpecInForce) {
  NetworkConfig c;
  c.default_spec = "delay 10ms";
  c.links["2->1"] = "loss 30%";
  c.windows.push_back({1.0, 2.0, {"all"}, "loss 100%"});
  c.windows.push_back({1.5, 3.0, {"1->2", "3->2"}, "delay 200ms"});
  Network net(c, 3);
  EXPECT_EQ(net.spec_at(1, 2, 0.0).text, "delay 10ms");
  EXPECT_EQ(net.spec_at(2, 1, 0.0).text, "loss 30%");
  EXPECT_EQ(net.spec_at(2, 1, 1.0).text, "loss 100%");   // [from, to): from included
  EXPECT_EQ(net.spec_at(2, 1, 2.0).text, "loss 30%");    // to excluded
  EXPECT_EQ(net.spec_at(1, 2, 1.7).text, "delay 200ms");  // the later window wins
  EXPECT_EQ(net.spec_at(2, 1, 1.7).text, "loss 100%");
  EXPECT_EQ(net.spec_at(3, 2, 2.5).text, "delay 200ms");
  EXPECT_EQ(net.spec_at(0, 1, 2.5).text, "delay 10ms");
}

TEST(Network, LinksCountersAndWindowSwitch) {
  NetworkConfig c;
  c.seed = 42;
  c.windows.push_back({1.0, 2.0, {"1->2"}, "loss 100%"});
  Network net(c, 3);
  const auto links = net.links();
  ASSERT_EQ(links.size(), 6u);  // 0<->1, 1<->2, 2<->3
  EXPECT_EQ(links.front(), (std::pair<int, int>{0, 1}));
  EXPECT_THROW(net.decide(0, 2, 0.0, 100), std::out_of_range);
  int delivered = 0;
  for (int k = 0; k < 300; ++k) {
    const double t = k * 0.01;
    delivered += static_cast<int>(net.decide(1, 2, t, 100).size());
    net.decide(2, 1, t, 100);
  }
  EXPECT_EQ(delivered, 200);  // the 100 packets in [1, 2) are lost
  const auto counters = net.counters();
  ASSERT_EQ(counters.size(), 6u);
  EXPECT_EQ(counters.at("1->2").sent, 300u);
  EXPECT_EQ(counters.at("1->2").dropped, 100u);
  EXPECT_EQ(counters.at("2->1").dropped, 0u);
  EXPECT_EQ(counters.at("0->1").sent, 0u);
  const std::string json = counters_to_json(counters);
  EXPECT_NE(json.find("\"1->2\": {\"sent\": 300, \"delivered\": 200, \"dropped\": 100"),
            std::string::npos)
      << json;
}

TEST(Network, SameSeedSameRunDifferentLinksDiffer) {
  NetworkConfig c;
  c.seed = 9;
  c.default_spec = "loss 50%";
  Network a(c, 2), b(c, 2);
  std::string sa, sb, s21;
  for (int i = 0; i < 200; ++i) {
    sa += a.decide(1, 2, i * 0.01, 100).dropped() ? '1' : '0';
    sb += b.decide(1, 2, i * 0.01, 100).dropped() ? '1' : '0';
    s21 += a.decide(2, 1, i * 0.01, 100).dropped() ? '1' : '0';
  }
  EXPECT_EQ(sa, sb);
  EXPECT_NE(sa, s21);
}

TEST(DeliveryQueue, LockstepStepsAndOrder) {
  // delay 50 ms at dt = 20 ms: published at step k, usable from step k + 3.
  LinkModel m(parse_spec("delay 50ms"), 1, 1, 2);
  DeliveryQueue<int> q;
  const double dt = 0.02;
  for (int k = 0; k < 10; ++k) {
    q.push_step(m, k, k, dt, 100);
    const auto ready = q.pop_ready_step(k);
    if (k < 3) {
      EXPECT_TRUE(ready.empty()) << k;
    } else {
      ASSERT_EQ(ready.size(), 1u) << k;
      EXPECT_EQ(ready[0], k - 3);
    }
  }
  EXPECT_THROW(q.push(0, m.decide(1.0, 100)), std::logic_error);
}

TEST(DeliveryQueue, NoImpairmentSameStep) {
  LinkModel m(parse_spec(""), 1, 1, 2);
  DeliveryQueue<int> q;
  q.push_step(m, 7, 4, 0.02, 100);
  EXPECT_EQ(q.pop_ready_step(4), std::vector<int>{7});
}

TEST(DeliveryQueue, SecondsReleaseOrderWithJitterAndDuplicates) {
  LinkModel m(parse_spec("delay 30ms 20ms duplicate 20%"), 3, 1, 2);
  DeliveryQueue<int> q;
  std::size_t pushed = 0;
  for (int i = 0; i < 1000; ++i) pushed += q.push(m, i, i * 1e-3, 100).size();
  EXPECT_EQ(pushed, m.counters().delivered);
  double last = -1.0;
  std::size_t popped = 0;
  bool out_of_order = false;
  int prev = -1;
  for (double t = 0.0; t < 1.1; t += 1e-3) {
    while (!q.empty() && q.top().release_s <= t) {
      const double rel = q.top().release_s;
      const auto got = q.pop_ready(rel);
      ASSERT_FALSE(got.empty());
      EXPECT_GE(rel, last);
      last = rel;
      for (int v : got) {
        out_of_order |= v < prev;
        prev = v;
        ++popped;
      }
    }
  }
  EXPECT_EQ(popped, pushed);
  EXPECT_TRUE(out_of_order);  // jitter alone reorders, as in netem's tfifo
}

}  // namespace
}  // namespace cefc::netem

namespace cefc::netem {
namespace {

TEST(LockstepReceiver, HoldsTheFreshestSample) {
  // delay 30 ms 20 ms at dt = 20 ms: copies arrive 1..3 steps late and out of order; the
  // receiver never goes back to an older step, and two receivers built alike agree.
  NetworkConfig c;
  c.seed = 5;
  c.default_spec = "delay 30ms 20ms loss 20% duplicate 10%";
  Network a(c, 2), b(c, 2);
  LockstepReceiver<int> ra(1, 2), rb(1, 2);
  std::int64_t last = -1;
  int empty_steps = 0;
  for (int k = 0; k < 2000; ++k) {
    const auto& ha = ra.step(a, k, 0.02, 10 * k, 100);
    const auto& hb = rb.step(b, k, 0.02, 10 * k, 100);
    ASSERT_EQ(ha, hb);
    if (!ha) {
      ++empty_steps;
      continue;
    }
    EXPECT_GE(ra.held_step(), last);
    EXPECT_LE(ra.held_step(), k - 1);  // at least 10 ms late: never the same step
    EXPECT_EQ(*ha, 10 * ra.held_step());
    last = ra.held_step();
  }
  EXPECT_LT(empty_steps, 10);
}

TEST(LinkModel, TimeGoingBackIsClamped) {
  LinkModel m(parse_spec("delay 10ms"), 1, 1, 2);
  EXPECT_EQ(m.decide(1.0, 100)[0].release_ns, 1'010'000'000);
  EXPECT_EQ(m.decide(0.5, 100)[0].release_ns, 1'010'000'000);
  EXPECT_EQ(m.decide(NAN, 100)[0].release_ns, 1'010'000'000);
}

}  // namespace
}  // namespace cefc::netem
