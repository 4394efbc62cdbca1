// io/method_hash.hpp: the method part of a scenario, as text and as its SHA-256 prefix.
// Hand-checked: the text of the paper's scenario lists its values as written, the hash of
// a fixed text is sha256's (checked with `printf 'law.name="coupled"\n' | sha256sum`),
// equal methods hash equal, any method change changes it, run keys do not.
#include "io/method_hash.hpp"

#include <gtest/gtest.h>

#include <string>

#include "io/scenario_io.hpp"

namespace cefc::io {
namespace {

TEST(MethodHash, TextListsTheMethodKeysOnlyOnePerItem) {
  const core::Scenario sc = load_scenario_string("{}");  // the paper's defaults
  const std::string t = method_text(sc);
  EXPECT_NE(t.find("robots[1]=[-4, 2, 0]\n"), std::string::npos) << t;
  EXPECT_NE(t.find("formation[0].psi=1.5707963267948966\n"), std::string::npos) << t;
  EXPECT_NE(t.find("law.name=\"coupled\"\n"), std::string::npos) << t;
  EXPECT_NE(t.find("time.dt=0.01\n"), std::string::npos) << t;
  EXPECT_EQ(t.find("time.duration"), std::string::npos) << t;  // a run key
  EXPECT_EQ(t.find("seed"), std::string::npos) << t;
  EXPECT_EQ(t.find("record"), std::string::npos) << t;
}

TEST(MethodHash, EqualMethodsHashEqualAndAnyMethodChangeShows) {
  const core::Scenario a = load_scenario_string("{}");
  const core::Scenario b = load_scenario_string("time: {duration: 5}\nseed: 9\nrecord: {every: 3}\n");
  EXPECT_EQ(method_hash(a), method_hash(b));  // run keys are not the method
  const core::Scenario c = load_scenario_string("formation: [{L: 1.0, psi: -1.5}]\n");
  const core::Scenario d = load_scenario_string("law: {name: coupled, q: 5.000000000000001, k: 1.0}\n");
  EXPECT_NE(method_hash(a), method_hash(c));
  EXPECT_NE(method_hash(a), method_hash(d));  // one ulp of a gain
  EXPECT_EQ(hash_hex(method_hash(a)).size(), 16u);
  // The first 8 bytes of SHA-256, big-endian, as 16 hex digits: printf 'law.name="coupled"\n' |
  // sha256sum gives 42a118f7540d83c2 42d6943f...
  EXPECT_EQ(hash_text("law.name=\"coupled\"\n"), 0x42a118f7540d83c2ULL);
  EXPECT_EQ(hash_hex(0x0123456789abcdefULL), "0123456789abcdef");
  EXPECT_EQ(method_hash(a), hash_text(method_text(a)));
}

}  // namespace
}  // namespace cefc::io
