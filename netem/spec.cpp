#include "netem/spec.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <climits>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace cefc::netem {

std::uint32_t probability_to_u32(double p) {
  return static_cast<std::uint32_t>(std::rint(p * static_cast<double>(UINT32_MAX)));
}

double u32_to_probability(std::uint32_t u) {
  return static_cast<double>(u) / static_cast<double>(UINT32_MAX);
}

bool Spec::is_identity() const {
  const bool no_loss = loss_model == LossModel::kRandom ? loss == 0 : false;
  return latency_ns == 0 && jitter_ns == 0 && no_loss && corrupt == 0 && duplicate == 0 &&
         reorder == 0 && rate_bytes_per_s == 0;
}

namespace {

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) !=
        std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  }
  return true;
}

/// Splits "number suffix"; false when there is no leading number.
bool split_number(std::string_view tok, double& value, std::string_view& suffix) {
  const char* first = tok.data();
  const char* last = tok.data() + tok.size();
  if (first != last && *first == '+') return false;
  auto [ptr, ec] = std::from_chars(first, last, value);
  if (ec != std::errc() || !std::isfinite(value)) return false;
  suffix = std::string_view(ptr, static_cast<std::size_t>(last - ptr));
  return true;
}

class Parser {
 public:
  explicit Parser(std::string_view text) : text_(text) {
    std::size_t i = 0;
    while (i < text.size()) {
      while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
      std::size_t j = i;
      while (j < text.size() && !std::isspace(static_cast<unsigned char>(text[j]))) ++j;
      if (j > i) tokens_.emplace_back(text.substr(i, j - i));
      i = j;
    }
  }

  Spec parse() {
    Spec s;
    s.text = std::string(text_);
    bool seen_delay = false, seen_loss = false, seen_dup = false, seen_reorder = false;
    bool seen_corrupt = false, seen_rate = false, seen_limit = false, seen_dist = false;
    bool seen_gap = false;
    std::size_t dist_at = 0, reorder_at = 0, gap_at = 0, ecn_at = 0;
    while (pos_ < tokens_.size()) {
      const std::size_t at = pos_;
      const std::string_view kw = tokens_[pos_++];
      if (kw == "limit") {
        once(seen_limit, at);
        s.limit = take_u32("a packet count such as 1000");
      } else if (kw == "delay" || kw == "latency") {
        once(seen_delay, at);
        s.latency_ns = take_time();
        if (next_is_number()) {
          // The kernel's tabledist takes a signed 32-bit sigma (ns): it caps there.
          s.jitter_ns = std::min<std::int64_t>(take_time(), INT32_MAX);
          if (next_is_number()) s.delay_corr = take_percent("a correlation such as 25%");
        }
      } else if (kw == "distribution") {
        once(seen_dist, at);
        dist_at = at;
        const std::string_view name = take("a distribution: uniform, normal, pareto, paretonormal");
        if (name == "uniform") s.distribution = Distribution::kUniform;
        else if (name == "normal") s.distribution = Distribution::kNormal;
        else if (name == "pareto") s.distribution = Distribution::kPareto;
        else if (name == "paretonormal") s.distribution = Distribution::kParetoNormal;
        else fail(pos_ - 1, "expected a distribution: uniform, normal, pareto, paretonormal");
      } else if (kw == "loss" || kw == "drop") {
        once(seen_loss, at);
        parse_loss(s);
      } else if (kw == "ecn") {
        s.ecn = true;
        ecn_at = at;
      } else if (kw == "corrupt") {
        once(seen_corrupt, at);
        s.corrupt = take_percent("a probability such as 1%");
        if (next_is_number()) s.corrupt_corr = take_percent("a correlation such as 25%");
      } else if (kw == "duplicate") {
        once(seen_dup, at);
        s.duplicate = take_percent("a probability such as 1%");
        if (next_is_number()) s.dup_corr = take_percent("a correlation such as 25%");
      } else if (kw == "reorder") {
        once(seen_reorder, at);
        reorder_at = at;
        s.reorder = take_percent("a probability such as 25%");
        if (next_is_number()) s.reorder_corr = take_percent("a correlation such as 50%");
      } else if (kw == "gap") {
        once(seen_gap, at);
        gap_at = at;
        s.gap = take_u32("a packet count such as 5");
      } else if (kw == "rate") {
        once(seen_rate, at);
        parse_rate(s);
      } else {
        fail(at,
             "expected a netem keyword (delay, distribution, loss, duplicate, reorder, gap, "
             "corrupt, ecn, rate, limit)");
      }
    }
    // tc's cross-checks (q_netem.c), with tc's wording where it has one.
    if (s.reorder != 0) {
      if (s.latency_ns == 0)
        fail(reorder_at, "reordering not possible without specifying some delay");
      if (s.gap == 0) s.gap = 1;
    } else if (s.gap > 0) {
      fail(gap_at, "gap specified without reorder probability");
    }
    if (seen_dist && (s.latency_ns == 0 || s.jitter_ns == 0))
      fail(dist_at, "distribution specified but no latency and jitter values");
    if (s.ecn && s.loss == 0 && s.loss_model == LossModel::kRandom)
      fail(ecn_at, "ecn requested without loss model");
    return s;
  }

 private:
  [[noreturn]] void fail(std::size_t index, const std::string& what) const {
    std::string msg = "netem spec \"" + std::string(text_) + "\": token " +
                      std::to_string(index + 1) + " ";
    if (index < tokens_.size()) msg += "\"" + std::string(tokens_[index]) + "\"";
    else msg += "(end of spec)";
    throw std::invalid_argument(msg + ": " + what);
  }

  void once(bool& seen, std::size_t at) const {
    if (seen) fail(at, "given twice");
    seen = true;
  }

  std::string_view take(const char* expected) {
    if (pos_ >= tokens_.size()) fail(pos_, std::string("expected ") + expected);
    return tokens_[pos_++];
  }

  bool next_is_number(bool allow_sign = false) const {
    if (pos_ >= tokens_.size()) return false;
    const char c = tokens_[pos_][0];
    return std::isdigit(static_cast<unsigned char>(c)) || c == '.' || (allow_sign && c == '-');
  }

  std::int64_t take_time() {
    const char* expected = "expected a time such as 50ms";
    const std::string_view tok = take("a time such as 50ms");
    double v = 0.0;
    std::string_view suf;
    if (!split_number(tok, v, suf) || v < 0.0) fail(pos_ - 1, expected);
    double us = v;  // bare number: microseconds (tc's get_time)
    if (suf.empty() || iequals(suf, "us") || iequals(suf, "usec") || iequals(suf, "usecs")) {
    } else if (iequals(suf, "ms") || iequals(suf, "msec") || iequals(suf, "msecs")) {
      us = v * 1e3;
    } else if (iequals(suf, "s") || iequals(suf, "sec") || iequals(suf, "secs")) {
      us = v * 1e6;
    } else {
      fail(pos_ - 1, expected);
    }
    // tc keeps an unsigned 32-bit count of microseconds (truncating).
    if (us >= 4294967296.0) fail(pos_ - 1, "time too large (tc's limit is 4294 s)");
    return static_cast<std::int64_t>(static_cast<std::uint32_t>(us)) * 1000;
  }

  double take_fraction(const char* expected) {
    const std::string_view tok = take(expected);
    double v = 0.0;
    std::string_view suf;
    if (!split_number(tok, v, suf) || !(suf.empty() || suf == "%"))
      fail(pos_ - 1, std::string("expected ") + expected);
    if (v < 0.0 || v > 100.0)
      fail(pos_ - 1, std::string("expected ") + expected + " between 0% and 100%");
    return v / 100.0;
  }

  std::uint32_t take_percent(const char* expected) {
    return probability_to_u32(take_fraction(expected));
  }

  std::uint32_t take_u32(const char* expected) {
    const std::string_view tok = take(expected);
    std::uint32_t v = 0;
    auto [ptr, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), v);
    if (ec != std::errc() || ptr != tok.data() + tok.size())
      fail(pos_ - 1, std::string("expected ") + expected);
    return v;
  }

  std::int32_t take_s32(const char* expected) {
    const std::string_view tok = take(expected);
    std::int32_t v = 0;
    auto [ptr, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), v);
    if (ec != std::errc() || ptr != tok.data() + tok.size())
      fail(pos_ - 1, std::string("expected ") + expected);
    return v;
  }

  void parse_loss(Spec& s) {
    const char* model_expected = "expected random, state, gemodel or a probability such as 1%";
    if (pos_ >= tokens_.size()) fail(pos_, model_expected);
    const std::string_view m = tokens_[pos_];
    if (next_is_number()) {  // the old syntax: loss P [CORR]
      parse_random_loss(s);
    } else if (m == "random") {
      ++pos_;
      parse_random_loss(s);
    } else if (m == "state") {
      ++pos_;
      const double p13 = take_fraction("a probability p13 such as 5%");
      auto& g = s.four_state;
      g.p13 = probability_to_u32(p13);
      g.p31 = probability_to_u32(1.0 - p13);
      g.p32 = 0;
      g.p23 = UINT32_MAX;
      g.p14 = 0;
      s.loss_model = LossModel::kFourState;
      if (next_is_number()) g.p31 = take_percent("a probability p31");
      if (next_is_number()) g.p32 = take_percent("a probability p32");
      if (next_is_number()) g.p23 = take_percent("a probability p23");
      if (next_is_number()) g.p14 = take_percent("a probability p14");
    } else if (m == "gemodel") {
      ++pos_;
      const double p = take_fraction("a probability p such as 1%");
      auto& ge = s.gilbert_elliott;
      ge.p = probability_to_u32(p);
      ge.r = probability_to_u32(1.0 - p);
      ge.h = 0;  // tc's 1-h = 100 %: every packet in Bad is lost
      ge.k1 = 0;
      s.loss_model = LossModel::kGilbertElliott;
      if (next_is_number()) ge.r = take_percent("a probability r");
      if (next_is_number()) ge.h = UINT32_MAX - take_percent("a probability 1-h");
      if (next_is_number()) ge.k1 = take_percent("a probability 1-k");
    } else {
      fail(pos_, model_expected);
    }
  }

  void parse_random_loss(Spec& s) {
    s.loss_model = LossModel::kRandom;
    s.loss = take_percent("a probability such as 1%");
    if (next_is_number()) s.loss_corr = take_percent("a correlation such as 25%");
  }

  void parse_rate(Spec& s) {
    const char* expected = "expected a rate such as 1mbit";
    const std::string_view tok = take("a rate such as 1mbit");
    double v = 0.0;
    std::string_view suf;
    if (!split_number(tok, v, suf) || v < 0.0) fail(pos_ - 1, expected);
    struct Unit {
      const char* name;
      double bits;
    };
    static constexpr Unit kUnits[] = {
        {"bit", 1.0},         {"kibit", 1024.0},       {"kbit", 1e3},
        {"mibit", 1048576.0}, {"mbit", 1e6},           {"gibit", 1073741824.0},
        {"gbit", 1e9},        {"tibit", 1099511627776.0}, {"tbit", 1e12},
        {"bps", 8.0},         {"kibps", 8.0 * 1024.0}, {"kbps", 8e3},
        {"mibps", 8.0 * 1048576.0}, {"mbps", 8e6},     {"gibps", 8.0 * 1073741824.0},
        {"gbps", 8e9},        {"tibps", 8.0 * 1099511627776.0}, {"tbps", 8e12}};
    double bits = v;  // bare number: bit/s
    if (!suf.empty()) {
      bool found = false;
      for (const Unit& u : kUnits) {
        if (iequals(suf, u.name)) {
          bits = v * u.bits;
          found = true;
          break;
        }
      }
      if (!found) fail(pos_ - 1, expected);
    }
    const double bytes = bits / 8.0;
    if (bytes < 1.0) fail(pos_ - 1, "expected a rate of at least 8bit (1 byte/s)");
    if (bytes >= 1.8e19) fail(pos_ - 1, "rate too large");
    s.rate_bytes_per_s = static_cast<std::uint64_t>(bytes);
    if (next_is_number(true)) s.packet_overhead = take_s32("a packet overhead in bytes");
    if (next_is_number()) s.cell_size = take_u32("a cell size in bytes");
    if (next_is_number(true)) s.cell_overhead = take_s32("a cell overhead in bytes");
  }

  std::string_view text_;
  std::vector<std::string_view> tokens_;
  std::size_t pos_ = 0;
};

}  // namespace

Spec parse_spec(std::string_view text) { return Parser(text).parse(); }

}  // namespace cefc::netem
