#include "tools/run/records.hpp"

#include <fstream>
#include <regex>
#include <stdexcept>

namespace cefc::tools::run {

namespace fs = std::filesystem;

std::optional<nlohmann::json> read_json(const fs::path& file) {
  std::ifstream in(file);
  if (!in) return std::nullopt;
  try {
    return nlohmann::json::parse(in);
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

bool is_record_name(const std::string& name) {
  static const std::regex re(
      R"((robot_[0-9]+(\.run[0-9]+)?\.csv)|(agent_[0-9]+(\.run[0-9]+)?\.json)|plant\.json|router\.json|launch\.json|plant\.log|agent_[0-9]+\.log|wait_ready\.log|router\.log)");
  return std::regex_match(name, re);
}

std::optional<fs::path> Records::find(const std::string& name) const {
  const auto it = files.find(name);
  if (it == files.end()) return std::nullopt;
  return it->second;
}

std::optional<nlohmann::json> Records::json(const std::string& name, std::vector<std::string>& problems) const {
  const auto path = find(name);
  if (!path) return std::nullopt;
  std::ifstream in(*path);
  try {
    return nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    problems.push_back(name + " (" + path->string() + "): not valid JSON: " + e.what());
    return std::nullopt;
  }
}

Records find_records(const std::vector<fs::path>& roots) {
  Records r;
  for (const fs::path& root : roots) {
    std::error_code ec;
    if (!fs::is_directory(root, ec)) {
      throw std::invalid_argument("records directory " + root.string() + ": not a directory");
    }
    fs::recursive_directory_iterator it(root, fs::directory_options::skip_permission_denied, ec), end;
    if (ec) throw std::invalid_argument("records directory " + root.string() + ": " + ec.message());
    for (; it != end; it.increment(ec)) {
      if (ec) throw std::invalid_argument("records directory " + root.string() + ": " + ec.message());
      const std::string name = it->path().filename().string();
      if (it->is_directory(ec) && !it->is_symlink(ec) && (name == "figures" || name.front() == '.')) {
        it.disable_recursion_pending();
        continue;
      }
      if (!it->is_regular_file(ec) || !is_record_name(name)) continue;
      const auto [at, fresh] = r.files.emplace(name, it->path());
      if (!fresh && !fs::equivalent(at->second, it->path(), ec)) {
        throw std::invalid_argument(name + " found twice: " + at->second.string() + " and " + it->path().string() +
                                    " (give collect the records of one run, each once)");
      }
    }
  }
  return r;
}

}  // namespace cefc::tools::run
