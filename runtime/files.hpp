// Whole-file reads and atomic writes (tmp + rename, so a watcher never sees half a file).
#pragma once

#include <filesystem>
#include <string>

namespace cefc::runtime {

/// A whole text file; throws std::invalid_argument "<option> = "<path>" (cannot read
/// the file)" when it cannot be read or is not a regular file.
std::string read_text_file(const std::string& path, const std::string& option);

/// Writes `text` to `path` atomically: `path`.tmp created with `mode` (private keys:
/// 0600), written, then renamed over `path`, so a reader never sees half a file.
/// Throws std::runtime_error naming the file when it cannot be written.
void write_file_atomic(const std::filesystem::path& path, const std::string& text, unsigned mode = 0644);

}  // namespace cefc::runtime
