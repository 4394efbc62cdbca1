#include "runtime/files.hpp"

#include <cerrno>
#include <cstring>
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
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw std::runtime_error("cannot create " + tmp + ": " + std::strerror(errno));
    f << text;
    if (!f.flush()) throw std::runtime_error("writing " + tmp + " failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw std::runtime_error("cannot rename " + tmp + " to " + path.string() + ": " + ec.message());
}

}  // namespace cefc::runtime
