#include "runtime/files.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace cefc::runtime {

std::string read_text_file(const std::string& path, const std::string& option) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw std::invalid_argument(option + " = \"" + path + "\" (cannot read the file: not a regular file)");
  }
  std::ifstream f(path);
  if (!f) throw std::invalid_argument(option + " = \"" + path + "\" (cannot read the file)");
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

void write_file_atomic(const std::filesystem::path& path, const std::string& text) {
  const auto tmp = path.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::trunc);
    if (!f) throw std::runtime_error("cannot write " + tmp);
    f << text;
    if (!f.flush()) throw std::runtime_error("cannot write " + tmp);
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace cefc::runtime
