// A named stderr logger for cefc-agent and cefc-plant (pattern "[time] [name] [level]
// msg"), in its own tiny target (cefc_process_log) so cefc_dds does not need spdlog.
#pragma once

#include <spdlog/logger.h>

#include <memory>
#include <string>

namespace cefc::process {

/// The spdlog logger `name` (created on first use, writing to stderr).
std::shared_ptr<spdlog::logger> named_logger(const std::string& name);

}  // namespace cefc::process
