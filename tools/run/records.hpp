// The per-process records of a run, found by name in one or more directories (and
// their subdirectories: a launcher's hosts/<host>/, a compose project's
// results/<service>/), whatever way the processes were started:
//
//   robot_<i>.csv, robot_<i>.run<k>.csv   rows of robot i (the plant: robot 0); .run<k>:
//                                         an earlier incarnation of a restarted agent
//   agent_<i>.json, agent_<i>.run<k>.json agent i's counters
//   plant.json, router.json, launch.json  the plant's, the packet router's and the
//                                         launcher's records (launch.json: launch.hpp)
//   plant.log, agent_<i>.log, wait_ready.log, router.log   the processes' logs
//
// Folders named figures/, and hidden ones (".x"), are not searched; symbolic links to
// folders are not followed. A name found in two places is ambiguous: find_records
// throws std::invalid_argument naming both paths (collect one copy).
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/incarnations.hpp"

namespace cefc::tools::run {

struct Records {
  std::map<std::string, std::filesystem::path> files;  ///< record name -> where it is
  /// The path of record `name`, nullopt when it was not found.
  std::optional<std::filesystem::path> find(const std::string& name) const;
  /// A readable JSON record: nullopt when it was not found; when it is there but not
  /// JSON, nullopt and a problem "NAME (path): not valid JSON: ..." in `problems`.
  std::optional<nlohmann::json> json(const std::string& name, std::vector<std::string>& problems) const;
};

/// Whether `name` is a record name (above).
bool is_record_name(const std::string& name);

/// Every record under `roots` (see above). Throws std::invalid_argument for a root that
/// is not a directory and for a name found twice.
Records find_records(const std::vector<std::filesystem::path>& roots);

/// A restarted agent's earlier incarnation k of one of its files (io/incarnations.hpp).
using io::incarnation_file;

/// A JSON file, nullopt when missing or malformed.
std::optional<nlohmann::json> read_json(const std::filesystem::path& file);

}  // namespace cefc::tools::run
