// YAML text -> core::Scenario, driven by the parameter table (core/scenario_schema.hpp):
// which keys exist, their types and ranges come from it; --set overrides edit the YAML
// tree first; core::Scenario::check() gives the rules between keys.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstdlib>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <tuple>

#include <nlohmann/json.hpp>

#include "core/presets.hpp"
#include "core/scenario_schema.hpp"
#include "io/scenario_io.hpp"
#include "io/scenario_yaml_util.hpp"
#include "runtime/files.hpp"

namespace cefc::io {

namespace {

using core::Scenario;
using namespace detail;
namespace schema = core::schema;

// ---------------------------------------------------------------------------------
// Typed values of one key; each names the key path and the value when it rejects.

double number(const YAML::Node& n, const std::string& key) {
  double v = 0.0;
  if (!n.IsScalar()) bad(key, n, "expected a number");
  // Quoted numbers are strings, except the infinities JSON has no literal for.
  if (n.Tag() == "!" ? !is_inf_word(n.Scalar(), v) : !parse_double(n.Scalar(), v)) {
    bad(key, n, "expected a number");
  }
  return v;
}
std::int64_t integer(const YAML::Node& n, const std::string& key, std::int64_t lo, std::int64_t hi) {
  std::int64_t v = 0;
  if (!n.IsScalar() || n.Tag() == "!") bad(key, n, "expected an integer");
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
  if (!n.IsScalar() || n.Tag() == "!") bad(key, n, "expected an unsigned integer");
  const std::string& s = n.Scalar();
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size()) bad(key, n, "expected an unsigned integer");
  return v;
}
std::string str_value(const YAML::Node& n, const std::string& key) {
  if (!n.IsScalar()) bad(key, n, "expected a string");
  return n.Scalar();
}
double finite(const YAML::Node& n, const std::string& key) {
  const double v = number(n, key);
  if (!std::isfinite(v)) bad(key, n, "must be a finite number");
  return v;
}

schema::Value parse_leaf(const schema::Param& p, const YAML::Node& n, const std::string& key) {
  using schema::Type;
  schema::Value v;
  switch (p.type) {
    case Type::kNumber: v = number(n, key); break;
    case Type::kInteger: return integer(n, key, p.lo, p.hi);
    case Type::kUnsigned: return unsigned64(n, key);
    case Type::kChoice:
      if (!n.IsScalar()) bad(key, n, "allowed: " + schema::choice_list(p));
      v = n.Scalar();
      break;
    case Type::kString: return str_value(n, key);
    case Type::kPose: {
      if (!n.IsSequence() || n.size() < 2 || n.size() > 3) bad(key, n, "expected [x, y] or [x, y, theta]");
      core::Pose2 pose{finite(n[0], key + "[0]"), finite(n[1], key + "[1]"), 0.0};
      if (n.size() == 3) pose.theta = finite(n[2], key + "[2]");
      return pose;
    }
    case Type::kVec2:
      if (!n.IsSequence() || n.size() != 2) bad(key, n, "expected [x, y]");
      return core::Vec2(finite(n[0], key + "[0]"), finite(n[1], key + "[1]"));
    case Type::kLinkList: {
      std::vector<std::string> links;  // empty = all
      if (n.IsScalar() && n.Scalar() == "all") return links;
      if (!n.IsSequence()) bad(key, n, "allowed: all | [\"2->1\", ...]");
      for (size_t m = 0; m < n.size(); ++m) links.push_back(str_value(n[m], index(key, m)));
      return links;
    }
    case Type::kLinkMap: {
      std::map<std::string, std::string> links;
      if (!n.IsMap()) bad(key, n, "expected a map {\"2->1\": SPEC, ...}");
      for (const auto& kv : n) {
        const std::string name = kv.first.Scalar();
        const std::string k = key + "." + name;
        if (!links.emplace(name, str_value(kv.second, k)).second) fail(k, "duplicate key \"" + k + "\"");
      }
      return links;
    }
  }
  if (auto rule = schema::violation(p, v); !rule.empty()) bad(key, n, rule);
  return v;
}

// ---------------------------------------------------------------------------------
// Maps: every key must be in the table.

size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

/// `unknown key "law.gian" (did you mean "law.gain"? allowed: ...)`: the nearest allowed
/// keys (edit distance <= 1 + length / 4) first, then every allowed key in table order.
std::string unknown_key(const std::string& shown, const std::string& name,
                        const std::vector<std::string>& allowed) {
  std::vector<std::pair<size_t, std::string>> near;
  for (const auto& a : allowed) {
    const size_t d = edit_distance(name, a);
    if (d <= 1 + name.size() / 4 && d < name.size()) near.emplace_back(d, a);
  }
  std::stable_sort(near.begin(), near.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  std::string hint;
  for (size_t i = 0; i < near.size() && i < 3; ++i) hint += (i ? " or \"" : "did you mean \"") + near[i].second + "\"";
  if (!hint.empty()) hint += "? ";
  return "unknown key \"" + shown + "\" (" + hint + "allowed: " + list + ")";
}

// Reports every unknown or repeated key of n; false (reported) when n is not a map.
bool check_map(const YAML::Node& n, const std::string& path, const std::vector<std::string>& allowed,
               Mistakes& m) {
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  if (!n.IsMap()) {
    const std::string key = path.empty() ? "scenario" : path;
    m.add({key, key + " = " + show(n) + " (expected a map with keys " + list + ")", mark_of(n)});
    return false;
  }
  std::set<std::string> seen;
  for (const auto& kv : n) {
    const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : show(kv.first);
    if (std::find(allowed.begin(), allowed.end(), k) == allowed.end()) {
      m.add({join(path, k), unknown_key(join(path, k), k, allowed), mark_of(kv.first)});
    } else if (!seen.insert(k).second) {
      m.add({join(path, k), "duplicate key \"" + join(path, k) + "\"", mark_of(kv.first)});
    }
  }
  return true;
}

void load_map(const YAML::Node& n, const std::string& schema, const std::string& shown, Scenario& s,
              size_t idx, bool last, Mistakes& m);

// A list key: every item is read, each item's mistakes reported on their own.
void load_list(const YAML::Node& v, const schema::List& l, const std::string& sp, const std::string& sh,
               Scenario& s, Mistakes& m) {
  if (!v.IsSequence()) bad(sh, v, std::string("expected a list: ") + l.description);
  l.resize(s, 0);
  l.resize(s, v.size());
  const std::string item = sp + "[]";
  for (size_t j = 0; j < v.size(); ++j) {
    try {
      if (const schema::Param* leaf = schema::find_param(item)) {
        leaf->set(s, j, parse_leaf(*leaf, v[j], index(sh, j)));
      } else {
        load_map(v[j], item, index(sh, j), s, j, j + 1 == v.size(), m);
      }
    } catch (const KeyError& e) {
      m.add(e);
    }
  }
}

// One key `name` of the map n (see load_map).
void load_key(const YAML::Node& n, const std::string& name, const std::string& schema, const std::string& shown,
              Scenario& s, size_t idx, bool last, Mistakes& m) {
  const std::string sp = join(schema, name);
  const std::string sh = join(shown, name);
  const schema::Param* p = schema::find_param(sp);
  const YAML::Node v = n[name];
  if (!v) {
    if (p && ((p->flags & schema::kRequired) || ((p->flags & schema::kRequiredButLast) && !last))) {
      fail(sh, sh + " missing (required on every item" +
                   ((p->flags & schema::kRequired) ? std::string(")") : " but the last)"), mark_of(n));
    }
    return;
  }
  if (sp == "chain") return;  // the generator, read by convert()
  if (p) {
    p->set(s, idx, parse_leaf(*p, v, sh));
  } else if (const schema::List* l = schema::find_list(sp)) {
    load_list(v, *l, sp, sh, s, m);
  } else {
    load_map(v, sp, sh, s, idx, last, m);
  }
}

// One map of the tree at `schema` (its path with "[]" for indices), shown as `shown`;
// `idx` is the index of the list item it belongs to, `last` whether that item is the last.
// Every key is read; each mistake is added to m and the key keeps its default.
void load_map(const YAML::Node& n, const std::string& schema, const std::string& shown, Scenario& s,
              size_t idx, bool last, Mistakes& m) {
  const auto keys = schema::children(schema);
  if (!check_map(n, shown, keys, m)) return;
  for (const auto& name : keys) {
    try {
      load_key(n, name, schema, shown, s, idx, last, m);
    } catch (const KeyError& e) {
      m.add(e);
    }
  }
}

// The chain generator's section: every key read (mistakes added to m), then the chain
// made when all were good.
void load_chain(const YAML::Node& root, Scenario& s, Mistakes& m) {
  const YAML::Node c = root["chain"];
  if (root["robots"] || root["formation"]) {
    m.add({"chain", "chain cannot be combined with robots or formation (chain generates both)", mark_of(c)});
    return;
  }
  if (!check_map(c, "chain", schema::children("chain"), m)) return;
  const size_t before = m.list.size();
  auto get = [&](const char* name) {
    const std::string key = std::string("chain.") + name;
    const schema::Param& p = *schema::find_param(key);
    try {
      return c[name] ? parse_leaf(p, c[name], key) : parse_leaf(p, YAML::Load(p.fixed_default), key);
    } catch (const KeyError& e) {
      m.add(e);
      return parse_leaf(p, YAML::Load(p.fixed_default), key);
    }
  };
  const auto n = std::get<std::int64_t>(get("n"));
  const core::Link link{std::get<double>(get("spacing")), std::get<double>(get("psi"))};
  const auto leader = std::get<core::Pose2>(get("leader"));
  const auto step = std::get<core::Vec2>(get("step"));
  if (m.list.size() == before) core::generate_chain(s, static_cast<int>(n), leader, step, link);
}

Scenario convert(const YAML::Node& root_in, Mistakes& m) {
  Scenario s;
  const YAML::Node root = root_in.IsNull() ? YAML::Node(YAML::NodeType::Map) : root_in;
  load_map(root, "", "", s, 0, true, m);
  if (root["chain"]) load_chain(root, s, m);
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

// A path below `schema` may index it: a list, or a leaf that is a list ([x, y], links).
bool indexable(const std::string& schema) {
  if (schema::find_list(schema)) return true;
  const schema::Param* p = schema::find_param(schema);
  return p && (p->type == schema::Type::kPose || p->type == schema::Type::kVec2 ||
               p->type == schema::Type::kLinkList);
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
  bool free_map = false;
  size_t i = 0;
  const std::string& p = o.path;
  while (i < p.size()) {
    size_t j = i;
    // A free map's key ("2->1") may hold anything but '.' and '['.
    while (j < p.size() && p[j] != '.' && p[j] != '[') ++j;
    const std::string name = p.substr(i, j - i);
    if (name.empty()) bad_set(text, "empty key in \"" + p + "\"");
    const std::string parent_shown = shown.empty() ? "scenario" : shown;
    shown = join(shown, name);
    const auto keys = schema::children(schema);
    const schema::Param* parent = schema::find_param(schema);
    if (parent && parent->type == schema::Type::kLinkMap && !free_map) {
      free_map = true;
      schema += ".*";
    } else if (!keys.empty() && !free_map) {
      if (std::find(keys.begin(), keys.end(), name) == keys.end()) {
        bad_set(text, unknown_key(shown, name, keys));
      }
      schema = join(schema, name);
    } else {
      bad_set(text, "\"" + parent_shown + "\" has no keys (it is a value or a list)");
    }
    o.steps.push_back({false, name, 0});
    while (j < p.size() && p[j] == '[') {
      const auto close = p.find(']', j);
      size_t idx = 0;
      const char* end = p.data() + (close == std::string::npos ? p.size() : close);
      const auto r = std::from_chars(p.data() + j + 1, end, idx);
      if (close == std::string::npos || close == j + 1 || r.ptr != end) {
        bad_set(text, "bad list index in \"" + p + "\" (expected [0], [1], ...)");
      }
      if (r.ec != std::errc()) bad_set(text, "list index in \"" + p + "\" out of range");
      if (!indexable(schema)) bad_set(text, "\"" + shown + "\" is not a list");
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
                          : YAML::Node(o.steps[i + 1].is_index ? YAML::NodeType::Sequence : YAML::NodeType::Map);
    }
    child.reset(node[st.name]);
  } else {
    if (!node.IsSequence()) bad_set(o.text, "the scenario there is not a list");
    if (st.idx > node.size()) {
      bad_set(o.text, "index " + std::to_string(st.idx) + " out of range (the list has " +
                          std::to_string(node.size()) + " elements; [" + std::to_string(node.size()) +
                          "] appends)");
    }
    if (defaults.IsSequence() && st.idx < defaults.size()) def.reset(defaults[st.idx]);
    if (st.idx == node.size()) {
      node.push_back(last ? o.value
                          : YAML::Node(o.steps[i + 1].is_index ? YAML::NodeType::Sequence : YAML::NodeType::Map));
      if (last) return;
    } else if (last) {
      node[st.idx] = o.value;
      return;
    }
    child.reset(node[st.idx]);
  }
  set_at(child, def, o, i + 1);
}

// True when `key` is `path` or lies below it.
bool under(const std::string& key, const std::string& path) {
  if (key.compare(0, path.size(), path) != 0) return false;
  return key.size() == path.size() || key[path.size()] == '.' || key[path.size()] == '[';
}

// Where key lies in the file: its node's mark, else its nearest ancestor's in `root`.
YAML::Mark mark_at(const YAML::Node& root, const std::string& key) {
  YAML::Node at;
  at.reset(root);
  YAML::Mark best = mark_of(root);
  size_t i = 0;
  while (i < key.size() && at.IsDefined()) {
    const YAML::Node cur = at;  // const: a lookup never adds a key
    size_t j = i;
    YAML::Node next;
    if (key[i] == '[') {
      j = key.find(']', i);
      if (j == std::string::npos || !cur.IsSequence()) break;
      const size_t idx = std::strtoul(key.c_str() + i + 1, nullptr, 10);
      if (idx >= cur.size()) break;
      next.reset(cur[idx]);
      ++j;
    } else {
      while (j < key.size() && key[j] != '.' && key[j] != '[') ++j;
      const std::string name = key.substr(i, j - i);
      if (!cur.IsMap() || !cur[name]) break;
      next.reset(cur[name]);
    }
    at.reset(next);
    if (!mark_of(at).is_null()) best = mark_of(at);
    i = j < key.size() && key[j] == '.' ? j + 1 : j;
  }
  return best;
}

// The message of one mistake: blamed on the --set that wrote its key, else on the file
// with its line and column ("scenario.yaml:3:7: ..."), on one line.
std::string attribute(const KeyError& e, const std::string& source, const std::vector<Override>& ovs) {
  std::string text = e.text;
  std::replace(text.begin(), text.end(), '\n', ' ');
  for (auto it = ovs.rbegin(); it != ovs.rend(); ++it) {
    // The key is what the --set wrote, lies below it, or is the section it edited.
    if (under(e.key, it->path) || under(it->path, e.key)) return "--set " + it->text + ": " + text;
  }
  if (e.mark.is_null()) return source + ": " + text;
  return source + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) + ": " + text;
}

// "time" of "time.dt", "robots" of "robots[1][0]".
std::string section(const std::string& key) { return key.substr(0, key.find_first_of(".[")); }

// The cross-key rules broken (Scenario::check), except those in the section of a key that
// already has a mistake: that key kept its default, which may be what breaks the rule.
void add_rule_mistakes(const Scenario& s, const YAML::Node& root, Mistakes& m) {
  const size_t per_key = m.list.size();
  for (const auto& err : s.check()) {
    bool related = false;
    for (size_t i = 0; i < per_key && !related; ++i) related = section(err.key) == section(m.list[i].key);
    if (!related) m.add({err.key, core::to_string(err), mark_at(root, err.key)});
  }
}

constexpr size_t kMaxMistakesShown = 20;

// The line of one mistake and where it sorts: the file's mistakes by place, then those
// without one, then those of the --set options.
struct Shown {
  std::tuple<int, int, int> order;
  std::string text;
};

Shown shown(const KeyError& e, const std::string& source, const std::vector<Override>& ovs) {
  std::string text = attribute(e, source, ovs);
  if (text.rfind("--set ", 0) == 0) return {{2, 0, 0}, std::move(text)};
  if (e.mark.is_null()) return {{1, 0, 0}, std::move(text)};
  return {{0, e.mark.line, e.mark.column}, std::move(text)};
}

// Every mistake, one line each, in the order of the file (then those without a place,
// then the --set options').
[[noreturn]] void throw_mistakes(const Mistakes& m, const std::string& source, const std::vector<Override>& ovs) {
  std::vector<Shown> lines;
  for (const auto& e : m.list) lines.push_back(shown(e, source, ovs));
  std::stable_sort(lines.begin(), lines.end(), [](const Shown& a, const Shown& b) { return a.order < b.order; });
  std::string text;
  for (size_t i = 0; i < lines.size() && i < kMaxMistakesShown; ++i) {
    if (i > 0) text += '\n';
    text += lines[i].text;
  }
  if (lines.size() > kMaxMistakesShown) {
    text += '\n';
    text += source + ": ... and " + std::to_string(lines.size() - kMaxMistakesShown) + " more mistakes";
  }
  throw std::invalid_argument(text);
}

}  // namespace

core::Scenario load_scenario_string(const std::string& yaml_text, const std::vector<std::string>& overrides,
                                    const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(source + ":" + std::to_string(e.mark.line + 1) + ":" +
                                std::to_string(e.mark.column + 1) + ": not valid YAML: " + e.msg);
  }
  if (!root.IsNull() && !root.IsMap()) {
    throw std::invalid_argument(source + ": expected a map of scenario keys at the top, got " + show(root));
  }
  std::vector<Override> ovs;
  ovs.reserve(overrides.size());
  for (const auto& text : overrides) ovs.push_back(parse_override(text));
  if (!ovs.empty()) {
    if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
    const YAML::Node defaults = YAML::Load(scenario_to_yaml(core::Scenario{}));
    for (const auto& o : ovs) set_at(root, defaults, o, 0);
  }
  Mistakes m;
  const core::Scenario s = convert(root, m);
  add_rule_mistakes(s, root, m);
  if (!m.empty()) throw_mistakes(m, source, ovs);
  return s;
}

core::Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides) {
  // Refused before parsing when larger than runtime::kMaxInputFileBytes.
  const std::string text = runtime::read_input_file(path, "scenario file");
  const auto slash = path.find_last_of('/');
  const std::string source = slash == std::string::npos ? path : path.substr(slash + 1);
  bool blank = true;
  try {
    blank = YAML::Load(text).IsNull();
  } catch (const YAML::Exception&) {
    blank = false;  // load_scenario_string reports it with its place
  }
  if (blank) {
    throw std::invalid_argument(source + ": no scenario keys in the file (write {} for the paper's scenario)");
  }
  return load_scenario_string(text, overrides, source);
}

}  // namespace cefc::io
