// The one parameter table of a scenario: every key with its type, range, unit, part
// (method, run, or the `chain` generator), description and accessors into core::Scenario.
//
// Everything else is derived from it: io/'s YAML loader and --set (which keys exist,
// their types and ranges), the YAML and JSON echoes, Scenario::check() (the ranges), and
// docs/scenario.md (io::scenario_reference_md(); a test fails when the committed file
// differs). A key's default is the default member initializer of its struct field, read
// through the accessor from Scenario{}: there is no second copy.
//
// Key paths: "law.q"; "formation[].L" is the L of every formation item (formation[i]);
// "robots[]" is every pose; "network.links" is a map from a link name to a spec.
// The accessors take the list index (ignored for keys outside lists). Pure C++: no YAML.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "core/scenario.hpp"

namespace cefc::core::schema {

enum class Type : std::uint8_t {
  kNumber,    ///< double
  kInteger,   ///< std::int64_t in [lo, hi]
  kUnsigned,  ///< std::uint64_t
  kChoice,    ///< one of `choices` ("a|b|c"), held as std::string
  kString,    ///< std::string
  kPose,      ///< [x, y] or [x, y, theta]
  kVec2,      ///< [x, y]
  kLinkList,  ///< `all` (empty list) or ["2->1", ...]
  kLinkMap,   ///< {"2->1": SPEC, ...}
};
enum class Rule : std::uint8_t {
  kNone,           ///< any number (kNumber), any value otherwise
  kFinite,         ///< a finite number (kPose/kVec2: every component)
  kPositive,       ///< a finite number > 0
  kNonNegative,    ///< a finite number >= 0
  kPositiveOrInf,  ///< a number > 0, .inf allowed
  kRange,          ///< kInteger in [lo, hi]
};
enum class Part : std::uint8_t { kMethod, kRun, kGenerator };

/// Flags of a list item key.
enum Flag : unsigned {
  kRequired = 1u,         ///< every item must give it
  kRequiredButLast = 2u,  ///< every item but the last must give it
  kOmitInf = 4u,          ///< the echo leaves it out when it is +inf (the default)
};

using Value = std::variant<double, std::int64_t, std::uint64_t, std::string, Pose2, Vec2,
                           std::vector<std::string>, std::map<std::string, std::string>>;

struct Param {
  const char* key;
  Type type;
  Rule rule;
  std::int64_t lo;          ///< kRange
  std::int64_t hi;          ///< kRange
  const char* choices;      ///< kChoice: "a|b|c"
  const char* unit;         ///< "m", "s", "Hz", "-", ...
  Part part;
  unsigned flags;
  const char* fixed_default;  ///< generator keys only (they have no field), as YAML
  const char* description;
  Value (*get)(const Scenario&, std::size_t);  ///< nullptr for generator keys
  void (*set)(Scenario&, std::size_t, const Value&);
  bool (*applies)(const Scenario&);  ///< nullptr: always checked by Scenario::check()
};

/// A list whose items are keys "<key>[]..." of the table.
struct List {
  const char* key;  ///< "formation"
  Part part;
  const char* description;
  std::size_t (*size)(const Scenario&);
  void (*resize)(Scenario&, std::size_t);
};

/// Sections (maps) in their documented order, with a one-line description.
struct Section {
  const char* key;  ///< "law", "network.windows[]"
  const char* description;
};

const std::vector<Param>& params();
const std::vector<List>& lists();
const std::vector<Section>& sections();

const Param* find_param(std::string_view key);
const List* find_list(std::string_view key);
/// The names below `path` ("" = the top, "formation[]" = a formation item), in order.
std::vector<std::string> children(std::string_view path);

/// Calls fn(key, value) with p's value in s (p.get must not be null); for a list key
/// ("formation[].L") once per item of the list, the index written in ("formation[1].L").
template <class F>
void for_each_value(const Scenario& s, const Param& p, F&& fn) {
  const std::string key = p.key;
  const auto brackets = key.find("[]");
  if (brackets == std::string::npos) {
    fn(key, p.get(s, 0));
    return;
  }
  const std::string list = key.substr(0, brackets);
  const List* l = find_list(list);
  const std::size_t n = l != nullptr ? l->size(s) : 0;
  for (std::size_t i = 0; i < n; ++i) {
    fn(list + "[" + std::to_string(i) + "]" + key.substr(brackets + 2), p.get(s, i));
  }
}

/// The rule `v` breaks ("must be a finite number > 0"), or "" when it keeps it.
std::string violation(const Param& p, const Value& v);
/// The rule as a phrase for the docs ("> 0, finite"); "" for none.
std::string rule_text(const Param& p);
/// "baseline | coupled | adaptive".
std::string choice_list(const Param& p);
/// A value as text: numbers in shortest round-trip form (integral ones without an
/// exponent below 1e15), inf/nan as inf/nan, strings JSON-quoted, lists in brackets.
std::string value_text(const Value& v);
std::string number_text(double v);

/// "i->j" between neighbours in a chain of n followers (j in 1..n, |i - j| = 1).
bool is_link_name(const std::string& name, int n);

}  // namespace cefc::core::schema
