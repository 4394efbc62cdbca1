#include "netem/network.hpp"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace cefc::netem {

std::string link_key(int from, int to) {
  return std::to_string(from) + "->" + std::to_string(to);
}

std::pair<int, int> parse_link_key(std::string_view key, int n) {
  const std::string head = "link \"" + std::string(key) + "\": ";
  const auto arrow = key.find("->");
  auto parse_int = [&](std::string_view s, int& v) {
    if (s.empty()) return false;
    auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    return ec == std::errc() && p == s.data() + s.size();
  };
  int from = 0, to = 0;
  if (arrow == std::string_view::npos || !parse_int(key.substr(0, arrow), from) ||
      !parse_int(key.substr(arrow + 2), to))
    throw std::invalid_argument(head + "expected \"from->to\" such as \"2->1\"");
  for (int r : {from, to}) {
    if (r < 0 || r > n)
      throw std::invalid_argument(head + "robot " + std::to_string(r) +
                                  " does not exist (robots are 0.." + std::to_string(n) + ")");
  }
  if (std::abs(from - to) != 1)
    throw std::invalid_argument(head + "robots " + std::to_string(from) + " and " +
                                std::to_string(to) +
                                " are not chain neighbours (|from - to| must be 1)");
  return {from, to};
}

namespace {
Spec parse_field(const std::string& field, const std::string& text) {
  try {
    return parse_spec(text);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("network config: " + field + ": " + e.what());
  }
}
}  // namespace

Network::Network(const NetworkConfig& config, int n) : n_(n) {
  if (n < 1)
    throw std::invalid_argument("network config: n = " + std::to_string(n) +
                                ": need at least one follower");
  specs_.push_back(parse_field("default_spec", config.default_spec));
  for (const auto& [key, text] : config.links) {
    std::pair<int, int> l;
    try {
      l = parse_link_key(key, n);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("network config: links: ") + e.what());
    }
    specs_.push_back(parse_field("links[\"" + key + "\"]", text));
    overrides_[l] = specs_.size() - 1;
  }
  for (std::size_t w = 0; w < config.windows.size(); ++w) {
    const Window& win = config.windows[w];
    const std::string field = "windows[" + std::to_string(w) + "]";
    if (!std::isfinite(win.from_s) || !std::isfinite(win.to_s) || !(win.from_s < win.to_s))
      throw std::invalid_argument("network config: " + field + ": from_s = " +
                                  std::to_string(win.from_s) + ", to_s = " +
                                  std::to_string(win.to_s) +
                                  ": expected finite times with from_s < to_s");
    ParsedWindow pw{win.from_s, win.to_s, win.links.empty(), {}, 0};
    for (const std::string& key : win.links) {
      if (key == "all") {
        pw.all = true;
        continue;
      }
      try {
        pw.links.push_back(parse_link_key(key, n));
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument("network config: " + field + ".links: " + e.what());
      }
    }
    specs_.push_back(parse_field(field + ".spec", win.spec));
    pw.spec = specs_.size() - 1;
    windows_.push_back(std::move(pw));
  }
  for (int i = 0; i < n; ++i) {
    for (auto [f, t] : {std::pair{i, i + 1}, std::pair{i + 1, i}}) {
      const std::size_t idx = spec_index_at(f, t, -INFINITY);
      links_.emplace(std::pair{f, t}, LinkState{LinkModel(specs_[idx], config.seed, f, t), idx});
    }
  }
}

std::size_t Network::spec_index_at(int from, int to, double t_s) const {
  const std::pair<int, int> l{from, to};
  for (auto it = windows_.rbegin(); it != windows_.rend(); ++it) {
    if (!(t_s >= it->from_s && t_s < it->to_s)) continue;
    if (it->all) return it->spec;
    for (const auto& wl : it->links)
      if (wl == l) return it->spec;
  }
  const auto o = overrides_.find(l);
  return o != overrides_.end() ? o->second : 0;
}

const Spec& Network::spec_at(int from, int to, double t_s) const {
  return specs_[spec_index_at(from, to, t_s)];
}

Decision Network::decide(int from, int to, double now_s, std::size_t bytes) {
  auto it = links_.find({from, to});
  if (it == links_.end())
    throw std::out_of_range("netem: no link " + link_key(from, to));
  const std::size_t idx = spec_index_at(from, to, now_s);
  if (idx != it->second.spec) {
    it->second.model.set_spec(specs_[idx]);
    it->second.spec = idx;
  }
  return it->second.model.decide(now_s, bytes);
}

LinkModel& Network::link(int from, int to) {
  auto it = links_.find({from, to});
  if (it == links_.end()) throw std::out_of_range("netem: no link " + link_key(from, to));
  return it->second.model;
}

const LinkModel& Network::link(int from, int to) const {
  auto it = links_.find({from, to});
  if (it == links_.end()) throw std::out_of_range("netem: no link " + link_key(from, to));
  return it->second.model;
}

std::vector<std::pair<int, int>> Network::links() const {
  std::vector<std::pair<int, int>> out;
  for (const auto& kv : links_) out.push_back(kv.first);
  return out;
}

std::map<std::string, LinkCounters> Network::counters() const {
  std::map<std::string, LinkCounters> out;
  for (const auto& [l, st] : links_) out[link_key(l.first, l.second)] = st.model.counters();
  return out;
}

std::string counters_to_json(const std::map<std::string, LinkCounters>& counters) {
  std::ostringstream os;
  os << "{";
  bool first = true;
  for (const auto& [key, c] : counters) {
    os << (first ? "" : ", ") << "\"" << key << "\": {\"sent\": " << c.sent
       << ", \"delivered\": " << c.delivered << ", \"dropped\": " << c.dropped
       << ", \"limit_drops\": " << c.limit_drops << ", \"duplicated\": " << c.duplicated
       << ", \"reordered\": " << c.reordered << ", \"delayed\": " << c.delayed
       << ", \"corrupted\": " << c.corrupted << ", \"ce_marked\": " << c.ce_marked << "}";
    first = false;
  }
  os << "}";
  return os.str();
}

}  // namespace cefc::netem
