// Internal to io/scenario_*.cpp: YAML scalar parsing and showing, the error that carries
// the key it is about (so that it can be blamed on the --set that wrote it) and its place
// in the file, and the list of every such error of one file (all are reported at once).
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>
#include <utility>
#include <vector>

namespace cefc::io::detail {

struct KeyError {
  std::string key;   // "law.q", "formation[1].L", "" for the document
  std::string text;  // the whole message, e.g. `law.q = -1 (must be ...)`
  YAML::Mark mark = YAML::Mark::null_mark();  // where in the file; null: not known
};
[[noreturn]] inline void fail(const std::string& key, const std::string& text,
                              const YAML::Mark& mark = YAML::Mark::null_mark()) {
  throw KeyError{key, text, mark};
}
/// The node's place in the file (null for a node made in code or an undefined one).
inline YAML::Mark mark_of(const YAML::Node& n) { return n.IsDefined() ? n.Mark() : YAML::Mark::null_mark(); }

/// Every mistake found in one document, in the order found.
struct Mistakes {
  std::vector<KeyError> list;
  void add(KeyError e) { list.push_back(std::move(e)); }
  bool empty() const { return list.empty(); }
};

/// Numbers as written, strings quoted, lists and maps in flow style, one line of <= 80.
std::string show(const YAML::Node& n);
[[noreturn]] void bad(const std::string& key, const YAML::Node& n, const std::string& allowed);
/// A plain YAML scalar that reads as a number in full (.inf, .nan included).
bool parse_double(const std::string& s, double& out);
bool is_inf_word(const std::string& s, double& out);
/// Shortest round-trip text of a double in YAML (.inf, -.inf, .nan).
std::string yaml_double(double v);

inline std::string join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}
inline std::string index(const std::string& path, size_t i) { return path + "[" + std::to_string(i) + "]"; }

}  // namespace cefc::io::detail
