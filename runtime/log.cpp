#include "runtime/log.hpp"

#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

namespace cefc::runtime {

std::shared_ptr<spdlog::logger> named_logger(const std::string& name) {
  auto l = spdlog::get(name);
  if (!l) l = spdlog::stderr_logger_mt(name);
  l->set_pattern("[%H:%M:%S.%e] [%n] [%l] %v");
  return l;
}

}  // namespace cefc::runtime
