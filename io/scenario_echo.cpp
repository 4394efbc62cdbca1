// core::Scenario -> YAML / JSON / the reference doc, every one derived from the table
// (core/scenario_schema.hpp).
#include <cmath>
#include <sstream>

#include "core/scenario_schema.hpp"
#include "io/scenario_io.hpp"
#include "io/scenario_yaml_util.hpp"

namespace cefc::io {
namespace {

using json = nlohmann::ordered_json;
namespace schema = core::schema;

json value_json(const schema::Value& v) {
  struct {
    json operator()(double d) const { return d; }
    json operator()(std::int64_t i) const { return i; }
    json operator()(std::uint64_t u) const { return u; }
    json operator()(const std::string& s) const { return s; }
    json operator()(const core::Pose2& p) const { return json::array({p.x, p.y, p.theta}); }
    json operator()(const core::Vec2& p) const { return json::array({p.x(), p.y()}); }
    json operator()(const std::vector<std::string>& l) const { return l.empty() ? json("all") : json(l); }
    json operator()(const std::map<std::string, std::string>& m) const {
      json o = json::object();
      for (const auto& [k, s] : m) o[k] = s;
      return o;
    }
  } visit;
  return std::visit(visit, v);
}

// The subtree at `path` (schema form), of list item `idx`; doubles stay doubles (inf too).
json tree(const core::Scenario& s, const std::string& path, size_t idx) {
  if (const schema::Param* p = schema::find_param(path)) return value_json(p->get(s, idx));
  if (const schema::List* l = schema::find_list(path)) {
    json a = json::array();
    for (size_t j = 0; j < l->size(s); ++j) a.push_back(tree(s, path + "[]", j));
    return a;
  }
  json o = json::object();
  for (const auto& name : schema::children(path)) {
    const std::string sp = detail::join(path, name);
    const schema::Param* p = schema::find_param(sp);
    if (p && p->part == schema::Part::kGenerator) continue;
    if (!p && sp == "chain") continue;
    if (p && (p->flags & schema::kOmitInf)) {
      const auto v = p->get(s, idx);
      if (std::get<double>(v) == INFINITY) continue;
    }
    o[name] = tree(s, sp, idx);
  }
  return o;
}

void fix_non_finite(json& j) {
  if (j.is_number_float() && !std::isfinite(j.get<double>())) {
    const double d = j.get<double>();
    j = std::isnan(d) ? "nan" : (d > 0 ? "inf" : "-inf");
  } else if (j.is_structured()) {
    for (auto& c : j) fix_non_finite(c);
  }
}

bool plain_key(const std::string& k) {
  if (k.empty()) return false;
  for (const char c : k) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') return false;
  }
  return true;
}

std::string flow(const json& j) {
  if (j.is_number_float()) return detail::yaml_double(j.get<double>());
  if (j.is_string()) return json(j.get<std::string>()).dump();
  if (j.is_array()) {
    std::string o = "[";
    for (size_t i = 0; i < j.size(); ++i) o += (i ? ", " : "") + flow(j[i]);
    return o + "]";
  }
  if (j.is_object()) {
    std::string o = "{";
    bool first = true;
    for (const auto& [k, v] : j.items()) {
      o += (first ? "" : ", ") + (plain_key(k) ? k : json(k).dump()) + ": " + flow(v);
      first = false;
    }
    return o + "}";
  }
  return j.dump();  // integers, booleans
}

// Block style where a value holds a non-empty list or map of lists/maps, flow inside.
void block(std::ostream& y, const json& j, const std::string& indent) {
  for (const auto& [k, v] : j.items()) {
    y << indent << (plain_key(k) ? k : json(k).dump()) << ":";
    bool nested = false;
    if (v.is_object()) {
      for (const auto& c : v) nested = nested || (c.is_structured() && !c.empty() && !c.is_array()) ||
                                       (c.is_array() && !c.empty() && c.front().is_object());
    }
    if (v.is_array() && !v.empty()) {
      y << "\n";
      for (const auto& item : v) y << indent << "  - " << flow(item) << "\n";
    } else if (nested) {
      y << "\n";
      block(y, v, indent + "  ");
    } else {
      y << " " << flow(v) << "\n";
    }
  }
}

}  // namespace

std::string scenario_to_yaml(const core::Scenario& s) {
  std::ostringstream y;
  block(y, tree(s, "", 0), "");
  return y.str();
}

nlohmann::ordered_json scenario_to_json(const core::Scenario& s) {
  json j = tree(s, "", 0);
  fix_non_finite(j);
  return j;
}

}  // namespace cefc::io
