// Impairment spec: the parameters of one Linux netem qdisc, parsed from tc netem's
// grammar (iproute2 tc/q_netem.c) with tc's units and validation:
//
//   [limit N]
//   [delay|latency TIME [JITTER [CORR]]] [distribution uniform|normal|pareto|paretonormal]
//   [loss|drop [random] P [CORR]] | [loss state P13 [P31 [P32 [P23 [P14]]]]]
//                                 | [loss gemodel P [R [1-H [1-K]]]]
//   [ecn] [corrupt P [CORR]] [duplicate P [CORR]] [reorder P [CORR]] [gap N]
//   [rate RATE [PACKETOVERHEAD [CELLSIZE [CELLOVERHEAD]]]]
//
// Units as tc: TIME = number + s|sec|secs|ms|msec|msecs|us|usec|usecs, a bare number is
// microseconds (tc's get_time), truncated to whole microseconds. P, CORR = number with
// an optional '%': a bare number is ALSO percent ("loss 1" = 1 %, as tc's parse_percent),
// 0..100. RATE = number + bit|kbit|mbit|gbit|tbit|kibit|mibit|gibit|tibit|bps|kbps|mbps|
// gbps|tbps|kibps|mibps|gibps|tibps (case-insensitive, "bps" = bytes/s), bare = bit/s.
//
// Probabilities are stored as tc sends them to the kernel: rint(p * UINT32_MAX).
// An empty (or all-blank) spec is "no impairment".
//
// Errors: parse_spec throws std::invalid_argument with one line naming the token, e.g.
//   netem spec "delay 50xs": token 2 "50xs": expected a time such as 50ms
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace cefc::netem {

/// Delay distribution. kUniform (no table) is what the kernel does when tc is given no
/// `distribution`: uniform in [mu - sigma, mu + sigma).
enum class Distribution { kUniform, kNormal, kPareto, kParetoNormal };

enum class LossModel { kRandom, kFourState, kGilbertElliott };

/// 4-state Markov ("GI") model, probabilities scaled to 32 bits as the kernel keeps them.
struct FourStateParams {
  std::uint32_t p13 = 0, p31 = 0, p32 = 0, p23 = 0, p14 = 0;
};

/// Gilbert-Elliott model as the kernel keeps it: p (G->B), r (B->G), h (kernel's h: a
/// packet in Bad is lost when a draw is > h, so loss in Bad = 1-h), k1 (= tc's "1-k":
/// loss in Good).
struct GilbertElliottParams {
  std::uint32_t p = 0, r = 0, h = 0, k1 = 0;
};

struct Spec {
  std::string text;  ///< the spec as given (for logs and counters)

  std::int64_t latency_ns = 0;   ///< mu [ns]
  std::int64_t jitter_ns = 0;    ///< sigma [ns], capped at INT32_MAX like the kernel
  std::uint32_t delay_corr = 0;
  Distribution distribution = Distribution::kUniform;

  LossModel loss_model = LossModel::kRandom;
  std::uint32_t loss = 0;        ///< random loss probability (kRandom)
  std::uint32_t loss_corr = 0;
  FourStateParams four_state;
  GilbertElliottParams gilbert_elliott;
  bool ecn = false;              ///< a loss marks CE instead of dropping

  std::uint32_t corrupt = 0, corrupt_corr = 0;
  std::uint32_t duplicate = 0, dup_corr = 0;
  std::uint32_t reorder = 0, reorder_corr = 0;
  std::uint32_t gap = 0;         ///< tc sets 1 when reorder is given without gap

  std::uint64_t rate_bytes_per_s = 0;  ///< 0: no rate limit
  std::int32_t packet_overhead = 0;    ///< [bytes], may be negative
  std::uint32_t cell_size = 0;         ///< [bytes], 0: no cells
  std::int32_t cell_overhead = 0;      ///< [bytes] per cell

  std::uint32_t limit = 1000;          ///< queue limit [packets], tc's default

  /// True when the spec changes nothing (every packet delivered at once, once).
  bool is_identity() const;
};

/// Parses a tc netem spec (see the file comment). Throws std::invalid_argument.
Spec parse_spec(std::string_view text);

/// tc's percentage to kernel integer: rint(p * UINT32_MAX), p in [0, 1].
std::uint32_t probability_to_u32(double p);
/// The inverse, for reports: u / UINT32_MAX.
double u32_to_probability(std::uint32_t u);

}  // namespace cefc::netem
