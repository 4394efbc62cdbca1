#include "idl/process.hpp"

#include <algorithm>
#include <cmath>
#include <sched.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "idl/config.hpp"
#include "idl/dds.hpp"

namespace cefc::process {

Mode mode_from_string(const std::string& name) {
  if (name == "lockstep") return Mode::kLockstep;
  if (name == "realtime") return Mode::kRealtime;
  throw std::invalid_argument("--mode = \"" + name + "\" (allowed: lockstep, realtime)");
}

const char* to_string(Mode mode) { return mode == Mode::kLockstep ? "lockstep" : "realtime"; }

std::chrono::nanoseconds period_from_hz(double hz) {
  return std::chrono::nanoseconds(static_cast<std::int64_t>(std::llround(1e9 / hz)));
}

void CommonOptions::validate_common() const {
  if (domain < 0 || domain > dds::kMaxDomainId) {
    throw std::invalid_argument("--domain = " + std::to_string(domain) + " (must be in [0, " +
                                std::to_string(dds::kMaxDomainId) + "])");
  }
  if (!(plant_hz > 0.0) || !std::isfinite(plant_hz) || plant_hz > 100000.0) {
    throw std::invalid_argument("--plant-hz = " + std::to_string(plant_hz) + " (must be in (0, 100000])");
  }
  if (!(control_hz > 0.0) || control_hz > plant_hz) {
    throw std::invalid_argument("--control-hz = " + std::to_string(control_hz) + " (must be in (0, plant-hz])");
  }
  if (out_dir.empty()) throw std::invalid_argument("--out = \"\" (a directory is required)");
}

std::string CommonOptions::config_or_default(int n) const {
  return config_xml.empty() ? default_config_xml(domain, n) : config_xml;
}

void add_ns(timespec& t, std::int64_t ns) {
  const std::int64_t total = t.tv_nsec + ns;
  t.tv_sec += static_cast<time_t>(total / 1000000000LL);
  t.tv_nsec = static_cast<long>(total % 1000000000LL);
}

std::int64_t to_ns(const timespec& t) {
  return static_cast<std::int64_t>(t.tv_sec) * 1000000000LL + t.tv_nsec;
}

std::int64_t late_ns(const timespec& t) {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return to_ns(now) - to_ns(t);
}

dds::Qos state_qos(Mode mode, std::chrono::nanoseconds control_period) {
  if (mode == Mode::kLockstep) return dds::Qos::lockstep();
  dds::Qos q = dds::Qos::realtime(control_period);
  q.liveliness(dds::Liveliness::kManualByTopic, 3 * control_period);
  return q;
}

dds::Qos stream_qos(Mode mode) {
  if (mode == Mode::kLockstep) return dds::Qos::lockstep();
  return dds::Qos().best_effort().keep_last(1);
}

std::string default_config_xml(int domain, int n) {
  dds::ConfigOptions c;
  c.domain_id = domain;
  c.participants = std::min(n + 2, dds::kMaxParticipantIndex);
  return dds::make_config_xml(c);
}

std::string read_text_file(const std::string& path, const std::string& option) {
  std::ifstream f(path);
  if (!f) throw std::invalid_argument(option + " = \"" + path + "\" (cannot read the file)");
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

void write_file_atomic(const std::filesystem::path& path, const std::string& text) {
  const auto tmp = path.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::trunc);
    if (!f) throw std::runtime_error("cannot write " + tmp);
    f << text;
    if (!f.flush()) throw std::runtime_error("cannot write " + tmp);
  }
  std::filesystem::rename(tmp, path);
}

void on_stop_signals(void (*handler)(int)) {
  struct sigaction sa {};
  sa.sa_handler = handler;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
}

int run_guarded(const char* program, const std::function<int()>& body) {
  try {
    return body();
  } catch (const std::invalid_argument& e) {
    std::cerr << program << ": " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << program << ": error: " << e.what() << "\n";
    return kExitError;
  }
}

FifoScheduling::FifoScheduling(int priority) : requested(priority) {
  if (priority <= 0) return;
  sched_param sp{};
  sp.sched_priority = priority;
  if (sched_setscheduler(0, SCHED_FIFO, &sp) == 0) {
    applied = true;
  } else {
    error = "sched_setscheduler(SCHED_FIFO, " + std::to_string(priority) + "): " + std::strerror(errno);
  }
}

LatencyPercentiles percentiles_us(std::vector<std::int64_t> ns) {
  LatencyPercentiles r;
  r.samples = ns.size();
  if (ns.empty()) return r;
  std::sort(ns.begin(), ns.end());
  const auto at = [&](double q) {
    const auto idx = static_cast<std::size_t>(std::ceil(q * static_cast<double>(ns.size()))) - 1;
    return 1e-3 * static_cast<double>(ns[std::min(idx, ns.size() - 1)]);
  };
  r.p50_us = at(0.50);
  r.p90_us = at(0.90);
  r.p99_us = at(0.99);
  r.max_us = 1e-3 * static_cast<double>(ns.back());
  return r;
}

PerSecondTail per_second_p99_median_us(const std::vector<std::int64_t>& t_ns,
                                       const std::vector<std::int64_t>& ns) {
  PerSecondTail r;
  if (t_ns.empty() || t_ns.size() != ns.size()) return r;
  std::vector<double> p99s;
  std::vector<std::int64_t> second;
  std::int64_t current = 0;
  const auto close = [&] {
    if (current >= 1 && !second.empty()) p99s.push_back(percentiles_us(second).p99_us);
    second.clear();
  };
  for (std::size_t j = 0; j < ns.size(); ++j) {
    const std::int64_t s = (t_ns[j] - t_ns.front()) / 1000000000LL;
    if (s != current) {
      close();
      current = s;
    }
    second.push_back(ns[j]);
  }
  close();
  if (p99s.empty()) return r;
  std::sort(p99s.begin(), p99s.end());
  r.seconds = p99s.size();
  r.p99_median_us = p99s[(p99s.size() + 1) / 2 - 1];
  return r;
}

}  // namespace cefc::process
