// Internal helpers of the scenario loader and echo (io/scenario_yaml_util.hpp).
#include "io/scenario_yaml_util.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <set>
#include <system_error>

#include <nlohmann/json.hpp>

namespace cefc::io {
namespace detail {

std::string yaml_double(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest round trip
  return std::string(buf, r.ptr);
}

bool is_inf_word(const std::string& s, double& out) {
  static const std::set<std::string> pos{".inf", ".Inf", ".INF", "+.inf", "+.Inf", "+.INF",
                                         "inf", "+inf", "Infinity", "infinity"};
  static const std::set<std::string> neg{"-.inf", "-.Inf", "-.INF", "-inf", "-Infinity", "-infinity"};
  if (pos.count(s)) { out = std::numeric_limits<double>::infinity(); return true; }
  if (neg.count(s)) { out = -std::numeric_limits<double>::infinity(); return true; }
  return false;
}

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

namespace {
bool is_quoted(const YAML::Node& n) { return n.IsScalar() && n.Tag() == "!"; }
}  // namespace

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
  std::replace(t.begin(), t.end(), '\n', ' ');
  if (t.size() > 80) t = t.substr(0, 77) + "...";
  return t;
}

void bad(const std::string& key, const YAML::Node& n, const std::string& allowed) {
  fail(key, key + " = " + show(n) + " (" + allowed + ")", mark_of(n));
}

}  // namespace detail

}  // namespace cefc::io
