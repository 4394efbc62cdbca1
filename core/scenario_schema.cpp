#include "core/scenario_schema.hpp"

#include <charconv>
#include <cmath>
#include <limits>

namespace cefc::core::schema {
namespace {

using V = Value;
constexpr std::int64_t kI64Max = std::numeric_limits<std::int64_t>::max();
constexpr std::int64_t kIntMax = std::numeric_limits<int>::max();

bool coupled(const Scenario& s) { return s.law.kind == LawKind::kCoupled; }
bool adaptive(const Scenario& s) { return s.law.kind == LawKind::kAdaptive; }
bool meet(const Scenario& s) { return s.law.kind == LawKind::kMeet; }
bool meets(const Scenario& s) { return relays(s.law.kind); }
bool meet_delay(const Scenario& s) { return s.law.kind == LawKind::kMeetDelay; }
bool fixed_beta(const Scenario& s) { return meet(s) || (meet_delay(s) && !s.law.schedule); }
bool swerve(const Scenario& s) { return s.plant == PlantKind::kSwerve; }

double num(const V& v) { return std::get<double>(v); }
std::int64_t i64(const V& v) { return std::get<std::int64_t>(v); }
const std::string& str(const V& v) { return std::get<std::string>(v); }

// Accessors of a plain field (`F` an expression of `s`, and of `i` inside lists).
#define CEFC_FIELD(F, CONV)                                                 \
  [](const Scenario& s, std::size_t i) -> V { (void)i; return V(F); },     \
      [](Scenario& s, std::size_t i, const V& v) { (void)i; F = CONV(v); }
#define CEFC_INT_FIELD(F, T)                                                              \
  [](const Scenario& s, std::size_t i) -> V { (void)i; return V(std::int64_t(F)); },     \
      [](Scenario& s, std::size_t i, const V& v) { (void)i; F = static_cast<T>(i64(v)); }

const char* saturation_name(SaturationKind k) { return k == SaturationKind::kNorm ? "norm" : "per_axis"; }

}  // namespace

// clang-format off
const std::vector<Param>& params() {
  using enum Type;
  using enum Rule;
  using enum Part;
  static const std::vector<Param> p{
      {"robots[]", kPose, kFinite, 0, 0, nullptr, "m, m, rad", kMethod, 0, nullptr,
       "initial pose [x, y, theta] (theta may be left out: 0); robots[0] is robot 0, the reference",
       CEFC_FIELD(s.robots[i], std::get<Pose2>), nullptr},
      {"formation[].L", kNumber, kNonNegative, 0, 0, nullptr, "m", kMethod, 0, nullptr,
       "link length of follower i + 2 to its predecessor", CEFC_FIELD(s.formation[i].L, num), nullptr},
      {"formation[].psi", kNumber, kFinite, 0, 0, nullptr, "rad", kMethod, 0, nullptr,
       "link angle, offset = L (cos psi, sin psi) from the predecessor",
       CEFC_FIELD(s.formation[i].psi, num), nullptr},
      {"chain.n", kInteger, kRange, 1, 1'000'000, nullptr, "-", kGenerator, 0, "2",
       "followers n: robots 0..n and n - 1 identical links", nullptr, nullptr, nullptr},
      {"chain.spacing", kNumber, kNonNegative, 0, 0, nullptr, "m", kGenerator, 0, "1",
       "L of every link", nullptr, nullptr, nullptr},
      {"chain.psi", kNumber, kFinite, 0, 0, nullptr, "rad", kGenerator, 0, "1.5707963267948966",
       "psi of every link", nullptr, nullptr, nullptr},
      {"chain.leader", kPose, kFinite, 0, 0, nullptr, "m, m, rad", kGenerator, 0, "[-4, 2, 0]",
       "robot 1's pose (robot 0 is at the origin)", nullptr, nullptr, nullptr},
      {"chain.step", kVec2, kFinite, 0, 0, nullptr, "m", kGenerator, 0, "[-4, 0]",
       "robot i at robot i - 1 + step, with the leader's theta", nullptr, nullptr, nullptr},
      {"reference[].until", kNumber, kPositiveOrInf, 0, 0, nullptr, "s", kMethod,
       kRequiredButLast | kOmitInf, nullptr,
       "end of the segment, exclusive; left out on the last segment only (.inf)",
       CEFC_FIELD(s.reference[i].until, num), nullptr},
      {"reference[].v", kVec2, kFinite, 0, 0, nullptr, "m/s", kMethod, kRequired, nullptr,
       "robot 0's world velocity [vx, vy] during the segment", CEFC_FIELD(s.reference[i].v, std::get<Vec2>),
       nullptr},
      {"law.name", kChoice, kNone, 0, 0, "baseline|coupled|adaptive|meet|meet_delay", "-", kMethod, 0, nullptr,
       "the law: baseline eq. (19), coupled eqs. (9)-(13), adaptive eq. (20), meet (docs/long_chains.md), "
       "meet_delay (the meet law compensated for the samples' ages: docs/stability.md)",
       [](const Scenario& s, std::size_t) -> V { return V(std::string(to_string(s.law.kind))); },
       [](Scenario& s, std::size_t, const V& v) { s.law.kind = law_kind_from_string(str(v).c_str()); }, nullptr},
      {"law.q", kNumber, kPositive, 0, 0, nullptr, "-", kMethod, 0, nullptr,
       "coupling ratio q, eq. (9) (coupled only)", CEFC_FIELD(s.law.q, num), coupled},
      {"law.k", kNumber, kPositive, 0, 0, nullptr, "1/s", kMethod, 0, nullptr,
       "error gain k (every law)", CEFC_FIELD(s.law.k, num), nullptr},
      {"law.kd", kNumber, kPositive, 0, 0, nullptr, "1/m", kMethod, 0, nullptr,
       "adaptive gain, q_i = kd |e_{i+1}|, eq. (20) (adaptive only)", CEFC_FIELD(s.law.kd, num), adaptive},
      {"law.beta", kNumber, kPositive, 0, 0, nullptr, "-", kMethod, 0, nullptr,
       "weight of the leader's error in the common velocity (meet; meet_delay with law.schedule: none)",
       CEFC_FIELD(s.law.beta, num), fixed_beta},
      {"law.vtrack", kNumber, kPositive, 0, 0, nullptr, "m/s", kMethod, 0, nullptr,
       "per-axis cap of the common velocity, < v_max leaves a margin (meet, meet_delay)", CEFC_FIELD(s.law.vtrack, num), meets},
      {"law.schedule", kChoice, kNone, 0, 0, "delay|none", "-", kMethod, 0, nullptr,
       "meet_delay's weight of the leader's error: delay = 1 / (2 + k T), T = (n - 1)(a + 1) dt the relays' "
       "age along the chain from the age a of the follower's sample (its linearisation is stable for every n and "
       "delay, docs/stability.md); none = law.beta",
       [](const Scenario& s, std::size_t) -> V { return V(std::string(s.law.schedule ? "delay" : "none")); },
       [](Scenario& s, std::size_t, const V& v) { s.law.schedule = str(v) != "none"; }, meet_delay},
      {"reading", kChoice, kNone, 0, 0, "delayed|exact", "-", kMethod, 0, nullptr,
       "neighbour velocities: delayed = of step k-1 (as a network delivers them), exact = the chain solved at step k",
       [](const Scenario& s, std::size_t) -> V { return V(std::string(to_string(s.reading))); },
       [](Scenario& s, std::size_t, const V& v) {
         s.reading = str(v) == "exact" ? Reading::kExact : Reading::kDelayed;
       }, nullptr},
      {"limits.v_max", kNumber, kPositiveOrInf, 0, 0, nullptr, "m/s", kMethod, 0, nullptr,
       "speed limit of every robot; .inf for none", CEFC_FIELD(s.limits.v_max, num), nullptr},
      {"limits.saturation", kChoice, kNone, 0, 0, "per_axis|norm", "-", kMethod, 0, nullptr,
       "per_axis clamps each component, norm scales the vector",
       [](const Scenario& s, std::size_t) -> V { return V(std::string(saturation_name(s.limits.saturation))); },
       [](Scenario& s, std::size_t, const V& v) {
         s.limits.saturation = str(v) == "norm" ? SaturationKind::kNorm : SaturationKind::kPerAxis;
       }, nullptr},
      {"time.dt", kNumber, kPositive, 0, 0, nullptr, "s", kMethod, 0, nullptr,
       "the control period of `cefc sim` and lockstep `cefc run` (one step = dt of simulated time); "
       "realtime runs do not use it: their periods are 1/realtime.control_hz and 1/realtime.plant_hz",
       CEFC_FIELD(s.dt, num), nullptr},
      {"time.duration", kNumber, kPositive, 0, 0, nullptr, "s", kRun, 0, nullptr,
       "run length; round(duration / dt) steps, at most 2e9", CEFC_FIELD(s.duration, num), nullptr},
      {"metrics.threshold", kNumber, kPositive, 0, 0, nullptr, "m", kMethod, 0, nullptr,
       "formation completion: every follower within it from then on", CEFC_FIELD(s.threshold, num), nullptr},
      {"fallback.silent_after", kInteger, kRange, 0, kI64Max, nullptr, "periods", kMethod, 0, nullptr,
       "control periods without a new sample before an alive neighbour counts as silent "
       "(docs/fallback.md)",
       CEFC_INT_FIELD(s.fallback.silent_after, std::int64_t), nullptr},
      {"fallback.predict_horizon", kInteger, kRange, 0, kI64Max, nullptr, "periods", kMethod, 0, nullptr,
       "missing samples of an alive neighbour are bridged by the prediction (fallback.predict) for "
       "at most this many periods; 0 = no prediction (docs/fallback.md)",
       CEFC_INT_FIELD(s.fallback.predict_horizon, std::int64_t), nullptr},
      {"fallback.predict", kChoice, kNone, 0, 0, "reference|constant", "-", kMethod, 0, nullptr,
       "velocity model of the prediction: reference = the neighbour keeps its velocity relative to "
       "robot 0's reference (robot 0 itself exactly), constant = its last velocity (docs/fallback.md)",
       [](const Scenario& s, std::size_t) -> V {
         return V(std::string(to_string(s.fallback.predict)));
       },
       [](Scenario& s, std::size_t, const V& v) {
         s.fallback.predict = str(v) == "constant" ? PredictModel::kConstant : PredictModel::kReference;
       }, nullptr},
      {"fallback.age", kChoice, kNone, 0, 0, "arrival|publication", "-", kMethod, 0, nullptr,
       "from when the prediction counts a held sample's age: arrival = it bridges missing samples "
       "only, publication = it also advances every sample over the delay it travelled (realtime: "
       "from its stamp; removes the lag v d of a delay d, e.g. the coupled law's leader bias; "
       "docs/fallback.md)",
       [](const Scenario& s, std::size_t) -> V {
         return V(std::string(s.fallback.age == PredictAge::kPublication ? "publication" : "arrival"));
       },
       [](Scenario& s, std::size_t, const V& v) {
         s.fallback.age = str(v) == "publication" ? PredictAge::kPublication : PredictAge::kArrival;
       }, nullptr},
      {"fallback.alive_lease", kInteger, kRange, 0, kI64Max, nullptr, "periods", kMethod, 0, nullptr,
       "periods without a sign of life (heartbeat / DDS liveliness, or a sample) before a neighbour "
       "is gone and silent at once (docs/fallback.md)",
       CEFC_INT_FIELD(s.fallback.alive_lease, std::int64_t), nullptr},
      {"record.every", kInteger, kRange, 0, kIntMax, nullptr, "steps", kRun, 0, nullptr,
       "a trajectory row every N steps; 0 = no trajectory (and no figures)",
       CEFC_INT_FIELD(s.record_every, int), nullptr},
      {"plant.model", kChoice, kNone, 0, 0, "ideal|swerve", "-", kRun, 0, nullptr,
       "ideal: the commanded velocity is applied; swerve: four steered wheels (core/swerve.hpp)",
       [](const Scenario& s, std::size_t) -> V { return V(std::string(to_string(s.plant))); },
       [](Scenario& s, std::size_t, const V& v) {
         s.plant = str(v) == "swerve" ? PlantKind::kSwerve : PlantKind::kIdeal;
       }, nullptr},
      {"plant.wheelbase", kNumber, kPositive, 0, 0, nullptr, "m", kRun, 0, nullptr,
       "front-to-rear wheel distance (swerve)", CEFC_FIELD(s.swerve.geometry.wheelbase, num), swerve},
      {"plant.track", kNumber, kPositive, 0, 0, nullptr, "m", kRun, 0, nullptr,
       "left-to-right wheel distance (swerve)", CEFC_FIELD(s.swerve.geometry.track, num), swerve},
      {"plant.wheel_speed_max", kNumber, kPositive, 0, 0, nullptr, "m/s", kRun, 0, nullptr,
       "wheel drive speed limit (swerve)", CEFC_FIELD(s.swerve.wheel_speed_max, num), swerve},
      {"plant.steer_rate_max", kNumber, kPositive, 0, 0, nullptr, "rad/s", kRun, 0, nullptr,
       "wheel steering rate limit (swerve)", CEFC_FIELD(s.swerve.steer_rate_max, num), swerve},
      {"plant.k_theta", kNumber, kPositive, 0, 0, nullptr, "1/s", kRun, 0, nullptr,
       "heading loop gain, omega = -k_theta wrap(theta) (swerve)", CEFC_FIELD(s.swerve.k_theta, num), swerve},
      {"seed", kUnsigned, kNone, 0, 0, nullptr, "-", kRun, 0, nullptr, "the one seed of the run",
       CEFC_FIELD(s.seed, std::get<std::uint64_t>), nullptr},
      {"network.default", kString, kNone, 0, 0, nullptr, "netem spec", kRun, 0, nullptr,
       "spec of every directed link, 0->1 included; \"\" = perfect", CEFC_FIELD(s.network.default_spec, str),
       nullptr},
      {"network.links", kLinkMap, kNone, 0, 0, nullptr, "netem spec", kRun, 0, nullptr,
       "per directed link \"from->to\" (neighbours, to in 1..n) overrides of the default",
       CEFC_FIELD(s.network.links, (std::get<std::map<std::string, std::string>>)), nullptr},
      {"network.windows[].from", kNumber, kNonNegative, 0, 0, nullptr, "s", kRun, kRequired, nullptr,
       "start of the window, inclusive", CEFC_FIELD(s.network.windows[i].from, num), nullptr},
      {"network.windows[].to", kNumber, kNone, 0, 0, nullptr, "s", kRun, kRequired, nullptr,
       "end of the window, exclusive; > from", CEFC_FIELD(s.network.windows[i].to, num), nullptr},
      {"network.windows[].links", kLinkList, kNone, 0, 0, nullptr, "-", kRun, 0, nullptr,
       "the directed links it applies to: all (the default) or [\"2->1\", ...]",
       CEFC_FIELD(s.network.windows[i].links, (std::get<std::vector<std::string>>)), nullptr},
      {"network.windows[].spec", kString, kNone, 0, 0, nullptr, "netem spec", kRun, kRequired, nullptr,
       "spec in force inside the window", CEFC_FIELD(s.network.windows[i].spec, str), nullptr},
      {"realtime.control_hz", kNumber, kPositive, 0, 0, nullptr, "Hz", kRun, 0, nullptr,
       "realtime: the agents' control rate and robot 0's state rate (cefc-agent/cefc-plant --control-hz)",
       CEFC_FIELD(s.realtime.control_hz, num), nullptr},
      {"realtime.plant_hz", kNumber, kPositive, 0, 0, nullptr, "Hz", kRun, 0, nullptr,
       "realtime: the plant's integration and pose rate (cefc-plant/cefc-agent --plant-hz)",
       CEFC_FIELD(s.realtime.plant_hz, num), nullptr},
      {"realtime.priority", kInteger, kRange, 0, 98, nullptr, "-", kRun, 0, nullptr,
       "realtime: SCHED_FIFO priority of every agent, the plant's one above; 0 = time-shared; "
       "1..98 needs root or CAP_SYS_NICE (refused: a warning, time-shared)",
       CEFC_INT_FIELD(s.realtime.priority, int), nullptr},
  };
  return p;
}

const std::vector<List>& lists() {
  using enum Part;
  static const std::vector<List> l{
      {"robots", kMethod, "initial poses, robot 0 first; at least 2 (robot 0 and a leader)",
       [](const Scenario& s) { return s.robots.size(); }, [](Scenario& s, std::size_t n) { s.robots.resize(n); }},
      {"formation", kMethod, "one link {L, psi} per follower, robots 2..n",
       [](const Scenario& s) { return s.formation.size(); },
       [](Scenario& s, std::size_t n) { s.formation.resize(n); }},
      {"reference", kMethod, "robot 0's piecewise-constant velocity, segments in time order",
       [](const Scenario& s) { return s.reference.size(); },
       [](Scenario& s, std::size_t n) { s.reference.resize(n); }},
      {"network.windows", kRun, "time windows with another spec",
       [](const Scenario& s) { return s.network.windows.size(); },
       [](Scenario& s, std::size_t n) { s.network.windows.resize(n); }},
  };
  return l;
}

const std::vector<Section>& sections() {
  static const std::vector<Section> s{
      {"chain", "a generator instead of robots and formation: robot 0 at (0, 0, 0), robot 1 at leader, "
                "robot i at robot i - 1 + step, n - 1 links {spacing, psi}; not echoed (the echo "
                "writes the robots and formation it made)"},
      {"law", "the control law and its gains"},
      {"limits", "velocity saturation"},
      {"time", "control period and run length"},
      {"metrics", "how the run is judged"},
      {"fallback", "the silent-neighbour rule (core/neighbours.hpp)"},
      {"record", "what the run writes"},
      {"plant", "the simulated plant"},
      {"network", "the emulated network (netem spec strings, kept as written; netem/ parses them)"},
      {"realtime", "rates and priority of realtime `cefc run` (unused by sim and lockstep)"},
  };
  return s;
}
// clang-format on

#undef CEFC_FIELD
#undef CEFC_INT_FIELD

const Param* find_param(std::string_view key) {
  for (const auto& p : params()) {
    if (key == p.key) return &p;
  }
  return nullptr;
}
const List* find_list(std::string_view key) {
  for (const auto& l : lists()) {
    if (key == l.key) return &l;
  }
  return nullptr;
}

std::vector<std::string> children(std::string_view path) {
  std::vector<std::string> out;
  auto take = [&](std::string_view key) {
    if (!path.empty()) {
      if (key.size() <= path.size() + 1 || key.substr(0, path.size()) != path || key[path.size()] != '.') return;
      key.remove_prefix(path.size() + 1);
    }
    const auto end = key.find_first_of(".[");
    const std::string name(key.substr(0, end));
    for (const auto& o : out) {
      if (o == name) return;
    }
    out.push_back(name);
  };
  for (const auto& p : params()) take(p.key);
  return out;
}

std::string number_text(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  std::to_chars_result r{};
  if (v == std::trunc(v) && std::fabs(v) < 1e15) {
    r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed);
  } else {
    r = std::to_chars(buf, buf + sizeof buf, v);  // shortest round trip
  }
  return std::string(buf, r.ptr);
}

namespace {
std::string quoted(const std::string& s) {
  std::string o = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}
}  // namespace

std::string value_text(const Value& v) {
  struct {
    std::string operator()(double d) const { return number_text(d); }
    std::string operator()(std::int64_t i) const { return std::to_string(i); }
    std::string operator()(std::uint64_t u) const { return std::to_string(u); }
    std::string operator()(const std::string& s) const { return quoted(s); }
    std::string operator()(const Pose2& p) const {
      std::string o = "[";  // appends: GCC 12 warns falsely on operator+ chains here
      o.append(number_text(p.x)).append(", ").append(number_text(p.y)).append(", ");
      return o.append(number_text(p.theta)).append("]");
    }
    std::string operator()(const Vec2& p) const {
      std::string o = "[";
      o.append(number_text(p.x())).append(", ").append(number_text(p.y()));
      return o.append("]");
    }
    std::string operator()(const std::vector<std::string>& l) const {
      if (l.empty()) return "all";
      std::string o = "[";
      for (size_t i = 0; i < l.size(); ++i) o += (i ? ", " : "") + quoted(l[i]);
      return o + "]";
    }
    std::string operator()(const std::map<std::string, std::string>& m) const {
      std::string o = "{";
      for (const auto& [k, s] : m) o += (o.size() > 1 ? ", " : "") + quoted(k) + ": " + quoted(s);
      return o + "}";
    }
  } visit;
  return std::visit(visit, v);
}

std::string choice_list(const Param& p) {
  std::string out;
  for (const char* c = p.choices; c && *c; ++c) {
    if (*c == '|') {
      out += " | ";
    } else {
      out += *c;
    }
  }
  return out;
}

std::string rule_text(const Param& p) {
  switch (p.rule) {
    case Rule::kNone: return p.type == Type::kChoice ? choice_list(p) : "";
    case Rule::kFinite: return "finite";
    case Rule::kPositive: return "> 0, finite";
    case Rule::kNonNegative: return ">= 0, finite";
    case Rule::kPositiveOrInf: return "> 0 or .inf";
    case Rule::kRange: return "integer in [" + std::to_string(p.lo) + ", " + std::to_string(p.hi) + "]";
  }
  return "";
}

std::string violation(const Param& p, const Value& v) {
  if (p.type == Type::kChoice) {
    const std::string& s = std::get<std::string>(v);
    std::string_view c = p.choices;
    while (true) {
      const auto bar = c.find('|');
      if (c.substr(0, bar) == s) return "";
      if (bar == std::string_view::npos) break;
      c.remove_prefix(bar + 1);
    }
    return "allowed: " + choice_list(p);
  }
  if (p.rule == Rule::kRange) {
    const std::int64_t i = std::get<std::int64_t>(v);
    return i < p.lo || i > p.hi ? "must be an integer in [" + std::to_string(p.lo) + ", " +
                                      std::to_string(p.hi) + "]"
                                : "";
  }
  if (p.type == Type::kPose || p.type == Type::kVec2) {
    bool ok = true;
    if (const auto* pose = std::get_if<Pose2>(&v)) {
      ok = std::isfinite(pose->x) && std::isfinite(pose->y) && std::isfinite(pose->theta);
    } else {
      ok = is_finite(std::get<Vec2>(v));
    }
    return ok || p.rule == Rule::kNone ? "" : "every component must be finite";
  }
  if (p.type != Type::kNumber) return "";
  const double d = std::get<double>(v);
  switch (p.rule) {
    case Rule::kFinite: return std::isfinite(d) ? "" : "must be a finite number";
    case Rule::kPositive: return d > 0.0 && std::isfinite(d) ? "" : "must be a finite number > 0";
    case Rule::kNonNegative: return d >= 0.0 && std::isfinite(d) ? "" : "must be a finite number >= 0";
    case Rule::kPositiveOrInf: return d > 0.0 ? "" : "must be a number > 0, or .inf for none";
    default: return "";
  }
}

bool is_link_name(const std::string& name, int n) {
  const auto arrow = name.find("->");
  if (arrow == std::string::npos || arrow == 0) return false;
  int from = -1, to = -1;
  const char* b = name.data();
  const char* e = name.data() + name.size();
  const auto r1 = std::from_chars(b, b + arrow, from);
  const auto r2 = std::from_chars(b + arrow + 2, e, to);
  if (r1.ec != std::errc() || r1.ptr != b + arrow || r2.ec != std::errc() || r2.ptr != e) return false;
  return from >= 0 && to >= 1 && to <= n && from <= n && std::abs(from - to) == 1;
}

}  // namespace cefc::core::schema
