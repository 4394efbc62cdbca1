// A named stderr logger for cefc-agent and cefc-plant (pattern "[time] [name] [level]
// msg"), in cefc_runtime.
#pragma once

#include <spdlog/logger.h>

#include <memory>
#include <string>

namespace cefc::runtime {

/// The spdlog logger `name` (created on first use, writing to stderr).
std::shared_ptr<spdlog::logger> named_logger(const std::string& name);

}  // namespace cefc::runtime
