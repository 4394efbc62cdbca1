// The process-side pieces cefc-agent and cefc-plant share (both may depend on idl/, not
// on each other): the `cefc run` exit-code contract, the time mode, the realtime period,
// the QoS profiles of states and streams, and small file/signal helpers. No Cyclone
// header here: the QoS functions return dds::Qos, declared in idl/dds.hpp.
#pragma once

#include <time.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace cefc::dds {
class Qos;
}

namespace cefc::process {

/// Process exit codes of cefc-agent and cefc-plant (the `cefc run` contract).
inline constexpr int kExitOk = 0;
inline constexpr int kExitError = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitStartTimeout = 3;
inline constexpr int kExitCommandTimeout = 4;

enum class Mode : std::uint8_t { kLockstep, kRealtime };
/// "lockstep" | "realtime"; throws std::invalid_argument otherwise.
Mode mode_from_string(const std::string& name);
/// "lockstep" | "realtime".
const char* to_string(Mode mode);

/// round(1e9 / hz) ns; hz > 0 (validated by the caller).
std::chrono::nanoseconds period_from_hz(double hz);

/// What cefc-agent's and cefc-plant's options share (AgentOptions, PlantOptions).
struct CommonOptions {
  std::filesystem::path out_dir;    ///< CSV and JSON outputs go here
  Mode mode = Mode::kLockstep;
  int domain = 0;                   ///< DDS domain id
  std::string config_xml;           ///< Cyclone XML (make_config_xml); "" = generate
  std::filesystem::path ready_dir;  ///< readiness files; "" = none
  double control_hz = 50.0;         ///< realtime control rate [Hz]
  double plant_hz = 200.0;          ///< the plant's realtime integration and pose rate [Hz]
  /// Throws std::invalid_argument naming the option: --domain in [0, kMaxDomainId],
  /// --plant-hz in (0, 100000], --control-hz in (0, plant-hz], --out non-empty.
  void validate_common() const;
  /// config_xml, or default_config_xml(domain, n) when it is empty.
  std::string config_or_default(int n) const;
};

/// The absolute CLOCK_MONOTONIC grid of the realtime loops: t + ns, t in ns, and how
/// late [ns] the clock is now past t (negative: early).
void add_ns(timespec& t, std::int64_t ns);
std::int64_t to_ns(const timespec& t);
std::int64_t late_ns(const timespec& t);

/// RobotState: lockstep reliable keep-last 16 (dds::Qos::lockstep()); realtime
/// best-effort keep-last 1 with a deadline of one control period and MANUAL_BY_TOPIC
/// liveliness with a lease of 3 periods, asserted by every write (AUTOMATIC with so
/// short a lease makes Cyclone send a reliable ParticipantMessageData to every other
/// participant every 80 % of it: N^2 datagrams, 2/3 of a 50-agent run's traffic).
dds::Qos state_qos(Mode mode, std::chrono::nanoseconds control_period);
/// Poses and commands: lockstep as states; realtime best-effort keep-last 1.
dds::Qos stream_qos(Mode mode);

/// The Cyclone XML for a process of a run of n robots on `domain` (make_config_xml,
/// participant indexes for n + 2 participants).
std::string default_config_xml(int domain, int n);

/// A whole text file; throws std::invalid_argument "<option> = "<path>" (cannot read
/// the file)" when it cannot be read.
std::string read_text_file(const std::string& path, const std::string& option);

/// Writes `text` to `path` atomically (tmp + rename), so a watcher never sees half a file.
void write_file_atomic(const std::filesystem::path& path, const std::string& text);

/// Installs `handler` for SIGTERM and SIGINT (sigaction, no SA_RESTART).
void on_stop_signals(void (*handler)(int));

/// Runs body() and maps its exceptions to the exit-code contract: std::invalid_argument
/// -> "<program>: <what>" on stderr, kExitBadInput; any other std::exception ->
/// "<program>: error: <what>", kExitError. Otherwise body()'s own return value.
int run_guarded(const char* program, const std::function<int()>& body);

/// The scheduling policy of the calling thread, applied at construction: SCHED_FIFO at
/// `priority` (1..99) or nothing (0). Make it before the DDS participant: Cyclone's
/// threads are created with the creator's policy (PTHREAD_INHERIT_SCHED), so the
/// receive and event threads run at the same priority as the control loop. A refusal
/// (no root / CAP_SYS_NICE, a container without it) is recorded, not thrown: the
/// process then runs time-shared and says so in its log and JSON.
struct FifoScheduling {
  explicit FifoScheduling(int priority);
  int requested = 0;    ///< the priority asked for; 0 = time-shared
  bool applied = false; ///< SCHED_FIFO is in effect
  std::string error;    ///< why it was refused ("" when applied or not asked for)
};

/// Nearest-rank percentiles of latencies [ns], in [us] (all 0 when there are none).
struct LatencyPercentiles {
  std::size_t samples = 0;
  double p50_us = 0.0, p90_us = 0.0, p99_us = 0.0, max_us = 0.0;
};
LatencyPercentiles percentiles_us(std::vector<std::int64_t> ns);

/// ddsperf's way of stating a tail, for a like-for-like comparison: latency samples
/// ns[j] taken at times t_ns[j] (ascending, same size) are grouped into whole seconds
/// from the first sample; the first second is dropped (start-up, as the bench drops
/// ddsperf's first line); each second's nearest-rank p99 [us]; their median (the lower
/// one of an even count). `seconds` = the seconds that entered; all 0 when none.
struct PerSecondTail {
  std::size_t seconds = 0;
  double p99_median_us = 0.0;
};
PerSecondTail per_second_p99_median_us(const std::vector<std::int64_t>& t_ns,
                                       const std::vector<std::int64_t>& ns);

}  // namespace cefc::process
