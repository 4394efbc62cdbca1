// docs/scenario.md, generated from the parameter table (core/scenario_schema.hpp).
#include <sstream>

#include "core/scenario_schema.hpp"
#include "io/scenario_io.hpp"

namespace cefc::io {
namespace {

namespace schema = core::schema;

const char* type_name(const schema::Param& p) {
  switch (p.type) {
    case schema::Type::kNumber: return "number";
    case schema::Type::kInteger: return "integer";
    case schema::Type::kUnsigned: return "unsigned 64-bit integer";
    case schema::Type::kChoice: return "name";
    case schema::Type::kString: return "string";
    case schema::Type::kPose: return "[x, y, theta]";
    case schema::Type::kVec2: return "[x, y]";
    case schema::Type::kLinkList: return "all \\| [link, ...]";
    case schema::Type::kLinkMap: return "{link: spec, ...}";
  }
  return "?";
}

std::string cell(std::string s) {
  std::string o;
  for (const char c : s) o += c == '|' ? std::string("\\|") : std::string(1, c);
  return o;
}

// A list item's default is the default of a new item (the list resized to one).
std::string default_of(const schema::Param& p) {
  if (!p.get) return p.fixed_default;
  core::Scenario d;
  const std::string key = p.key;
  const auto brackets = key.find("[]");
  if (brackets == std::string::npos) return schema::value_text(p.get(d, 0));
  const schema::List* l = schema::find_list(key.substr(0, brackets));
  l->resize(d, 0);
  l->resize(d, 1);
  const auto v = p.get(d, 0);
  return (p.flags & schema::kRequired) ? "(required)" : schema::value_text(v);
}

void table(std::ostream& md, schema::Part part) {
  md << "| key | type | default | allowed | unit | description |\n|---|---|---|---|---|---|\n";
  const core::Scenario d;
  for (const auto& l : schema::lists()) {
    if (l.part != part) continue;
    std::string def = scenario_to_json(d)[std::string(l.key).substr(0, std::string(l.key).find('.'))].dump();
    if (std::string(l.key) == "network.windows") def = "[]";
    if (def.size() > 60) def = "the paper's (" + std::to_string(l.size(d)) + " items)";
    md << "| `" << l.key << "` | list | `" << cell(def) << "` | | | " << cell(l.description) << " |\n";
  }
  for (const auto& p : schema::params()) {
    if (p.part != part) continue;
    md << "| `" << p.key << "` | " << type_name(p) << " | `" << cell(default_of(p)) << "` | "
       << cell(schema::rule_text(p)) << " | " << cell(p.unit) << " | " << cell(p.description)
       << (p.applies ? " (checked only then)" : "") << " |\n";
  }
  md << "\n";
}

}  // namespace

std::string scenario_reference_md() {
  std::ostringstream md;
  md << "# Scenario keys\n\n"
        "<!-- Generated from core/scenario_schema.cpp by io::scenario_reference_md(); do not edit.\n"
        "     Regenerate: CEFC_REGENERATE_DOCS=1 ctest --test-dir build -R Schema.Docs -->\n\n"
        "Every key is optional; a missing key keeps the default, which is the paper's scenario\n"
        "(`scenarios/paper.yaml`). `--set key=value` overrides one key with a YAML value, list\n"
        "items included (`--set formation[0].psi=0`, `--set network.links.2->1=\"loss 5%\"`; an\n"
        "index one past the end appends). Unknown keys, wrong types and out-of-range values are\n"
        "rejected, every mistake of a file at once, one line each with its line and column,\n"
        "naming the key, the value and the rule, e.g.\n"
        "`scenario.yaml:4:10: law.q = -1 (must be a finite number > 0)`.\n\n"
        "`[]` in a key stands for every list item (`formation[1].L`). Cross-key rules: at least 2\n"
        "robots; one formation link per follower; reference segments in increasing `until`;\n"
        "`time.duration >= time.dt` and at most 2e9 steps; a window's `to > from`; links are\n"
        "directed `\"from->to\"` between neighbours with `to` in 1..n.\n\n"
        "**`time.dt`** has one meaning: the control period of `cefc sim` and lockstep `cefc run`\n"
        "(one step = dt of simulated time). Realtime `cefc run` does not use it for its loops:\n"
        "the agents run at `realtime.control_hz` and the plant at `realtime.plant_hz`, which are\n"
        "also the defaults of cefc-agent's and cefc-plant's `--control-hz` / `--plant-hz`.\n\n"
        "## The method's parameters (`core::MethodParams`)\n\n"
        "The same values give the same follower step in the simulator, the agents and embeddings.\n\n";
  table(md, schema::Part::kMethod);
  md << "## Run and deployment parameters (`core::RunParams`)\n\n";
  table(md, schema::Part::kRun);
  md << "## The `chain` generator\n\n"
     << schema::sections().front().description << ". Not combinable with `robots` or `formation`.\n\n";
  table(md, schema::Part::kGenerator);
  md << "## Sections\n\n";
  for (const auto& s : schema::sections()) md << "- `" << s.key << "`: " << s.description << "\n";
  return md.str();
}

}  // namespace cefc::io
