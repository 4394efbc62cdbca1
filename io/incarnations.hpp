// A restarted agent's earlier records, whoever restarted it (`cefc run --supervise
// restart`, systemd's Restart=, a person): nothing a dead incarnation wrote is lost.
//
// incarnation_file(file, k): the name of incarnation k (1, 2, ...) of one of a process's
// files: "robot_2.csv" -> "robot_2.run<k>.csv", "agent_2.json" -> "agent_2.run<k>.json".
// set_aside_earlier(out, robot): called by an agent before it creates its files; when
// out holds robot_<robot>.csv or agent_<robot>.json (an earlier incarnation's, complete
// or torn), both move to incarnation k = the smallest k >= 1 for which neither
// robot_<robot>.run<k>.csv nor agent_<robot>.run<k>.json exists, and k is returned;
// else nothing moves and 0 is returned. `cefc collect` merges the incarnations' rows in
// time order and counts each as a restart (tools/run/merge.hpp, collect.hpp).
// Errors: std::runtime_error (naming both paths) when a rename fails.
#pragma once

#include <filesystem>
#include <string>

namespace cefc::io {

std::string incarnation_file(const std::string& file, int k);

int set_aside_earlier(const std::filesystem::path& out, int robot);

}  // namespace cefc::io
