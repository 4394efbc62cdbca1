#include "io/scenario_io.hpp"

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace cefc::io {
namespace {

using core::Scenario;

// ---------------------------------------------------------------------------------
// Errors: a conversion error carries the key path it is about, so that the message can
// be attributed to the --set that wrote that key, or else to the file.

struct KeyError {
  std::string key;   // "law.q", "formation[1].L", "" for the document
  std::string text;  // the whole message, e.g. `law.q = -1 (must be ...)`
};

[[noreturn]] void fail(const std::string& key, const std::string& text) {
  throw KeyError{key, text};
}

std::string join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}
std::string index(const std::string& path, size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

std::string fmt_double(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest round trip
  return std::string(buf, r.ptr);
}

bool is_inf_word(const std::string& s, double& out) {
  static const std::set<std::string> pos{".inf", ".Inf", ".INF", "+.inf", "+.Inf", "+.INF",
                                         "inf", "+inf", "Infinity", "infinity"};
  static const std::set<std::string> neg{"-.inf", "-.Inf", "-.INF", "-inf", "-Infinity",
                                         "-infinity"};
  if (pos.count(s)) { out = std::numeric_limits<double>::infinity(); return true; }
  if (neg.count(s)) { out = -std::numeric_limits<double>::infinity(); return true; }
  return false;
}

// A plain YAML scalar that reads as a number, in full (no trailing text).
bool parse_double(const std::string& s, double& out) {
  if (is_inf_word(s, out)) return true;
  if (s == ".nan" || s == ".NaN" || s == ".NAN") {
    out = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  const char* b = s.data();
  const char* e = s.data() + s.size();
  if (b != e && *b == '+') ++b;
  if (b == e) return false;
  const auto r = std::from_chars(b, e, out);
  return r.ec == std::errc() && r.ptr == e;
}

bool is_quoted(const YAML::Node& n) { return n.IsScalar() && n.Tag() == "!"; }

// How a value is shown in a message: numbers as written, strings quoted, lists and
// maps in flow style, shortened to one readable line.
std::string show(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "null";
  if (n.IsScalar()) {
    double d = 0.0;
    const std::string& s = n.Scalar();
    if (!is_quoted(n) && (parse_double(s, d) || s == "true" || s == "false")) return s;
    return nlohmann::json(s).dump();
  }
  YAML::Emitter em;
  em.SetMapFormat(YAML::Flow);
  em.SetSeqFormat(YAML::Flow);
  em << n;
  std::string t = em.c_str();
  for (auto& c : t) {
    if (c == '\n') c = ' ';
  }
  if (t.size() > 80) t = t.substr(0, 77) + "...";
  return t;
}

[[noreturn]] void bad(const std::string& key, const YAML::Node& n, const std::string& allowed) {
  fail(key, key + " = " + show(n) + " (" + allowed + ")");
}

// ---------------------------------------------------------------------------------
// Typed getters. Each names the key path and the value when it rejects.

double number(const YAML::Node& n, const std::string& key) {
  double v = 0.0;
  if (!n.IsScalar()) bad(key, n, "expected a number");
  // Quoted numbers are strings, except the infinities JSON has no literal for.
  if (is_quoted(n) ? !is_inf_word(n.Scalar(), v) : !parse_double(n.Scalar(), v)) {
    bad(key, n, "expected a number");
  }
  return v;
}
double finite(const YAML::Node& n, const std::string& key) {
  const double v = number(n, key);
  if (!std::isfinite(v)) bad(key, n, "must be a finite number");
  return v;
}
double positive(const YAML::Node& n, const std::string& key) {
  const double v = number(n, key);
  if (!(v > 0.0) || !std::isfinite(v)) bad(key, n, "must be a finite number > 0");
  return v;
}
double non_negative(const YAML::Node& n, const std::string& key) {
  const double v = number(n, key);
  if (!(v >= 0.0) || !std::isfinite(v)) bad(key, n, "must be a finite number >= 0");
  return v;
}
long long integer(const YAML::Node& n, const std::string& key, long long lo, long long hi) {
  long long v = 0;
  if (!n.IsScalar() || is_quoted(n)) bad(key, n, "expected an integer");
  const std::string& s = n.Scalar();
  const char* b = s.data();
  const char* e = s.data() + s.size();
  if (b != e && *b == '+') ++b;
  const auto r = std::from_chars(b, e, v);
  if (b == e || r.ec != std::errc() || r.ptr != e) bad(key, n, "expected an integer");
  if (v < lo || v > hi) {
    bad(key, n, "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  return v;
}
std::uint64_t unsigned64(const YAML::Node& n, const std::string& key) {
  std::uint64_t v = 0;
  if (!n.IsScalar() || is_quoted(n)) bad(key, n, "expected an unsigned integer");
  const std::string& s = n.Scalar();
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size()) {
    bad(key, n, "expected an unsigned integer");
  }
  return v;
}
std::string str_value(const YAML::Node& n, const std::string& key) {
  if (!n.IsScalar()) bad(key, n, "expected a string");
  return n.Scalar();
}
// One of the names in `allowed` ("a | b | c").
std::string choice(const YAML::Node& n, const std::string& key,
                   const std::vector<std::string>& allowed) {
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : " | ") + a;
  if (!n.IsScalar()) bad(key, n, "allowed: " + list);
  for (const auto& a : allowed) {
    if (n.Scalar() == a) return a;
  }
  bad(key, n, "allowed: " + list);
}

void require_seq(const YAML::Node& n, const std::string& key, const std::string& what) {
  if (!n.IsSequence()) bad(key, n, "expected a list: " + what);
}

// A map whose keys must all be in `allowed` (in the order they are documented).
void check_map(const YAML::Node& n, const std::string& path,
               const std::vector<std::string>& allowed) {
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  if (!n.IsMap()) bad(path.empty() ? "scenario" : path, n, "expected a map with keys " + list);
  std::set<std::string> seen;
  for (const auto& kv : n) {
    const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : show(kv.first);
    bool ok = false;
    for (const auto& a : allowed) ok = ok || a == k;
    if (!ok) fail(join(path, k), "unknown key \"" + join(path, k) + "\" (allowed: " + list + ")");
    if (!seen.insert(k).second) fail(join(path, k), "duplicate key \"" + join(path, k) + "\"");
  }
}

// ---------------------------------------------------------------------------------
// The schema: the keys of every map, shared by the converter and the --set checker.
// Paths use "[]" for any list index.

const std::vector<std::string>* map_keys(const std::string& schema_path) {
  static const std::map<std::string, std::vector<std::string>> k{
      {"", {"robots", "formation", "chain", "reference", "law", "reading", "limits", "time",
            "metrics", "record", "plant", "seed", "network", "fallback", "realtime"}},
      {"formation[]", {"L", "psi"}},
      {"chain", {"n", "spacing", "psi", "leader", "step"}},
      {"reference[]", {"until", "v"}},
      {"law", {"name", "q", "k", "kd"}},
      {"limits", {"v_max", "saturation"}},
      {"time", {"dt", "duration"}},
      {"metrics", {"threshold"}},
      {"record", {"every"}},
      {"plant", {"model", "wheelbase", "track", "wheel_speed_max", "steer_rate_max", "k_theta"}},
      {"network", {"default", "links", "windows"}},
      {"network.windows[]", {"from", "to", "links", "spec"}},
      {"fallback", {"silent_after"}},
      {"realtime", {"control_hz", "plant_hz", "priority"}},
  };
  const auto it = k.find(schema_path);
  return it == k.end() ? nullptr : &it->second;
}
bool is_free_map(const std::string& schema_path) { return schema_path == "network.links"; }
bool is_list(const std::string& schema_path) {
  static const std::set<std::string> l{"robots",    "robots[]",        "formation",
                                       "reference", "reference[].v",   "network.windows",
                                       "network.windows[].links", "chain.leader", "chain.step"};
  return l.count(schema_path) > 0;
}

// ---------------------------------------------------------------------------------
// Conversion of the (overridden) tree.

core::Pose2 pose(const YAML::Node& n, const std::string& key) {
  if (!n.IsSequence() || n.size() < 2 || n.size() > 3) bad(key, n, "expected [x, y] or [x, y, theta]");
  core::Pose2 p;
  p.x = finite(n[0], key + "[0]");
  p.y = finite(n[1], key + "[1]");
  if (n.size() == 3) p.theta = finite(n[2], key + "[2]");
  return p;
}
core::Vec2 vec2(const YAML::Node& n, const std::string& key) {
  if (!n.IsSequence() || n.size() != 2) bad(key, n, "expected [x, y]");
  return {finite(n[0], key + "[0]"), finite(n[1], key + "[1]")};
}

// "i->j" between neighbours, j a robot that receives (1..n).
void check_link_name(const std::string& name, const std::string& key, int n) {
  const auto arrow = name.find("->");
  int from = -1, to = -1;
  bool ok = arrow != std::string::npos;
  if (ok) {
    const auto r1 = std::from_chars(name.data(), name.data() + arrow, from);
    const auto r2 = std::from_chars(name.data() + arrow + 2, name.data() + name.size(), to);
    ok = arrow > 0 && r1.ec == std::errc() && r1.ptr == name.data() + arrow &&
         r2.ec == std::errc() && r2.ptr == name.data() + name.size();
  }
  if (!ok || from < 0 || to < 1 || to > n || from > n || std::abs(from - to) != 1) {
    fail(key, key + " = " + nlohmann::json(name).dump() +
                  " (allowed: a directed link \"from->to\" between neighbours, to in 1.." +
                  std::to_string(n) + ")");
  }
}

Scenario convert(const YAML::Node& root_in) {
  Scenario s;
  const YAML::Node root = root_in.IsNull() ? YAML::Node(YAML::NodeType::Map) : root_in;
  check_map(root, "", *map_keys(""));

  if (root["chain"] && (root["robots"] || root["formation"])) {
    fail("chain", "chain cannot be combined with robots or formation (chain generates both)");
  }
  if (const auto n = root["robots"]) {
    require_seq(n, "robots", "[[x, y, theta], ...], robot 0 first");
    if (n.size() < 2) bad("robots", n, "at least 2 poses: robot 0, the reference, and a leader");
    s.robots.clear();
    for (size_t i = 0; i < n.size(); ++i) s.robots.push_back(pose(n[i], index("robots", i)));
  }
  if (const auto n = root["formation"]) {
    require_seq(n, "formation", "[{L, psi}, ...], one link per follower");
    s.formation.clear();
    for (size_t j = 0; j < n.size(); ++j) {
      const std::string key = index("formation", j);
      check_map(n[j], key, *map_keys("formation[]"));
      core::Link l;
      if (const auto v = n[j]["L"]) l.L = non_negative(v, key + ".L");
      if (const auto v = n[j]["psi"]) l.psi = finite(v, key + ".psi");
      s.formation.push_back(l);
    }
  }
  if (const auto c = root["chain"]) {
    check_map(c, "chain", *map_keys("chain"));
    const int n = c["n"] ? static_cast<int>(integer(c["n"], "chain.n", 1, 1'000'000)) : 2;
    core::Link link{1.0, 1.5707963267948966};
    if (const auto v = c["spacing"]) link.L = non_negative(v, "chain.spacing");
    if (const auto v = c["psi"]) link.psi = finite(v, "chain.psi");
    core::Pose2 leader{-4.0, 2.0, 0.0};
    if (const auto v = c["leader"]) leader = pose(v, "chain.leader");
    core::Vec2 step(-4.0, 0.0);
    if (const auto v = c["step"]) step = vec2(v, "chain.step");
    s.robots.assign(1, core::Pose2{});
    s.robots.push_back(leader);
    for (int i = 2; i <= n; ++i) {
      const core::Pose2& prev = s.robots.back();
      s.robots.push_back({prev.x + step.x(), prev.y + step.y(), leader.theta});
    }
    s.formation.assign(static_cast<size_t>(n - 1), link);
  }
  if (s.formation.size() + 2 < s.robots.size()) {
    fail("formation", "formation has " + std::to_string(s.formation.size()) + " link(s) for " +
                          std::to_string(s.robots.size() - 2) +
                          " followers (one link {L, psi} per follower, robots 2..n, needed)");
  }

  if (const auto n = root["reference"]) {
    require_seq(n, "reference", "[{until, v: [vx, vy]}, ..., {v: [vx, vy]}]");
    if (n.size() == 0) bad("reference", n, "at least one segment {v: [vx, vy]}");
    s.reference.clear();
    for (size_t j = 0; j < n.size(); ++j) {
      const std::string key = index("reference", j);
      check_map(n[j], key, *map_keys("reference[]"));
      core::ReferenceSegment seg;
      if (const auto v = n[j]["until"]) {
        seg.until = positive(v, key + ".until");
        if (!s.reference.empty() && !(seg.until > s.reference.back().until)) {
          bad(key + ".until", v, "must be greater than reference[" + std::to_string(j - 1) + "].until");
        }
      } else if (j + 1 < n.size()) {
        fail(key + ".until", key + ".until missing (required on every segment but the last)");
      }
      if (const auto v = n[j]["v"]) {
        seg.v = vec2(v, key + ".v");
      } else {
        fail(key + ".v", key + ".v missing (the segment's velocity [vx, vy] in m/s)");
      }
      s.reference.push_back(seg);
    }
  }
  if (const auto l = root["law"]) {
    check_map(l, "law", *map_keys("law"));
    if (const auto v = l["name"]) {
      s.law.kind = core::law_kind_from_string(
          choice(v, "law.name", {"baseline", "coupled", "adaptive"}).c_str());
    }
    if (const auto v = l["q"]) s.law.q = positive(v, "law.q");
    if (const auto v = l["k"]) s.law.k = positive(v, "law.k");
    if (const auto v = l["kd"]) s.law.kd = positive(v, "law.kd");
  }
  if (const auto v = root["reading"]) {
    s.reading = choice(v, "reading", {"delayed", "exact"}) == "exact" ? core::Reading::kExact
                                                                      : core::Reading::kDelayed;
  }
  if (const auto l = root["limits"]) {
    check_map(l, "limits", *map_keys("limits"));
    if (const auto v = l["v_max"]) {
      s.limits.v_max = number(v, "limits.v_max");
      if (!(s.limits.v_max > 0.0)) bad("limits.v_max", v, "must be a number > 0, or .inf for none");
    }
    if (const auto v = l["saturation"]) {
      s.limits.saturation = choice(v, "limits.saturation", {"per_axis", "norm"}) == "norm"
                                ? core::SaturationKind::kNorm
                                : core::SaturationKind::kPerAxis;
    }
  }
  if (const auto t = root["time"]) {
    check_map(t, "time", *map_keys("time"));
    if (const auto v = t["dt"]) s.dt = positive(v, "time.dt");
    if (const auto v = t["duration"]) s.duration = positive(v, "time.duration");
  }
  if (const auto m = root["metrics"]) {
    check_map(m, "metrics", *map_keys("metrics"));
    if (const auto v = m["threshold"]) s.threshold = positive(v, "metrics.threshold");
  }
  if (const auto r = root["record"]) {
    check_map(r, "record", *map_keys("record"));
    if (const auto v = r["every"]) {
      s.record_every = static_cast<int>(
          integer(v, "record.every", 0, std::numeric_limits<int>::max()));
    }
  }
  if (const auto p = root["plant"]) {
    check_map(p, "plant", *map_keys("plant"));
    if (const auto v = p["model"]) {
      s.plant = choice(v, "plant.model", {"ideal", "swerve"}) == "swerve" ? core::PlantKind::kSwerve
                                                                         : core::PlantKind::kIdeal;
    }
    if (const auto v = p["wheelbase"]) s.swerve.geometry.wheelbase = positive(v, "plant.wheelbase");
    if (const auto v = p["track"]) s.swerve.geometry.track = positive(v, "plant.track");
    if (const auto v = p["wheel_speed_max"]) s.swerve.wheel_speed_max = positive(v, "plant.wheel_speed_max");
    if (const auto v = p["steer_rate_max"]) s.swerve.steer_rate_max = positive(v, "plant.steer_rate_max");
    if (const auto v = p["k_theta"]) s.swerve.k_theta = positive(v, "plant.k_theta");
  }
  if (const auto v = root["seed"]) s.seed = unsigned64(v, "seed");
  if (const auto f = root["fallback"]) {
    check_map(f, "fallback", *map_keys("fallback"));
    if (const auto v = f["silent_after"]) {
      s.fallback.silent_after = static_cast<std::int64_t>(
          integer(v, "fallback.silent_after", 0, std::numeric_limits<std::int64_t>::max()));
    }
  }
  if (const auto r = root["realtime"]) {
    check_map(r, "realtime", *map_keys("realtime"));
    if (const auto v = r["control_hz"]) s.realtime.control_hz = positive(v, "realtime.control_hz");
    if (const auto v = r["plant_hz"]) s.realtime.plant_hz = positive(v, "realtime.plant_hz");
    if (const auto v = r["priority"]) s.realtime.priority = static_cast<int>(integer(v, "realtime.priority", 0, 98));
  }

  if (const auto net = root["network"]) {
    const int n = s.n();
    check_map(net, "network", *map_keys("network"));
    if (const auto v = net["default"]) s.network.default_spec = str_value(v, "network.default");
    if (const auto links = net["links"]) {
      if (!links.IsMap()) bad("network.links", links, "expected a map {\"2->1\": SPEC, ...}");
      for (const auto& kv : links) {
        const std::string name = kv.first.Scalar();
        const std::string key = "network.links." + name;
        check_link_name(name, key, n);
        if (!s.network.links.emplace(name, str_value(kv.second, key)).second) {
          fail(key, "duplicate key \"" + key + "\"");
        }
      }
    }
    if (const auto w = net["windows"]) {
      require_seq(w, "network.windows", "[{from, to, links, spec}, ...]");
      for (size_t j = 0; j < w.size(); ++j) {
        const std::string key = index("network.windows", j);
        check_map(w[j], key, *map_keys("network.windows[]"));
        core::NetworkWindow win;
        if (!w[j]["from"] || !w[j]["to"] || !w[j]["spec"]) {
          fail(key, key + " = " + show(w[j]) + " (from, to and spec are required)");
        }
        win.from = non_negative(w[j]["from"], key + ".from");
        win.to = number(w[j]["to"], key + ".to");
        if (!(win.to > win.from)) bad(key + ".to", w[j]["to"], "must be greater than from");
        win.spec = str_value(w[j]["spec"], key + ".spec");
        if (const auto l = w[j]["links"]) {
          if (l.IsScalar() && l.Scalar() == "all") {
            // empty = all links
          } else if (l.IsSequence()) {
            for (size_t m = 0; m < l.size(); ++m) {
              const std::string lk = index(key + ".links", m);
              win.links.push_back(str_value(l[m], lk));
              check_link_name(win.links.back(), lk, n);
            }
          } else {
            bad(key + ".links", l, "allowed: all | [\"2->1\", ...]");
          }
        }
        s.network.windows.push_back(win);
      }
    }
  }
  return s;
}

// ---------------------------------------------------------------------------------
// --set key.path=value

struct Step {
  bool is_index = false;
  std::string name;
  size_t idx = 0;
};

struct Override {
  std::string text;  // as given, for messages
  std::string path;  // "formation[0].L"
  std::vector<Step> steps;
  YAML::Node value;
};

[[noreturn]] void bad_set(const std::string& text, const std::string& why) {
  throw std::invalid_argument("--set " + text + ": " + why);
}

Override parse_override(const std::string& text) {
  Override o;
  o.text = text;
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) bad_set(text, "expected key.path=value (e.g. law.q=10)");
  o.path = text.substr(0, eq);
  try {
    o.value = YAML::Load(text.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    bad_set(text, "the value is not valid YAML: " + e.msg);
  }
  // Tokenise "a.b[2].c": names separated by '.', each followed by any number of [i].
  std::string schema;  // the path with "[]" for indices
  std::string shown;   // the path so far, for messages
  size_t i = 0;
  const std::string& p = o.path;
  while (i < p.size()) {
    size_t j = i;
    while (j < p.size() && p[j] != '.' && p[j] != '[') ++j;
    const std::string name = p.substr(i, j - i);
    if (name.empty()) bad_set(text, "empty key in \"" + p + "\"");
    const std::string parent_shown = shown.empty() ? "scenario" : shown;
    shown = join(shown, name);
    if (const auto* keys = map_keys(schema)) {
      bool ok = false;
      std::string list;
      for (const auto& k : *keys) {
        ok = ok || k == name;
        list += (list.empty() ? "" : ", ") + k;
      }
      if (!ok) bad_set(text, "unknown key \"" + shown + "\" (allowed: " + list + ")");
    } else if (!is_free_map(schema)) {
      bad_set(text, "\"" + parent_shown + "\" has no keys (it is a value or a list)");
    }
    schema = is_free_map(schema) ? schema + ".*" : join(schema, name);
    o.steps.push_back({false, name, 0});
    while (j < p.size() && p[j] == '[') {
      const auto close = p.find(']', j);
      size_t idx = 0;
      const auto r = std::from_chars(p.data() + j + 1,
                                     p.data() + (close == std::string::npos ? p.size() : close), idx);
      if (close == std::string::npos || close == j + 1 || r.ptr != p.data() + close) {
        bad_set(text, "bad list index in \"" + p + "\" (expected [0], [1], ...)");
      }
      if (!is_list(schema)) bad_set(text, "\"" + shown + "\" is not a list");
      shown = index(shown, idx);
      schema += "[]";
      o.steps.push_back({true, "", idx});
      j = close + 1;
    }
    if (j < p.size()) {
      if (p[j] != '.' || j + 1 == p.size()) bad_set(text, "bad key path \"" + p + "\"");
      ++j;
    }
    i = j;
  }
  return o;
}

// Writes o.value at o.steps[i..] below `node`; `defaults` is the default scenario's node
// at the same place, copied in when the path goes through a section the file left out
// (so `formation[0].L=2` edits the default formation rather than starting a new one).
void set_at(YAML::Node node, const YAML::Node& defaults, const Override& o, size_t i) {
  const Step& st = o.steps[i];
  const bool last = i + 1 == o.steps.size();
  YAML::Node child;
  YAML::Node def;
  if (!st.is_index) {
    if (!node.IsMap() && !node.IsNull()) bad_set(o.text, "the scenario there is not a map");
    if (last) {
      node[st.name] = o.value;
      return;
    }
    // A missing key of a const map is an invalid node, which reset() rejects.
    if (defaults.IsMap() && defaults[st.name]) def.reset(defaults[st.name]);
    if (!node[st.name] || node[st.name].IsNull()) {
      node[st.name] = def.IsDefined() && !def.IsNull()
                          ? YAML::Clone(def)
                          : YAML::Node(o.steps[i + 1].is_index ? YAML::NodeType::Sequence
                                                               : YAML::NodeType::Map);
    }
    child.reset(node[st.name]);
  } else {
    if (!node.IsSequence()) bad_set(o.text, "the scenario there is not a list");
    if (st.idx > node.size()) {
      bad_set(o.text, "index " + std::to_string(st.idx) + " out of range (the list has " +
                          std::to_string(node.size()) + " elements; [" +
                          std::to_string(node.size()) + "] appends)");
    }
    if (defaults.IsSequence() && st.idx < defaults.size()) def.reset(defaults[st.idx]);
    if (st.idx == node.size()) {
      node.push_back(last ? o.value
                          : YAML::Node(o.steps[i + 1].is_index ? YAML::NodeType::Sequence
                                                               : YAML::NodeType::Map));
      if (last) return;
    } else if (last) {
      node[st.idx] = o.value;
      return;
    }
    child.reset(node[st.idx]);
  }
  set_at(child, def, o, i + 1);
}

// The key an error is about, read from core's messages ("law.q = ...", "robots (count) = ...").
std::string key_of(const std::string& message) {
  const auto sp = message.find_first_of(" :");
  return message.substr(0, sp);
}

// True when `key` is `path` or lies below it.
bool under(const std::string& key, const std::string& path) {
  if (key.compare(0, path.size(), path) != 0) return false;
  return key.size() == path.size() || key[path.size()] == '.' || key[path.size()] == '[';
}

std::string attribute(const std::string& key, const std::string& text, const std::string& source,
                      const std::vector<Override>& ovs) {
  for (auto it = ovs.rbegin(); it != ovs.rend(); ++it) {
    // The key is what the --set wrote, lies below it, or is the section it edited.
    if (under(key, it->path) || under(it->path, key)) return "--set " + it->text + ": " + text;
  }
  return source + ": " + text;
}

std::string yaml_str(const std::string& s) { return nlohmann::json(s).dump(); }

}  // namespace

core::Scenario load_scenario_string(const std::string& yaml_text,
                                    const std::vector<std::string>& overrides,
                                    const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(source + ":" + std::to_string(e.mark.line + 1) + ":" +
                                std::to_string(e.mark.column + 1) + ": not valid YAML: " + e.msg);
  }
  if (!root.IsNull() && !root.IsMap()) {
    throw std::invalid_argument(source + ": expected a map of scenario keys at the top, got " +
                                show(root));
  }
  std::vector<Override> ovs;
  ovs.reserve(overrides.size());
  for (const auto& text : overrides) ovs.push_back(parse_override(text));
  if (!ovs.empty()) {
    if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
    const YAML::Node defaults = YAML::Load(scenario_to_yaml(core::Scenario{}));
    for (const auto& o : ovs) set_at(root, defaults, o, 0);
  }
  core::Scenario s;
  try {
    s = convert(root);
  } catch (const KeyError& e) {
    throw std::invalid_argument(attribute(e.key, e.text, source, ovs));
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(attribute(key_of(e.what()), e.what(), source, ovs));
  }
  try {
    s.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(attribute(key_of(e.what()), e.what(), source, ovs));
  }
  return s;
}

core::Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument("cannot open scenario file \"" + path + "\"");
  std::ostringstream text;
  text << in.rdbuf();
  const auto slash = path.find_last_of('/');
  return load_scenario_string(text.str(), overrides,
                              slash == std::string::npos ? path : path.substr(slash + 1));
}

std::string scenario_to_yaml(const core::Scenario& s) {
  const auto d = fmt_double;
  std::ostringstream y;
  y << "robots:\n";
  for (const auto& r : s.robots) y << "  - [" << d(r.x) << ", " << d(r.y) << ", " << d(r.theta) << "]\n";
  if (s.formation.empty()) {
    y << "formation: []\n";
  } else {
    y << "formation:\n";
    for (const auto& l : s.formation) y << "  - {L: " << d(l.L) << ", psi: " << d(l.psi) << "}\n";
  }
  y << "reference:\n";
  for (const auto& seg : s.reference) {
    y << "  - {";
    if (!std::isinf(seg.until)) y << "until: " << d(seg.until) << ", ";
    y << "v: [" << d(seg.v.x()) << ", " << d(seg.v.y()) << "]}\n";
  }
  y << "law: {name: " << core::to_string(s.law.kind) << ", q: " << d(s.law.q) << ", k: " << d(s.law.k)
    << ", kd: " << d(s.law.kd) << "}\n";
  y << "reading: " << core::to_string(s.reading) << "\n";
  y << "limits: {v_max: " << d(s.limits.v_max) << ", saturation: "
    << (s.limits.saturation == core::SaturationKind::kNorm ? "norm" : "per_axis") << "}\n";
  y << "time: {dt: " << d(s.dt) << ", duration: " << d(s.duration) << "}\n";
  y << "metrics: {threshold: " << d(s.threshold) << "}\n";
  y << "record: {every: " << s.record_every << "}\n";
  y << "plant: {model: " << core::to_string(s.plant) << ", wheelbase: " << d(s.swerve.geometry.wheelbase)
    << ", track: " << d(s.swerve.geometry.track) << ", wheel_speed_max: " << d(s.swerve.wheel_speed_max)
    << ", steer_rate_max: " << d(s.swerve.steer_rate_max) << ", k_theta: " << d(s.swerve.k_theta) << "}\n";
  y << "seed: " << s.seed << "\n";
  y << "fallback: {silent_after: " << s.fallback.silent_after << "}\n";
  y << "realtime: {control_hz: " << d(s.realtime.control_hz) << ", plant_hz: " << d(s.realtime.plant_hz)
    << ", priority: " << s.realtime.priority << "}\n";
  y << "network:\n  default: " << yaml_str(s.network.default_spec) << "\n";
  if (s.network.links.empty()) {
    y << "  links: {}\n";
  } else {
    y << "  links:\n";
    for (const auto& [k, v] : s.network.links) y << "    " << yaml_str(k) << ": " << yaml_str(v) << "\n";
  }
  if (s.network.windows.empty()) {
    y << "  windows: []\n";
  } else {
    y << "  windows:\n";
    for (const auto& w : s.network.windows) {
      y << "    - {from: " << d(w.from) << ", to: " << d(w.to) << ", links: ";
      if (w.links.empty()) {
        y << "all";
      } else {
        y << "[";
        for (size_t i = 0; i < w.links.size(); ++i) y << (i ? ", " : "") << yaml_str(w.links[i]);
        y << "]";
      }
      y << ", spec: " << yaml_str(w.spec) << "}\n";
    }
  }
  return y.str();
}

nlohmann::ordered_json scenario_to_json(const core::Scenario& s) {
  using json = nlohmann::ordered_json;
  json j;
  json robots = json::array();
  for (const auto& r : s.robots) robots.push_back({r.x, r.y, r.theta});
  j["robots"] = robots;
  json formation = json::array();
  for (const auto& l : s.formation) formation.push_back({{"L", l.L}, {"psi", l.psi}});
  j["formation"] = formation;
  json reference = json::array();
  for (const auto& seg : s.reference) {
    json o = {{"v", {seg.v.x(), seg.v.y()}}};
    if (!std::isinf(seg.until)) o["until"] = seg.until;
    reference.push_back(o);
  }
  j["reference"] = reference;
  j["law"] = {{"name", core::to_string(s.law.kind)}, {"q", s.law.q}, {"k", s.law.k}, {"kd", s.law.kd}};
  j["reading"] = core::to_string(s.reading);
  j["limits"] = {{"v_max", std::isinf(s.limits.v_max) ? json("inf") : json(s.limits.v_max)},
                 {"saturation", s.limits.saturation == core::SaturationKind::kNorm ? "norm" : "per_axis"}};
  j["time"] = {{"dt", s.dt}, {"duration", s.duration}};
  j["metrics"] = {{"threshold", s.threshold}};
  j["record"] = {{"every", s.record_every}};
  j["plant"] = {{"model", core::to_string(s.plant)},
                {"wheelbase", s.swerve.geometry.wheelbase},
                {"track", s.swerve.geometry.track},
                {"wheel_speed_max", s.swerve.wheel_speed_max},
                {"steer_rate_max", s.swerve.steer_rate_max},
                {"k_theta", s.swerve.k_theta}};
  j["seed"] = s.seed;
  j["fallback"] = {{"silent_after", s.fallback.silent_after}};
  j["realtime"] = {{"control_hz", s.realtime.control_hz}, {"plant_hz", s.realtime.plant_hz},
                   {"priority", s.realtime.priority}};
  json windows = json::array();
  for (const auto& w : s.network.windows) {
    windows.push_back({{"from", w.from},
                       {"to", w.to},
                       {"links", w.links.empty() ? json("all") : json(w.links)},
                       {"spec", w.spec}});
  }
  j["network"] = {{"default", s.network.default_spec}, {"links", s.network.links}, {"windows", windows}};
  return j;
}

}  // namespace cefc::io
