// `cefc reproduce --out DIR`: the paper's cases, Figs. 5-8 and the claims (reproduce.hpp).
#include <memory>
#include <string>

#include "tools/commands.hpp"
#include "tools/reproduce.hpp"

namespace cefc::tools {

Command add_reproduce_command(CLI::App& app) {
  auto o = std::make_shared<ReproduceOptions>();
  auto out = std::make_shared<std::string>("results/reproduce");
  CLI::App* sub = app.add_subcommand(
      "reproduce", "Run the paper's cases (baseline; coupled q = 1, 5, 10, 50; adaptive k_d = 50), "
                   "write Figs. 5-8 and check claims 1-4 over a sweep of k, dt and the reading");
  sub->add_option("--out,-o", *out, "Results directory")->capture_default_str();
  sub->add_flag("--no-figures", [o](std::int64_t) { o->figures = false; }, "Skip the matplotlib figures");
  sub->add_flag("--quiet,-q", o->quiet, "Print only errors");
  return {sub, [o, out] {
            o->out = *out;
            return run_reproduce(*o);
          }};
}

}  // namespace cefc::tools
