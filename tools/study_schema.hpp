// The one table of a study file's keys: type, whether required, what is allowed and a
// description. The study loader (tools/study_spec.cpp) takes the allowed keys, their
// types and the required ones from it, and docs/reference/study.md is generated from it
// (study_reference_md(); a test fails when the committed file differs). The runs.csv
// columns that are metrics have a table of their own here too (csv_header uses it).
//
// Key paths: "base"; "cases[]" is one case of a list (a plain `cases:` list or one
// dimension of a `cases:` map); "cases[].name" its name; "grid.<key>" one swept key.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace cefc::tools::study_schema {

enum class Type : std::uint8_t {
  kString,     ///< a scalar, read as text
  kSetMap,     ///< {scenario.key: value, ...}, values as `--set` takes them
  kGridMap,    ///< {scenario.key: [value, ...], ...}
  kCases,      ///< a list of cases, or a map {dimension: [case, ...], ...}
  kValueList,  ///< [value, ...], non-empty, no value twice
};

struct Key {
  const char* key;
  Type type;
  bool required;
  const char* allowed;      ///< the rule, for errors and the docs
  const char* description;
};

const std::vector<Key>& keys();
/// The key at `path` ("base", "cases[].name"), or nullptr.
const Key* find(std::string_view path);
/// The keys directly below `parent` ("" the top, "cases[]" a case), in table order.
std::vector<std::string> children(std::string_view parent);
/// "title, base, set, grid, cases".
std::string allowed_children(std::string_view parent);

/// A metric column of runs.csv (after run_key and the swept columns).
struct Column {
  const char* name;
  const char* description;
};
const std::vector<Column>& metric_columns();

/// docs/reference/study.md.
std::string study_reference_md();

}  // namespace cefc::tools::study_schema
