// Whole-file reads and atomic writes (tmp + rename, so a watcher never sees half a file).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

namespace cefc::runtime {

/// The largest input file a cefc program reads (a scenario, a study, a DDS config):
/// 16 MiB. A bigger one is refused before it is parsed (a YAML parser holds many times
/// a file's size: 200 MB of YAML took 7.9 GB before std::bad_alloc). The project's
/// largest real input is a few kB.
inline constexpr std::uintmax_t kMaxInputFileBytes = std::uintmax_t{16} << 20;

/// The whole input file `path` (a regular file, a pipe or a device), read only while it
/// stays within kMaxInputFileBytes. `what` names it in errors ("scenario file"); throws
/// std::invalid_argument
///   <what> "<path>" is a directory
///   cannot open <what> "<path>"
///   <what> "<path>" is <size> bytes (larger than the 16777216 bytes (16 MiB) allowed for an input file)
std::string read_input_file(const std::filesystem::path& path, const std::string& what);

/// read_input_file(path, option) of a regular file; throws std::invalid_argument
/// "<option> = "<path>" (cannot read the file: not a regular file)" for anything else.
std::string read_text_file(const std::string& path, const std::string& option);

/// Writes `text` to `path` atomically: `path`.tmp created with `mode` (private keys:
/// 0600), written, then renamed over `path`, so a reader never sees half a file.
/// Throws std::runtime_error naming the file when it cannot be written.
void write_file_atomic(const std::filesystem::path& path, const std::string& text, unsigned mode = 0644);

}  // namespace cefc::runtime
