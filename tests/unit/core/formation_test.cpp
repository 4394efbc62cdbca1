// Unit tests of core/formation.hpp: the chain's link offsets (eq. 6) and the checks
// of FormationChain's constructor.
#include "core/formation.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace cefc::core {
namespace {

constexpr double kTol = 1e-12;

std::string what_of(int n, const std::vector<Link>& links) {
  try {
    FormationChain chain(n, links);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no throw)";
}

TEST(FormationChain, OffsetsFollowEq6) {
  const FormationChain chain(3, {{1.0, std::numbers::pi / 2.0}, {2.0, std::numbers::pi}});
  ASSERT_EQ(chain.size(), 3);
  ASSERT_EQ(chain.offsets().size(), 4u);
  // Robot 0 has no link and robot 1 tracks robot 0 directly: zero offsets.
  EXPECT_EQ(chain.offset(0), Vec2::Zero());
  EXPECT_EQ(chain.offset(1), Vec2::Zero());
  // Robot 2: L = 1, psi = pi/2 -> (cos 90deg, sin 90deg) = (0, 1).
  EXPECT_NEAR(chain.offset(2).x(), 0.0, kTol);
  EXPECT_NEAR(chain.offset(2).y(), 1.0, kTol);
  // Robot 3: L = 2, psi = pi -> (-2, 0).
  EXPECT_NEAR(chain.offset(3).x(), -2.0, kTol);
  EXPECT_NEAR(chain.offset(3).y(), 0.0, kTol);
}

TEST(FormationChain, LeaderAloneNeedsNoLink) {
  const FormationChain chain(1, {});
  EXPECT_EQ(chain.size(), 1);
  EXPECT_EQ(chain.offset(1), Vec2::Zero());
}

TEST(FormationChain, ZeroSpacingIsAllowed) {
  // L = 0 (robots stacked) is degenerate but not invalid: offset (0, 0).
  const FormationChain chain(2, {{0.0, 1.0}});
  EXPECT_EQ(chain.offset(2), Vec2::Zero());
}

TEST(FormationChain, ExtraLinksAreIgnored) {
  // The scenario loader keeps the default links when robots are overridden; links
  // beyond robot n are not used.
  const FormationChain chain(2, {{1.0, 0.0}, {5.0, 0.0}});
  EXPECT_EQ(chain.offsets().size(), 3u);
  EXPECT_NEAR(chain.offset(2).x(), 1.0, kTol);
}

TEST(FormationChain, RejectsBadSizesAndLinksNamingThem) {
  // No robot besides robot 0.
  EXPECT_NE(what_of(0, {}).find("got 0"), std::string::npos) << what_of(0, {});
  // 3 robots need 2 links.
  const std::string few = what_of(3, {{1.0, 0.0}});
  EXPECT_NE(few.find("1 links for 2 followers"), std::string::npos) << few;
  // Negative spacing of robot 3's link (index 1).
  const std::string neg = what_of(3, {{1.0, 0.0}, {-1.0, 0.0}});
  EXPECT_NE(neg.find("formation[1]"), std::string::npos) << neg;
  EXPECT_NE(neg.find("L = -1"), std::string::npos) << neg;
  // Non-finite bearing and spacing.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(what_of(2, {{1.0, nan}}).find("formation[0]"), std::string::npos);
  EXPECT_NE(what_of(2, {{std::numeric_limits<double>::infinity(), 0.0}}).find("formation[0]"),
            std::string::npos);
}

}  // namespace
}  // namespace cefc::core
