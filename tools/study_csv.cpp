// runs.csv: the header, one row per run (RFC 4180 quoting, numbers %.6g), the line
// splitter and the reader of the finished rows (resume, shard merge). Contract in tools/study.hpp.
#include "tools/study.hpp"

#include <fstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "core/bounds.hpp"
#include "runtime/format.hpp"
#include "tools/study_schema.hpp"

namespace cefc::tools {

namespace {

std::string num(double v) { return runtime::format_g(v, 6); }

}  // namespace

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += c == '\n' ? ' ' : c;
  }
  return q + "\"";
}


std::vector<std::string> csv_header(const StudySpec& spec) {
  std::vector<std::string> h{"run_key"};
  for (const auto& c : swept_columns(spec)) h.push_back(c);
  for (const auto& c : study_schema::metric_columns()) h.emplace_back(c.name);
  return h;
}

std::string csv_header_line(const StudySpec& spec) {
  const auto header = csv_header(spec);
  std::string line;
  for (size_t j = 0; j < header.size(); ++j) {
    if (j) line += ',';
    line += csv_field(header[j]);
  }
  return line;
}

std::string csv_row(const StudyRun& run, const RunOutcome& o) {
  std::vector<std::string> f{run.key};
  f.insert(f.end(), run.columns.begin(), run.columns.end());
  f.push_back(o.law);
  f.push_back(std::to_string(o.n));
  f.push_back(o.network);
  f.push_back(std::to_string(o.silent_after));
  f.push_back(o.formation_time_s ? num(*o.formation_time_s) : "");
  for (double v : {o.leader_iae, o.leader_rms, o.leader_max_error, o.max_follower_error, o.final_max_error}) {
    f.push_back(num(v));
  }
  f.push_back(o.converged ? "1" : "0");
  f.push_back(o.finite ? "1" : "0");
  for (std::int64_t v : {o.steps, o.hold_steps, o.tail_steps, o.nonfinite_steps}) f.push_back(std::to_string(v));
  f.push_back(std::to_string(o.sent));
  f.push_back(std::to_string(o.delivered));
  f.push_back(num(o.wall_ms));
  f.push_back(o.bound_ref_s ? num(*o.bound_ref_s) : "");
  f.push_back(num(o.bound_free_s));
  const auto ra = core::bound_ratio(o.converged, o.formation_time_s, o.bound_ref_s);
  const auto rf = core::bound_ratio(o.converged, o.formation_time_s, o.bound_free_s);
  f.push_back(ra ? num(*ra) : "");
  f.push_back(rf ? num(*rf) : "");
  std::string line;
  for (size_t j = 0; j < f.size(); ++j) {
    if (j) line += ',';
    line += csv_field(f[j]);
  }
  return line;
}

std::vector<std::string> csv_split(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (size_t j = 0; j < line.size(); ++j) {
    const char c = line[j];
    if (quoted) {
      if (c == '"' && j + 1 < line.size() && line[j + 1] == '"') {
        out.back() += '"';
        ++j;
      } else if (c == '"') {
        quoted = false;
      } else {
        out.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.emplace_back();
    } else if (c != '\r') {
      out.back() += c;
    }
  }
  return out;
}

RunsCsv read_runs_csv(const std::filesystem::path& csv, const std::string& header,
                      const std::string& header_mismatch) {
  RunsCsv out;
  std::ifstream in(csv);
  const std::size_t columns = csv_split(header).size();
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    if (!out.has_header) {
      if (line != header) throw std::invalid_argument(csv.string() + ": " + header_mismatch);
      out.has_header = true;
      continue;
    }
    auto f = csv_split(line);
    if (f.size() == columns) out.rows[std::move(f[0])] = line;
  }
  return out;
}

}  // namespace cefc::tools
