#include "runtime/files.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace cefc::runtime {

namespace {

std::string limit_text() {
  return "the " + std::to_string(kMaxInputFileBytes) + " bytes (16 MiB) allowed for an input file";
}
std::string too_large(std::uintmax_t bytes) {
  return std::to_string(bytes) + " bytes (larger than " + limit_text() + ")";
}

// At most kMaxInputFileBytes + 1 bytes of `in` (one more tells that it is too large).
std::string read_bounded(std::istream& in) {
  std::string text;
  char buf[65536];
  while (in && text.size() <= kMaxInputFileBytes) {
    in.read(buf, sizeof buf);
    text.append(buf, static_cast<std::size_t>(in.gcount()));
  }
  return text;
}

}  // namespace

std::string read_input_file(const std::filesystem::path& path, const std::string& what) {
  // Appended piecewise: GCC 12's -Wrestrict misfires on "\"" + std::string.
  std::string name = what;
  name += " \"";
  name += path.string();
  name += '"';
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  if (std::filesystem::is_directory(st)) throw std::invalid_argument(name + " is a directory");
  if (std::filesystem::is_regular_file(st)) {
    const std::uintmax_t size = std::filesystem::file_size(path, ec);
    if (!ec && size > kMaxInputFileBytes) throw std::invalid_argument(name + " is " + too_large(size));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument("cannot open " + name);
  std::string text = read_bounded(in);
  if (text.size() > kMaxInputFileBytes) throw std::invalid_argument(name + " is larger than " + limit_text());
  return text;
}

std::string read_text_file(const std::string& path, const std::string& option) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw std::invalid_argument(option + " = \"" + path + "\" (cannot read the file: not a regular file)");
  }
  return read_input_file(path, option);
}

void write_file_atomic(const std::filesystem::path& path, const std::string& text, unsigned mode) {
  const std::string tmp = path.string() + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, static_cast<mode_t>(mode));
  if (fd < 0) throw std::runtime_error("cannot create " + tmp + ": " + std::strerror(errno));
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int e = errno;
      ::close(fd);
      throw std::runtime_error("writing " + tmp + " failed: " + std::strerror(e));
    }
    done += static_cast<std::size_t>(n);
  }
  ::fchmod(fd, static_cast<mode_t>(mode));  // whatever the umask took away or an old file had
  if (::close(fd) != 0) throw std::runtime_error("writing " + tmp + " failed: " + std::strerror(errno));
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw std::runtime_error("cannot rename " + tmp + " to " + path.string() + ": " + ec.message());
}

}  // namespace cefc::runtime
