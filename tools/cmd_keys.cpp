// `cefc keys`: the DDS Security keystore (security/keystore.hpp, docs/security.md), in the
// spirit of SROS2's `ros2 security create_keystore / create_enclave / create_permission`:
//
//   cefc keys init DIR [--data encrypt|sign] [--ca-days D] [--force]
//   cefc keys robot DIR I     [validity] [--new-key] [--permissions-only]
//   cefc keys plant DIR       [validity] ...
//   cefc keys supervisor DIR  [validity] ...
//   cefc keys all DIR N       init if needed, then plant, supervisor, robot_1..robot_N
//   cefc keys check DIR NAME  verifies an enclave now (exit 0) or says what fails (exit 1)
//
// validity: --days D (default 365, from now) or --not-before T --not-after T (UTC,
// YYYY-MM-DDTHH:MM:SSZ). Issuing an existing enclave again is the re-issue.
#include <cstdio>
#include <ctime>
#include <memory>
#include <stdexcept>
#include <string>

#include "security/keystore.hpp"
#include "tools/commands.hpp"

namespace cefc::tools {
namespace {

struct KeysOptions {
  std::string dir;
  int robot = 0;
  int robots = 0;
  std::string name;
  std::string data = "encrypt";
  double ca_days = 3650;
  bool force = false;
  double days = 365;
  std::string not_before, not_after;
  bool new_key = false;
  bool permissions_only = false;
};

std::time_t parse_utc(const std::string& flag, const std::string& s) {
  std::tm tm{};
  const char* end = strptime(s.c_str(), "%Y-%m-%dT%H:%M:%S", &tm);
  if (end == nullptr || !(std::string(end) == "Z" || std::string(end).empty())) {
    throw std::invalid_argument(flag + " = \"" + s + "\" (expected UTC YYYY-MM-DDTHH:MM:SSZ)");
  }
  return timegm(&tm);
}

security::IssueOptions issue_options(const KeysOptions& o) {
  security::IssueOptions io;
  if (!o.not_before.empty() || !o.not_after.empty()) {
    if (o.not_before.empty() || o.not_after.empty()) {
      throw std::invalid_argument("--not-before and --not-after go together");
    }
    io.validity = {parse_utc("--not-before", o.not_before), parse_utc("--not-after", o.not_after)};
  } else {
    io.validity = security::Validity::days_from_now(o.days);
  }
  io.new_key = o.new_key;
  io.permissions_only = o.permissions_only;
  return io;
}

security::InitOptions init_options(const KeysOptions& o) {
  security::InitOptions io;
  io.data = security::parse_data_protection(o.data);
  io.ca_days = o.ca_days;
  io.force = o.force;
  return io;
}

void add_validity(CLI::App* s, KeysOptions& o) {
  s->add_option("--days", o.days, "Validity of the certificate and permissions from now [days]");
  s->add_option("--not-before", o.not_before, "Start of the window, UTC YYYY-MM-DDTHH:MM:SSZ (default: now)");
  s->add_option("--not-after", o.not_after, "End of the window, UTC YYYY-MM-DDTHH:MM:SSZ (default: the start + --days)");
  s->add_flag("--new-key", o.new_key, "Generate a new private key (default: keep the enclave's)");
  s->add_flag("--permissions-only", o.permissions_only,
              "Re-sign only the permissions (new window); keep the certificate");
}

void say(const std::string& dir, const std::string& name) {
  const auto f = security::enclave_files(dir, name);
  std::printf("cefc keys: enclave %s in %s (permissions %s)\n", name.c_str(),
              std::filesystem::path(f.permissions).parent_path().c_str(), f.permissions.c_str());
}

}  // namespace

Command add_keys_command(CLI::App& app) {
  auto o = std::make_shared<KeysOptions>();
  CLI::App* sub = app.add_subcommand(
      "keys", "DDS Security keystore: CAs, governance, one identity and permissions per process "
              "(docs/security.md)");
  sub->require_subcommand(1);
  CLI::App* init = sub->add_subcommand("init", "Create the identity CA, the permissions CA and the signed governance");
  init->add_option("dir", o->dir, "Keystore directory")->required();
  init->add_option("--data", o->data, "Data protection of every topic: encrypt or sign")
      ->check(CLI::IsMember({"encrypt", "sign"}));
  init->add_option("--ca-days", o->ca_days, "CA certificates' validity [days]");
  init->add_flag("--force", o->force, "Replace an existing keystore's CAs");
  CLI::App* robot = sub->add_subcommand("robot", "Issue (or re-issue) robot I's identity and permissions");
  robot->add_option("dir", o->dir, "Keystore directory")->required();
  robot->add_option("id", o->robot, "Robot index I >= 1")->required();
  add_validity(robot, *o);
  CLI::App* plant = sub->add_subcommand("plant", "Issue (or re-issue) the plant's identity and permissions");
  plant->add_option("dir", o->dir, "Keystore directory")->required();
  add_validity(plant, *o);
  CLI::App* sup = sub->add_subcommand("supervisor", "Issue the run supervisor's read-only identity");
  sup->add_option("dir", o->dir, "Keystore directory")->required();
  add_validity(sup, *o);
  CLI::App* all = sub->add_subcommand("all", "init (if needed), then plant, supervisor and robots 1..N");
  all->add_option("dir", o->dir, "Keystore directory")->required();
  all->add_option("robots", o->robots, "Number of robots N")->required();
  all->add_option("--data", o->data, "Data protection (init): encrypt or sign")->check(CLI::IsMember({"encrypt", "sign"}));
  add_validity(all, *o);
  CLI::App* check = sub->add_subcommand("check", "Verify an enclave now: signatures, key, window");
  check->add_option("dir", o->dir, "Keystore directory")->required();
  check->add_option("name", o->name, "Enclave: plant, supervisor or robot_<i>")->required();

  return {sub, [o, init, robot, plant, sup, all, check]() -> int {
            if (init->parsed()) {
              security::init_keystore(o->dir, init_options(*o));
              std::printf("cefc keys: keystore in %s (data %s)\n", std::filesystem::absolute(o->dir).c_str(),
                          o->data.c_str());
              return kExitOk;
            }
            if (check->parsed()) {
              security::enclave_by_name(o->name);
              const std::string why = security::check_enclave(o->dir, o->name, std::time(nullptr));
              if (!why.empty()) {
                std::fprintf(stderr, "cefc keys check: %s: %s\n", o->name.c_str(), why.c_str());
                return kExitRunFailed;
              }
              std::printf("cefc keys check: %s: ok\n", o->name.c_str());
              return kExitOk;
            }
            const security::IssueOptions io = issue_options(*o);
            if (all->parsed()) {
              if (!security::is_keystore(o->dir)) security::init_keystore(o->dir, init_options(*o));
              security::issue_enclave(o->dir, security::plant_enclave(), io);
              security::issue_enclave(o->dir, security::supervisor_enclave(), io);
              if (o->robots < 1) throw std::invalid_argument("robots = " + std::to_string(o->robots) + " (must be >= 1)");
              for (int i = 1; i <= o->robots; ++i) security::issue_enclave(o->dir, security::robot_enclave(i), io);
              std::printf("cefc keys: plant, supervisor, robot_1..robot_%d in %s/enclaves\n", o->robots,
                          std::filesystem::absolute(o->dir).c_str());
              return kExitOk;
            }
            const security::Enclave e = robot->parsed() ? security::robot_enclave(o->robot)
                                        : plant->parsed() ? security::plant_enclave()
                                                          : security::supervisor_enclave();
            security::issue_enclave(o->dir, e, io);
            say(o->dir, e.name);
            return kExitOk;
          }};
}

}  // namespace cefc::tools
