#include "runtime/options.hpp"

#include <iostream>
#include <stdexcept>

namespace cefc::runtime {

Mode mode_from_string(const std::string& name) {
  if (name == "lockstep") return Mode::kLockstep;
  if (name == "realtime") return Mode::kRealtime;
  throw std::invalid_argument("--mode = \"" + name + "\" (allowed: lockstep, realtime)");
}

const char* to_string(Mode mode) { return mode == Mode::kLockstep ? "lockstep" : "realtime"; }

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

}  // namespace cefc::runtime
