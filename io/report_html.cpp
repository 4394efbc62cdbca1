// report.html: the frames, the summary table and the page. Contract in io/report_html.hpp.
#include "io/report_html.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/bounds.hpp"
#include "io/law_text.hpp"
#include "io/run_mcap.hpp"
#include "runtime/files.hpp"
#include "runtime/format.hpp"

namespace cefc::io {
namespace html {
extern const char* const kPage;
}  // namespace html

namespace fs = std::filesystem;
using json = nlohmann::json;

ReplayFrames::ReplayFrames(int n, std::int64_t expected_steps)
    : current_(n), stride_(std::max<std::int64_t>(1, (expected_steps + static_cast<std::int64_t>(kMaxFrames) - 2) /
                                                    static_cast<std::int64_t>(kMaxFrames - 1))) {}

void ReplayFrames::add(const TrajectoryRow& r) {
  if (!any_ && std::isfinite(r.pose.x) && std::isfinite(r.pose.y)) {
    xmin = xmax = r.pose.x;
    ymin = ymax = r.pose.y;
    any_ = true;
  }
  if (std::isfinite(r.pose.x) && std::isfinite(r.pose.y)) {
    xmin = std::min(xmin, r.pose.x);
    xmax = std::max(xmax, r.pose.x);
    ymin = std::min(ymin, r.pose.y);
    ymax = std::max(ymax, r.pose.y);
  }
  current_.add(r);
  if (!current_.complete()) return;
  if (steps % stride_ == 0) kept_.push_back(current_.rows());
  last_ = current_.rows();
  ++steps;
}

std::vector<std::vector<TrajectoryRow>> ReplayFrames::frames() const {
  auto f = kept_;
  if (!last_.empty() && (f.empty() || f.back().front().t != last_.front().t)) f.push_back(last_);
  return f;
}

namespace {

std::string num(double v, int sig = 7) { return std::isfinite(v) ? runtime::format_g(v, sig) : "null"; }

std::string escape(const std::string& s) {
  std::string o;
  for (const char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

// The frames as the page's JSON (numbers to 7 significant digits; "</" never occurs).
std::string data_json(const ReplayFrames& fr, const core::Scenario& sc, const json& summary) {
  const auto frames = fr.frames();
  std::ostringstream d;
  const auto list = [&d, &frames](const char* key, auto value) {
    d << ",\"" << key << "\":[";
    bool first = true;
    for (const auto& rows : frames) {
      for (const auto& r : rows) {
        d << (first ? "" : ",") << value(r);
        first = false;
      }
    }
    d << "]";
  };
  d << "{\"n\":" << sc.n() << ",\"W\":" << kSceneWidth << ",\"H\":" << kSceneHeight << ",\"margin\":" << kSceneMargin;
  d << ",\"threshold\":" << num(sc.threshold) << ",\"formation_time\":"
    << (summary.contains("formation_time_s") && summary["formation_time_s"].is_number()
            ? num(summary["formation_time_s"].get<double>())
            : std::string("null"));
  d << ",\"bounds\":[" << num(fr.xmin, 17) << "," << num(fr.xmax, 17) << "," << num(fr.ymin, 17) << ","
    << num(fr.ymax, 17) << "]";
  d << ",\"t\":[";
  for (size_t f = 0; f < frames.size(); ++f) d << (f ? "," : "") << num(frames[f].front().t, 10);
  d << "]";
  list("x", [](const TrajectoryRow& r) { return num(r.pose.x, 10); });
  list("y", [](const TrajectoryRow& r) { return num(r.pose.y, 10); });
  list("th", [](const TrajectoryRow& r) { return num(r.pose.theta, 5); });
  list("e", [](const TrajectoryRow& r) { return num(r.e.norm(), 5); });
  d << ",\"V\":[";
  for (size_t f = 0; f < frames.size(); ++f) {
    double v = 0;
    for (size_t i = 1; i < frames[f].size(); ++i) v += frames[f][i].V;
    d << (f ? "," : "") << num(v, 5);
  }
  d << "],\"offsets\":[[0,0]";
  for (int i = 1; i <= sc.n(); ++i) {
    const core::Vec2 o = i >= 2 && static_cast<size_t>(i - 2) < sc.formation.size() ? sc.formation[i - 2].offset()
                                                                                   : core::Vec2::Zero();
    d << ",[" << num(o.x()) << "," << num(o.y()) << "]";
  }
  const std::vector<core::Vec2> ref = reference_path(sc);
  d << "],\"ref\":[";
  for (size_t j = 0; j < ref.size(); ++j) d << (j ? "," : "") << "[" << num(ref[j].x(), 10) << "," << num(ref[j].y(), 10) << "]";
  d << "]}";
  return d.str();
}

std::string seconds(const json& v) { return v.is_number() ? runtime::format_fixed(v.get<double>(), 2) + " s" : "-"; }

std::string summary_rows(const core::Scenario& sc, const json& s, const ReplayFrames& fr) {
  std::ostringstream r;
  const auto row = [&r](const std::string& k, const std::string& v) { r << "<tr><td>" << k << "</td><td>" << v << "</td></tr>\n"; };
  row("law", "<b id=\"law\">" + escape(std::string(core::to_string(sc.law.kind))) + "</b> (" + escape(law_gains(sc.law)) + ")");
  row("robots", "n = " + std::to_string(sc.n()) + " after robot 0 (the reference); reading " +
                    escape(std::string(core::to_string(sc.reading))));
  const json ft = s.value("formation_time_s", json());
  row("formation time", "<b id=\"formation-time\">" +
                            (ft.is_number() ? runtime::format_fixed(ft.get<double>(), 2) + " s" : std::string("never")) +
                            "</b> (every follower within " + num(sc.threshold, 4) + " m from then on)");
  const json b = s.value("bounds", json::object());
  const auto ratio = [](const json& v) { return v.is_number() ? num(v.get<double>(), 4) : std::string("-"); };
  row("lower bound, leader on the reference",
      seconds(b.value("leader_on_reference_s", json())) + " (ratio " + ratio(b.value("ratio_leader_on_reference", json())) + ")");
  row("lower bound, chain free to meet",
      seconds(b.value("chain_free_s", json())) + " (ratio " + ratio(b.value("ratio_chain_free", json())) + ")");
  if (s.value("leader_iae", json()).is_number()) row("leader IAE", num(s["leader_iae"].get<double>(), 4) + " m s");
  const bool conv = s.value("converged", json()).is_boolean() && s["converged"].get<bool>();
  row("converged", std::string("<span id=\"converged\" class=\"") + (conv ? "yes\">yes" : "no\">no") + "</span>: " +
                       escape(converged_why(s, sc.threshold)));
  row("run", "cefc " + escape(s.value("command", std::string("?"))) + ", " + std::to_string(fr.steps) +
                 " recorded steps (" + std::to_string(fr.frames().size()) + " shown), dt = " + num(sc.dt, 4) + " s");
  row("commit", escape(s.value("git_commit", std::string("?"))) + ", " + escape(s.value("created_utc", std::string(""))));
  return r.str();
}

// Why a finished, finite run did not converge, from the summary's metrics.
std::vector<std::string> reasons(const json& s, double threshold) {
  const std::string thr = num(threshold, 4) + " m";
  std::vector<std::string> why;
  if (!s.value("formation_time_s", json()).is_number()) {
    why.push_back("the formation never completed (not every follower stayed within " + thr + " to the end)");
  }
  if (s.contains("final_error") && s["final_error"].is_array() && !s["final_error"].empty() &&
      s["final_error"][0].is_number() && s["final_error"][0].get<double>() >= threshold) {
    why.push_back("the leader ended " + num(s["final_error"][0].get<double>(), 3) + " m from robot 0 (threshold " + thr + ")");
  }
  if (s.contains("events") && s["events"].is_object() && s["events"].contains("totals") &&
      s["events"]["totals"].value("attack", 0) > 0) {
    why.push_back(std::to_string(s["events"]["totals"].value("attack", 0)) + " events of attack kinds");
  }
  return why;
}

void replace(std::string& s, const std::string& what, const std::string& with) {
  const auto at = s.find(what);
  if (at != std::string::npos) s.replace(at, what.size(), with);
}

}  // namespace

std::string converged_why(const json& s, double threshold) {
  const std::string thr = num(threshold, 4) + " m";
  if (s.value("interrupted", false)) return "the run was interrupted after " + s.value("steps", json()).dump() + " steps";
  if (!s.contains("converged") || s["converged"].is_null()) return "no metrics (the run did not finish)";
  if (s.value("finite", json()).is_boolean() && !s["finite"].get<bool>()) {
    return "non-finite values (" + s.value("nonfinite_steps", json(0)).dump() + " law calls rejected their input)";
  }
  const json ft = s.value("formation_time_s", json());
  if (s["converged"].get<bool>()) {
    return "the formation completed at " + seconds(ft) + " (every follower within " + thr +
           " from then on), the leader ended within " + thr + ", every value finite";
  }
  std::vector<std::string> why;
  if (s.contains("why_not_converged") && s["why_not_converged"].is_array()) {  // the summary's own reasons
    for (const auto& w : s["why_not_converged"]) {
      if (w.is_object() && w.contains("text") && w["text"].is_string()) why.push_back(w["text"].get<std::string>());
    }
  }
  if (why.empty()) why = reasons(s, threshold);
  if (why.empty()) return "see summary.json";
  std::string out;
  for (const auto& w : why) out += (out.empty() ? "" : "; ") + w;
  return out;
}

std::string report_html(const ReplayFrames& frames, const core::Scenario& sc, const json& summary) {
  std::string page = html::kPage;
  const std::string title = "cefc " + summary.value("command", std::string("run")) + ": " +
                            std::string(core::to_string(sc.law.kind)) + " law (" + law_gains(sc.law) +
                            "), n = " + std::to_string(sc.n());
  replace(page, "@TITLE@", escape(title));
  replace(page, "@TITLE@", escape(title));
  replace(page, "@SUMMARY@", summary_rows(sc, summary, frames));
  replace(page, "@DATA@", data_json(frames, sc, summary));
  return page;
}

fs::path write_report_html(const fs::path& dir, const core::Scenario& sc, const json& summary) {
  ReplayFrames frames(sc.n(), sc.record_every > 0 ? sc.steps() / sc.record_every + 1 : 0);
  for_each_trajectory_row(dir / "trajectory.csv", [&frames](const TrajectoryRow& r) { frames.add(r); });
  const fs::path file = dir / "report.html";
  runtime::write_file_atomic(file, report_html(frames, sc, summary));
  return file;
}

}  // namespace cefc::io
