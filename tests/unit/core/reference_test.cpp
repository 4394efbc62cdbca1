// Unit tests of core/reference.hpp: piecewise-constant robot 0 velocity, segment ends
// exclusive, the last segment forever, and the constructor checks.
#include "core/reference.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>
#include <string>

namespace cefc::core {
namespace {

const ReferenceProfile kPaper({{20.0, Vec2(0.3, 0.0)},
                               {40.0, Vec2(0.0, 0.3)},
                               {std::numeric_limits<double>::infinity(), Vec2(0.3, 0.0)}});

TEST(ReferenceProfile, UntilIsExclusive) {
  EXPECT_EQ(kPaper.velocity(0.0), Vec2(0.3, 0.0));
  EXPECT_EQ(kPaper.velocity(19.99), Vec2(0.3, 0.0));
  // t = 20 belongs to the second segment (0 <= t < 20 is the first).
  EXPECT_EQ(kPaper.velocity(20.0), Vec2(0.0, 0.3));
  EXPECT_EQ(kPaper.velocity(39.99), Vec2(0.0, 0.3));
  EXPECT_EQ(kPaper.velocity(40.0), Vec2(0.3, 0.0));
  EXPECT_EQ(kPaper.velocity(1e9), Vec2(0.3, 0.0));
}

TEST(ReferenceProfile, LastSegmentHoldsForeverEvenWithAFiniteUntil) {
  const ReferenceProfile p({{1.0, Vec2(1.0, 0.0)}, {2.0, Vec2(0.0, 1.0)}});
  EXPECT_EQ(p.velocity(1.5), Vec2(0.0, 1.0));
  // Past the last until (2 s): still the last segment's velocity.
  EXPECT_EQ(p.velocity(2.0), Vec2(0.0, 1.0));
  EXPECT_EQ(p.velocity(100.0), Vec2(0.0, 1.0));
  // Before t = 0 the first segment applies.
  EXPECT_EQ(p.velocity(-5.0), Vec2(1.0, 0.0));
}

TEST(ReferenceProfile, DefaultIsStandingStill) {
  EXPECT_EQ(ReferenceProfile().velocity(3.0), Vec2::Zero());
}

std::string what_of(std::vector<ReferenceSegment> s) {
  try {
    ReferenceProfile p(std::move(s));
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no throw)";
}

TEST(ReferenceProfile, RejectsBadSegmentsNamingTheIndex) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(what_of({}).find("reference"), std::string::npos);
  // until must strictly increase: 10 then 10.
  const std::string eq = what_of({{10.0, Vec2(1, 0)}, {10.0, Vec2(0, 1)}});
  EXPECT_NE(eq.find("reference[1].until = 10"), std::string::npos) << eq;
  const std::string dec = what_of({{10.0, Vec2(1, 0)}, {5.0, Vec2(0, 1)}});
  EXPECT_NE(dec.find("reference[1].until = 5"), std::string::npos) << dec;
  EXPECT_NE(what_of({{nan, Vec2(1, 0)}}).find("reference[0].until"), std::string::npos);
  EXPECT_NE(what_of({{1.0, Vec2(1, 0)}, {2.0, Vec2(nan, 0)}}).find("reference[1].v"),
            std::string::npos);
}

}  // namespace
}  // namespace cefc::core
