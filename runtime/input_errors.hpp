// Several input mistakes reported at once: one line each (e.g. "study.yaml:7: grid.law.q =
// []: expected a non-empty list"). what() is the lines joined by '\n'; a front end prints
// each line on its own (tools/main.cpp: "cefc: " + line). An std::invalid_argument, so a
// caller that knows only that type still maps it to the bad-input exit code.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace cefc::runtime {

class InputErrors : public std::invalid_argument {
 public:
  explicit InputErrors(std::vector<std::string> lines)
      : std::invalid_argument(join(lines)), lines_(std::move(lines)) {}
  const std::vector<std::string>& lines() const { return lines_; }

 private:
  static std::string join(const std::vector<std::string>& lines) {
    std::string s;
    for (const auto& l : lines) {
      if (!s.empty()) s += '\n';
      s += l;
    }
    return s;
  }
  std::vector<std::string> lines_;
};

}  // namespace cefc::runtime
