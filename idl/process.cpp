#include "idl/process.hpp"

#include <algorithm>
#include <cmath>
#include <csignal>
#include <fstream>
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

dds::Qos state_qos(Mode mode, std::chrono::nanoseconds control_period) {
  if (mode == Mode::kLockstep) return dds::Qos::lockstep();
  dds::Qos q = dds::Qos::realtime(control_period);
  q.liveliness(dds::Liveliness::kAutomatic, 3 * control_period);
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

}  // namespace cefc::process
