// Unit tests of core/scenario.hpp: the defaults are the paper's scenario and valid, and
// validate() rejects each bad value with std::invalid_argument naming the key and value.
#include "core/scenario.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace cefc::core {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

std::string what_of(const Scenario& s) {
  try {
    s.validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no throw)";
}

TEST(Scenario, DefaultsAreThePapersAndValid) {
  const Scenario s;
  EXPECT_NO_THROW(s.validate());
  EXPECT_EQ(s.n(), 2);
  // 80 s at dt = 0.01 s: 8000 steps.
  EXPECT_EQ(s.steps(), 8000);
  EXPECT_EQ(s.robots[1].x, -4.0);
  EXPECT_EQ(s.robots[2].x, -8.0);
  EXPECT_EQ(s.law.kind, LawKind::kCoupled);
  EXPECT_EQ(s.law.q, 5.0);
  EXPECT_EQ(s.law.kd, 50.0);
  EXPECT_EQ(s.limits.v_max, 1.0);
  EXPECT_EQ(s.limits.saturation, SaturationKind::kPerAxis);
  const ReferenceProfile ref(s.reference);
  EXPECT_EQ(ref.velocity(25.0), Vec2(0.0, 0.3));
}

TEST(Scenario, StepsRoundsDurationOverDt) {
  Scenario s;
  s.dt = 0.001;
  s.duration = 0.0025;  // 2.5 steps rounds away from zero: 3
  EXPECT_EQ(s.steps(), 3);
}

TEST(Scenario, UnlimitedSpeedIsValid) {
  Scenario s;
  s.limits.v_max = kInf;
  EXPECT_NO_THROW(s.validate());
}

TEST(Scenario, ExtraSwerveParametersAreOnlyCheckedForTheSwervePlant) {
  Scenario s;
  s.swerve.geometry.wheelbase = -1.0;
  EXPECT_NO_THROW(s.validate());
  s.plant = PlantKind::kSwerve;
  EXPECT_NE(what_of(s).find("plant.wheelbase = -1"), std::string::npos) << what_of(s);
}

struct BadCase {
  const char* expected;  // substring of what(): the key and the value
  std::function<void(Scenario&)> spoil;
};

TEST(Scenario, ValidateNamesTheKeyAndTheValue) {
  const std::vector<BadCase> cases = {
      {"robots = 1 pose(s)", [](Scenario& s) { s.robots.resize(1); }},
      {"robots[1]", [](Scenario& s) { s.robots[1].theta = kNaN; }},
      {"formation = 0 link(s)", [](Scenario& s) { s.formation.clear(); }},
      {"formation[0].L = -1", [](Scenario& s) { s.formation[0].L = -1.0; }},
      {"formation[0].psi", [](Scenario& s) { s.formation[0].psi = kInf; }},
      {"reference[1].until = 20", [](Scenario& s) { s.reference[1].until = 20.0; }},
      {"law.q = 0", [](Scenario& s) { s.law.q = 0.0; }},
      {"law.q = -5", [](Scenario& s) { s.law.q = -5.0; }},
      {"law.k = 0", [](Scenario& s) { s.law.k = 0.0; }},
      {"law.k = -1", [](Scenario& s) { s.law.k = -1.0; }},
      {"law.kd = 0",
       [](Scenario& s) {
         s.law.kind = LawKind::kAdaptive;
         s.law.kd = 0.0;
       }},
      {"limits.v_max = 0", [](Scenario& s) { s.limits.v_max = 0.0; }},
      {"limits.v_max = -1", [](Scenario& s) { s.limits.v_max = -1.0; }},
      {"limits.v_max = nan", [](Scenario& s) { s.limits.v_max = kNaN; }},
      {"time.dt = 0", [](Scenario& s) { s.dt = 0.0; }},
      {"time.dt = -0.01", [](Scenario& s) { s.dt = -0.01; }},
      {"time.dt = inf", [](Scenario& s) { s.dt = kInf; }},
      {"time.duration = 0", [](Scenario& s) { s.duration = 0.0; }},
      {"time.duration = 0.005", [](Scenario& s) { s.duration = 0.005; }},  // < dt = 0.01
      {"time.duration = 100000000", [](Scenario& s) { s.duration = 1e8; }},   // 1e10 steps
      {"metrics.threshold = 0", [](Scenario& s) { s.threshold = 0.0; }},
      {"record.every = -1", [](Scenario& s) { s.record_every = -1; }},
      {"fallback.silent_after = -1", [](Scenario& s) { s.fallback.silent_after = -1; }},
      {"plant.track = 0",
       [](Scenario& s) {
         s.plant = PlantKind::kSwerve;
         s.swerve.geometry.track = 0.0;
       }},
      {"plant.wheel_speed_max = -1",
       [](Scenario& s) {
         s.plant = PlantKind::kSwerve;
         s.swerve.wheel_speed_max = -1.0;
       }},
      {"plant.steer_rate_max = 0",
       [](Scenario& s) {
         s.plant = PlantKind::kSwerve;
         s.swerve.steer_rate_max = 0.0;
       }},
      {"plant.k_theta = 0",
       [](Scenario& s) {
         s.plant = PlantKind::kSwerve;
         s.swerve.k_theta = 0.0;
       }},
  };
  for (const auto& c : cases) {
    Scenario s;
    c.spoil(s);
    const std::string what = what_of(s);
    EXPECT_NE(what.find(c.expected), std::string::npos)
        << "expected \"" << c.expected << "\" in: " << what;
  }
}

TEST(Scenario, EnumNames) {
  EXPECT_STREQ(to_string(Reading::kDelayed), "delayed");
  EXPECT_STREQ(to_string(Reading::kExact), "exact");
  EXPECT_STREQ(to_string(PlantKind::kIdeal), "ideal");
  EXPECT_STREQ(to_string(PlantKind::kSwerve), "swerve");
}

}  // namespace
}  // namespace cefc::core
