#include "cli/program.hpp"

#include <algorithm>
#include <iostream>

#include "runtime/build_info.hpp"
#include "runtime/options.hpp"

namespace cefc::cli {
namespace {

std::string subcommand_names(const CLI::App& app) {
  std::string s;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    s += (s.empty() ? "" : ", ") + sub->get_name();
  }
  return s;
}

const CLI::App* subcommand_named(const CLI::App& app, const std::string& word) {
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    if (sub->check_name(word)) return sub;
  }
  return nullptr;
}

// The app a parse error belongs to: the deepest subcommand the parser entered.
const CLI::App* deepest_selected(const CLI::App& app) {
  const CLI::App* a = &app;
  for (auto subs = a->get_subcommands(); !subs.empty(); subs = a->get_subcommands()) a = subs.back();
  return a;
}

// "cefc keys robot": the names from the root down to a.
std::string command_path(const CLI::App* a) {
  std::string path = a->get_name();
  for (const CLI::App* p = a->get_parent(); p != nullptr; p = p->get_parent()) path = p->get_name() + " " + path;
  return path;
}

// The first word of argv that names no subcommand where a subcommand is expected ("" if none).
std::string unknown_word(const CLI::App& root, int argc, const char* const* argv, const CLI::App** where) {
  const CLI::App* at = &root;
  for (int i = 1; i < argc; ++i) {
    const std::string w = argv[i];
    if (w == "--") break;
    if (const CLI::App* sub = subcommand_named(*at, w)) {
      at = sub;
      continue;
    }
    if (w.empty() || w[0] == '-') continue;
    // A positional argument (of a leaf command, or of one that also has subcommands).
    if (subcommand_names(*at).empty() || !at->get_options([](const CLI::Option* o) { return o->get_positional(); }).empty()) {
      return "";
    }
    *where = at;
    return w;
  }
  return "";
}

}  // namespace

void setup(CLI::App& app, const std::string& name) {
  app.name(name);
  app.set_version_flag("--version", name + " " + runtime::tool_version() + " (" + runtime::git_commit() + ")",
                       "Print the version and the commit, then exit");
  app.option_defaults()->always_capture_default();
}

void finish(CLI::App& app, const std::vector<ExitCode>& codes) {
  for (CLI::Option* opt : app.get_options([](const CLI::Option* o) { return o->get_required(); })) {
    opt->default_str("");  // a required option's initial value is never used
  }
  std::string text = "Exit codes:";
  for (const auto& c : codes) {
    std::string code = std::to_string(c.code);
    code.resize(std::max<std::size_t>(code.size(), 3), ' ');
    text += "\n  " + code + "  " + c.meaning;
  }
  app.footer(text + "\n");
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) finish(*sub, codes);
}

std::optional<int> parse(CLI::App& app, int argc, const char* const* argv) {
  try {
    app.parse(argc, argv);
    return std::nullopt;
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) {  // --help, --version
      app.exit(e, std::cout, std::cerr);
      return runtime::kExitOk;
    }
    const std::string name = app.get_name();
    const CLI::App* where = nullptr;
    const std::string word = unknown_word(app, argc, argv, &where);
    std::string what;
    if (!word.empty()) {
      what = "unknown command \"" + word + "\" (allowed: " + subcommand_names(*where) + ")";
    } else {
      where = deepest_selected(app);
      const std::string subs = subcommand_names(*where);
      what = where->get_subcommands().empty() && !subs.empty() && dynamic_cast<const CLI::RequiredError*>(&e)
                 ? "a command is required (allowed: " + subs + ")"
                 : std::string(e.what());
    }
    const std::string path = command_path(where);
    const std::string sub = path.size() > name.size() ? path.substr(name.size() + 1) + ": " : "";
    runtime::print_error(name, sub + what + " (see " + path + " --help)");
    return runtime::kExitBadInput;
  }
}

}  // namespace cefc::cli
