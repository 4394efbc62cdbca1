// cefc: the user front end. One subcommand per cmd_<name>.cpp; errors are caught here
// only, printed as one line, and mapped to the exit codes of commands.hpp.
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/build_info.hpp"
#include "tools/commands.hpp"

namespace {
// The message on one line: a YAML value quoted in it may hold newlines.
std::string one_line(const char* what) {
  std::string s = what;
  for (char& c : s) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return s;
}
}  // namespace

int main(int argc, char** argv) {
  using namespace cefc::tools;
  CLI::App app{"cefc: coupled-error formation control of swerve robot chains (Kwon et al. 2024)",
               "cefc"};
  app.set_version_flag("--version", std::string("cefc ") + cefc::io::tool_version() + " (" +
                                        cefc::io::git_commit() + ")");
  app.require_subcommand(1);
  // Register new subcommands here (cmd_run.cpp, cmd_reproduce.cpp, cmd_study.cpp, ...).
  std::vector<Command> commands{add_sim_command(app), add_reproduce_command(app), add_run_command(app), add_collect_command(app),
                                add_study_command(app),
                                add_wait_ready_command(app), add_keys_command(app)};

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    std::fprintf(stderr, "cefc: %s (see cefc --help)\n", one_line(e.what()).c_str());
    return kExitBadInput;
  }
  try {
    for (const auto& c : commands) {
      if (c.app->parsed()) return c.run();
    }
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "cefc: %s\n", one_line(e.what()).c_str());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cefc: %s\n", one_line(e.what()).c_str());
    return kExitRunFailed;
  }
  return kExitBadInput;
}
