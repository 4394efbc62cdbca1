#include "runtime/options.hpp"

#include <iostream>
#include <sstream>
#include <stdexcept>

namespace cefc::runtime {

Mode mode_from_string(const std::string& name) {
  if (name == "lockstep") return Mode::kLockstep;
  if (name == "realtime") return Mode::kRealtime;
  throw std::invalid_argument("--mode = \"" + name + "\" (allowed: lockstep, realtime)");
}

const char* to_string(Mode mode) { return mode == Mode::kLockstep ? "lockstep" : "realtime"; }

void print_error(const std::string& program, const std::string& what, const std::string& prefix) {
  std::istringstream lines(what);
  std::string out;
  for (std::string line; std::getline(lines, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!line.empty()) out += program + ": " + prefix + line + "\n";
  }
  if (out.empty()) out = program + ": " + prefix + "(no message)\n";
  std::cerr << out << std::flush;
}

int run_guarded(const char* program, const std::function<int()>& body) {
  try {
    return body();
  } catch (const std::invalid_argument& e) {
    print_error(program, e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    print_error(program, e.what(), "error: ");
    return kExitError;
  }
}

}  // namespace cefc::runtime
