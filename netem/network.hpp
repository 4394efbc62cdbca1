// The impairment of a whole chain: one LinkModel per directed link between chain
// neighbours (i -> i+1 and i+1 -> i, robots 0..n, robot 0 the leader), each with its own
// seeded stream, and the spec in force for a link at time t:
//   the last listed window [from_s, to_s) that covers the link and t, else
//   the per-link override links["from->to"], else
//   default_spec ("" = no impairment).
// When the spec in force changes, the link switches like `tc qdisc change`
// (LinkModel::set_spec): queued packets, stream and counters carry over.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "netem/link_model.hpp"
#include "netem/spec.hpp"

namespace cefc::netem {

/// A time window in which `spec` applies to `links`.
struct Window {
  double from_s = 0.0;             ///< start [s], inclusive
  double to_s = 0.0;               ///< end [s], exclusive
  std::vector<std::string> links;  ///< "from->to" keys, or "all"; empty = all
  std::string spec;
};

struct NetworkConfig {
  std::string default_spec;                  ///< tc netem spec for every link
  std::map<std::string, std::string> links;  ///< "from->to" -> spec override
  std::vector<Window> windows;
  std::uint64_t seed = 0;
};

/// "from->to" (no spaces), e.g. "2->1".
std::string link_key(int from, int to);

/// Parses "from->to" and checks 0 <= from, to <= n and |from - to| == 1. Throws
/// std::invalid_argument naming the key.
std::pair<int, int> parse_link_key(std::string_view key, int n);

class Network {
 public:
  /// Robots 0..n (n followers). Parses and checks every spec, key and window; throws
  /// std::invalid_argument naming the field ("links[\"2->1\"]", "windows[0].to_s", ...).
  Network(const NetworkConfig& config, int n);

  /// The spec in force for from -> to at t_s.
  const Spec& spec_at(int from, int to, double t_s) const;

  /// Applies the spec in force at now_s to a packet of `bytes` on from -> to.
  /// Throws std::out_of_range when from -> to is not a chain link.
  Decision decide(int from, int to, double now_s, std::size_t bytes);

  LinkModel& link(int from, int to);
  const LinkModel& link(int from, int to) const;

  /// Every directed link, ordered by (from, to).
  std::vector<std::pair<int, int>> links() const;

  /// Counters of every link, keyed "from->to".
  std::map<std::string, LinkCounters> counters() const;

  int n() const { return n_; }

 private:
  struct ParsedWindow {
    double from_s, to_s;
    bool all;
    std::vector<std::pair<int, int>> links;
    std::size_t spec;
  };
  struct LinkState {
    LinkModel model;
    std::size_t spec;  // index into specs_ now applied
  };
  std::size_t spec_index_at(int from, int to, double t_s) const;

  int n_;
  std::vector<Spec> specs_;  // [0] = default
  std::map<std::pair<int, int>, std::size_t> overrides_;
  std::vector<ParsedWindow> windows_;
  std::map<std::pair<int, int>, LinkState> links_;
};

/// The counters as one JSON object: {"2->1": {"sent": .., ...}, ...}.
std::string counters_to_json(const std::map<std::string, LinkCounters>& counters);

}  // namespace cefc::netem
