// cefc: the user front end. One subcommand per cmd_<name>.cpp; errors are caught here
// only, printed as `cefc: <message>` (one line per mistake), and mapped to the exit
// codes of commands.hpp, which --help lists (cli/program.hpp).
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/program.hpp"
#include "runtime/options.hpp"
#include "tools/commands.hpp"

int main(int argc, char** argv) {
  using namespace cefc::tools;
  CLI::App app{"cefc: coupled-error formation control of swerve robot chains (Kwon et al. 2024)"};
  cefc::cli::setup(app, "cefc");
  app.require_subcommand(1);
  // Register new subcommands here (cmd_run.cpp, cmd_reproduce.cpp, cmd_study.cpp, ...).
  std::vector<Command> commands{add_sim_command(app), add_reproduce_command(app), add_run_command(app), add_collect_command(app),
                                add_study_command(app),
                                add_wait_ready_command(app), add_keys_command(app)};
  cefc::cli::finish(app, exit_codes());
  if (const auto rc = cefc::cli::parse(app, argc, argv)) return *rc;
  try {
    for (const auto& c : commands) {
      if (c.app->parsed()) return c.run();
    }
  } catch (const std::invalid_argument& e) {
    cefc::runtime::print_error("cefc", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    cefc::runtime::print_error("cefc", e.what());
    return kExitRunFailed;
  }
  return kExitBadInput;
}
