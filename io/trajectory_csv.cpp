#include "io/trajectory_csv.hpp"

#include <cerrno>
#include <charconv>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <stdexcept>

namespace cefc::io {
namespace {
constexpr size_t kBufferBytes = 1 << 20;
}  // namespace

TrajectoryCsvWriter::TrajectoryCsvWriter(const std::filesystem::path& file) : path_(file) {
  file_ = std::fopen(file.c_str(), "wb");
  if (file_ == nullptr) {
    throw std::runtime_error("cannot create " + file.string() + ": " + std::strerror(errno));
  }
  buf_.reserve(kBufferBytes + 512);
  buf_ += kHeader;
  buf_ += '\n';
}

TrajectoryCsvWriter::~TrajectoryCsvWriter() {
  try {
    flush();
  } catch (...) {
    // Destructors must not throw; a caller that cares calls flush() itself.
  }
  if (file_ != nullptr) std::fclose(file_);
}

void TrajectoryCsvWriter::put(double v) {
  char tmp[32];
  // Shortest representation that round-trips (C++17 <charconv>); "-0" keeps the sign.
  const auto r = std::to_chars(tmp, tmp + sizeof tmp, v);
  buf_.append(tmp, r.ptr);
}

void TrajectoryCsvWriter::write_row(double t, int robot, const core::Pose2& pose,
                                    const core::Vec2& v_applied, const core::LawOutput& law) {
  put(t);
  buf_ += ',';
  char tmp[16];
  const auto r = std::to_chars(tmp, tmp + sizeof tmp, robot);
  buf_.append(tmp, r.ptr);
  for (const double x : {pose.x, pose.y, pose.theta, v_applied.x(), v_applied.y(), law.e.x(),
                         law.e.y(), law.E.x(), law.E.y(), law.q, law.V}) {
    buf_ += ',';
    put(x);
  }
  buf_ += '\n';
  ++rows_;
  if (buf_.size() >= kBufferBytes) flush();
}

void TrajectoryCsvWriter::flush() {
  if (file_ == nullptr) return;
  if (!buf_.empty()) {
    const size_t want = buf_.size();
    const size_t n = std::fwrite(buf_.data(), 1, want, file_);
    buf_.clear();
    if (n != want) {
      throw std::runtime_error("writing " + path_.string() + " failed: " + std::strerror(errno));
    }
  }
  if (std::fflush(file_) != 0) {
    throw std::runtime_error("writing " + path_.string() + " failed: " + std::strerror(errno));
  }
}

void for_each_trajectory_row(const std::filesystem::path& file, const std::function<void(const TrajectoryRow&)>& each,
                             TornTail torn_tail) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot open " + file.string());
  std::string line;
  const bool got_header = static_cast<bool>(std::getline(in, line));
  if (torn_tail == TornTail::kDrop && (!got_header || in.eof())) return;  // killed before any row
  if (!got_header || line != TrajectoryCsvWriter::kHeader) {
    throw std::runtime_error(file.string() + ":1: expected the header " +
                             TrajectoryCsvWriter::kHeader);
  }
  long lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (in.eof() && torn_tail == TornTail::kDrop) break;  // no newline: cut short by a kill
    double f[13];
    const char* p = line.c_str();
    int got = 0;
    for (; got < 13; ++got) {
      char* end = nullptr;
      f[got] = std::strtod(p, &end);
      if (end == p || (*end != ',' && *end != '\0') || (*end == '\0' && got != 12)) break;
      p = end + 1;
    }
    if (got != 13) {
      throw std::runtime_error(file.string() + ":" + std::to_string(lineno) +
                               ": expected 13 numbers, got \"" + line + "\"");
    }
    TrajectoryRow r;
    r.t = f[0];
    r.robot = static_cast<int>(f[1]);
    r.pose = {f[2], f[3], f[4]};
    r.v = {f[5], f[6]};
    r.e = {f[7], f[8]};
    r.E = {f[9], f[10]};
    r.q = f[11];
    r.V = f[12];
    each(r);
  }
}

std::vector<TrajectoryRow> read_trajectory_csv(const std::filesystem::path& file, TornTail torn_tail) {
  std::vector<TrajectoryRow> rows;
  for_each_trajectory_row(file, [&rows](const TrajectoryRow& r) { rows.push_back(r); }, torn_tail);
  return rows;
}

}  // namespace cefc::io
