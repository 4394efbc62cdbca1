// run.mcap's channels and messages. Contract in io/run_mcap.hpp.
#include "io/run_mcap.hpp"

#include <charconv>
#include <algorithm>
#include <cmath>
#include <string_view>
#include <stdexcept>

#include "runtime/build_info.hpp"
#include "io/foxglove_schemas.hpp"

namespace cefc::io {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

// JSON text written directly (a message per robot per step: no DOM). Numbers in the
// shortest form that reads back to the same double (as trajectory.csv's), non-finite
// ones as null.
class Text {
 public:
  std::string s;
  Text& raw(std::string_view t) {
    s.append(t);
    return *this;
  }
  Text& num(double v) {
    if (!std::isfinite(v)) return raw("null");
    char b[32];
    const auto r = std::to_chars(b, b + sizeof b, v);
    s.append(b, r.ptr);
    return *this;
  }
  Text& num(std::uint64_t v) { return raw(std::to_string(v)); }
  Text& stamp(std::uint64_t ns) {
    return raw("{\"sec\":").num(ns / 1000000000u).raw(",\"nsec\":").num(ns % 1000000000u).raw("}");
  }
  Text& vec3(double x, double y, double z) {
    return raw("{\"x\":").num(x).raw(",\"y\":").num(y).raw(",\"z\":").num(z).raw("}");
  }
  Text& yaw(double theta) {
    return raw("{\"x\":0,\"y\":0,\"z\":").num(std::sin(theta / 2)).raw(",\"w\":").num(std::cos(theta / 2)).raw("}");
  }
  Text& pose(double x, double y, double z, double theta = 0.0) {
    return raw("{\"position\":").vec3(x, y, z).raw(",\"orientation\":").yaw(theta).raw("}");
  }
  Text& color(const char* rgba) { return raw(rgba); }
  /// A SceneEntity in the world frame up to its primitive lists (the caller writes them,
  /// each as ,"name":[...], all eight, then closes with }).
  Text& entity(std::string_view id, std::uint64_t ns) {
    return raw("{\"timestamp\":").stamp(ns).raw(",\"frame_id\":\"world\",\"id\":\"").raw(id)
        .raw("\",\"lifetime\":{\"sec\":0,\"nsec\":0},\"frame_locked\":false,\"metadata\":[]");
  }
};

constexpr const char* kWhite = "{\"r\":1,\"g\":1,\"b\":1,\"a\":1}";

void line(Text& t, int type, const std::vector<core::Vec2>& points, double thickness, const char* color) {
  t.raw("{\"type\":").num(static_cast<std::uint64_t>(type)).raw(",\"pose\":").pose(0, 0, 0);
  t.raw(",\"thickness\":").num(thickness).raw(",\"scale_invariant\":false,\"points\":[");
  for (size_t j = 0; j < points.size(); ++j) t.raw(j ? "," : "").vec3(points[j].x(), points[j].y(), 0.02);
  t.raw("],\"color\":").color(color).raw(",\"colors\":[],\"indices\":[]}");
}

// An entity with one line and no other primitive.
std::string line_entity(std::string_view id, std::uint64_t ns, int type, const std::vector<core::Vec2>& points,
                        double thickness, const char* color) {
  Text t;
  t.entity(id, ns).raw(",\"arrows\":[],\"cubes\":[],\"spheres\":[],\"cylinders\":[],\"lines\":[");
  line(t, type, points, thickness, color);
  t.raw("],\"triangles\":[],\"texts\":[],\"models\":[]}");
  return t.s;
}

void robot_entity(Text& t, const TrajectoryRow& r, std::uint64_t ns) {
  const char* c = r.robot == 0   ? "{\"r\":0.6,\"g\":0.6,\"b\":0.6,\"a\":0.5}"
                  : r.robot == 1 ? "{\"r\":0.9,\"g\":0.25,\"b\":0.2,\"a\":1}"
                                 : "{\"r\":0.25,\"g\":0.5,\"b\":0.95,\"a\":1}";
  const double x = r.pose.x, y = r.pose.y, th = r.pose.theta;
  const std::string label = r.robot == 0 ? "0 (reference)" : std::to_string(r.robot);
  t.entity("robot_" + std::to_string(r.robot), ns);
  t.raw(",\"arrows\":[{\"pose\":").pose(x, y, 0.22, th);
  t.raw(",\"shaft_length\":0.35,\"shaft_diameter\":0.06,\"head_length\":0.15,\"head_diameter\":0.14,\"color\":")
      .color(kWhite);
  t.raw("}],\"cubes\":[{\"pose\":").pose(x, y, 0.1, th).raw(",\"size\":").vec3(0.5, 0.5, 0.2).raw(",\"color\":").color(c);
  t.raw("}],\"spheres\":[],\"cylinders\":[],\"lines\":[],\"triangles\":[],\"texts\":[{\"pose\":").pose(x, y, 0.6);
  t.raw(",\"billboard\":true,\"font_size\":14,\"scale_invariant\":true,\"color\":").color(kWhite);
  t.raw(",\"text\":\"").raw(label).raw("\"}],\"models\":[]}");
}

json control_schema() {
  const json num = {{"type", {"number", "null"}}};
  const json xy = {{"type", "object"}, {"properties", {{"x", num}, {"y", num}}}, {"required", {"x", "y"}}};
  return {{"title", "cefc.RobotControl"},
          {"description", "One robot's errors, coupling and command at one step (trajectory.csv's columns)"},
          {"type", "object"},
          {"properties", {{"t", num}, {"robot", {{"type", "integer"}}}, {"e", xy}, {"e_norm", num}, {"E", xy},
                          {"E_norm", num}, {"q", num}, {"V", num}, {"command", xy}}},
          {"required", {"t", "robot", "e", "e_norm", "E", "E_norm", "q", "V", "command"}}};
}

std::string text_of(const json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }

}  // namespace

std::uint64_t log_time_ns(double t) { return t > 0 ? static_cast<std::uint64_t>(std::llround(t * 1e9)) : 0; }

RunMcapWriter::RunMcapWriter(const fs::path& file, const core::Scenario& sc, const std::vector<core::Vec2>& reference_path,
                             const json& summary, McapWriter::Options options)
    : mcap_(file, std::move(options)), n_(sc.n()), offsets_(static_cast<size_t>(sc.n()) + 1, core::Vec2::Zero()),
      reference_(reference_path), summary_(summary) {
  for (size_t j = 0; j < sc.formation.size() && j + 2 < offsets_.size(); ++j) offsets_[j + 2] = sc.formation[j].offset();
  const auto scene = mcap_.add_schema("foxglove.SceneUpdate", "jsonschema", foxglove::json_schema("foxglove.SceneUpdate"));
  const auto tf = mcap_.add_schema("foxglove.FrameTransform", "jsonschema", foxglove::json_schema("foxglove.FrameTransform"));
  const auto control = mcap_.add_schema("cefc.RobotControl", "jsonschema", control_schema().dump());
  scene_ = mcap_.add_channel(scene, "/scene", "json");
  reference_ch_ = mcap_.add_channel(scene, "/reference", "json");
  tf_ = mcap_.add_channel(tf, "/tf", "json");
  for (int i = 1; i <= n_; ++i) {
    control_.push_back(mcap_.add_channel(control, "/robot_" + std::to_string(i) + "/control", "json",
                                         {{"robot", std::to_string(i)}}));
  }
}

void RunMcapWriter::step(const std::vector<TrajectoryRow>& rows) {
  if (rows.size() != static_cast<size_t>(n_) + 1) {
    throw std::invalid_argument("run.mcap: a step needs " + std::to_string(n_ + 1) + " rows, got " + std::to_string(rows.size()));
  }
  for (int i = 0; i <= n_; ++i) {
    if (rows[i].robot != i) throw std::invalid_argument("run.mcap: rows are not one step's robots 0..n");
  }
  const std::uint64_t ns = log_time_ns(rows[0].t);
  if (first_) {
    mcap_.write(reference_ch_, ns, "{\"deletions\":[],\"entities\":[" +
                                       line_entity("reference", ns, 0, reference_, 0.04, "{\"r\":1,\"g\":0.75,\"b\":0.1,\"a\":0.9}") +
                                       "]}");
    first_ = false;
  }
  Text scene, desired;
  std::vector<core::Vec2> links;
  scene.raw("{\"deletions\":[],\"entities\":[");
  desired.raw(",").entity("desired", ns).raw(",\"arrows\":[],\"cubes\":[],\"spheres\":[");
  for (int i = 0; i <= n_; ++i) {
    const TrajectoryRow& r = rows[i];
    if (i > 0) scene.raw(",");
    robot_entity(scene, r, ns);
    if (i == 0) continue;
    const core::Vec2 pred(rows[i - 1].pose.x, rows[i - 1].pose.y);
    const core::Vec2 d = pred + offsets_[i];
    desired.raw(i > 1 ? "," : "").raw("{\"pose\":").pose(d.x(), d.y(), 0.1).raw(",\"size\":").vec3(0.2, 0.2, 0.2);
    desired.raw(",\"color\":{\"r\":0.2,\"g\":0.9,\"b\":0.4,\"a\":0.8}}");
    links.push_back(pred);
    links.emplace_back(r.pose.x, r.pose.y);
  }
  desired.raw("],\"cylinders\":[],\"lines\":[],\"triangles\":[],\"texts\":[],\"models\":[]}");
  scene.raw(desired.s).raw(",").raw(line_entity("links", ns, 2, links, 0.03, "{\"r\":0.85,\"g\":0.85,\"b\":0.85,\"a\":0.9}"));
  mcap_.write(scene_, ns, scene.raw("]}").s);
  for (const TrajectoryRow& r : rows) {
    Text t;
    t.raw("{\"timestamp\":").stamp(ns).raw(",\"parent_frame_id\":\"world\",\"child_frame_id\":\"robot_");
    t.raw(std::to_string(r.robot)).raw("\",\"translation\":").vec3(r.pose.x, r.pose.y, 0);
    mcap_.write(tf_, ns, t.raw(",\"rotation\":").yaw(r.pose.theta).raw("}").s);
  }
  for (int i = 1; i <= n_; ++i) {
    const TrajectoryRow& r = rows[i];
    Text t;
    t.raw("{\"t\":").num(r.t).raw(",\"robot\":").num(static_cast<std::uint64_t>(i));
    t.raw(",\"e\":{\"x\":").num(r.e.x()).raw(",\"y\":").num(r.e.y()).raw("},\"e_norm\":").num(r.e.norm());
    t.raw(",\"E\":{\"x\":").num(r.E.x()).raw(",\"y\":").num(r.E.y()).raw("},\"E_norm\":").num(r.E.norm());
    t.raw(",\"q\":").num(r.q).raw(",\"V\":").num(r.V);
    t.raw(",\"command\":{\"x\":").num(r.v.x()).raw(",\"y\":").num(r.v.y()).raw("}}");
    mcap_.write(control_[i - 1], ns, t.s);
  }
}

void RunMcapWriter::close() {
  std::map<std::string, std::string> meta{{"git_commit", runtime::git_commit()},
                                          {"tool", std::string("cefc ") + runtime::tool_version()},
                                          {"n", std::to_string(n_)}};
  if (summary_.is_object()) {
    for (const char* k : {"command", "formation_time_s", "converged", "finite", "steps", "leader_iae"}) {
      if (summary_.contains(k)) meta[k] = text_of(summary_[k]);
    }
    if (summary_.contains("scenario") && summary_["scenario"].contains("law")) meta["law"] = summary_["scenario"]["law"].dump();
  }
  mcap_.add_metadata("cefc", meta);
  mcap_.close();
}

std::vector<core::Vec2> reference_path(const core::Scenario& sc) {
  core::Vec2 p(sc.robots.empty() ? 0.0 : sc.robots[0].x, sc.robots.empty() ? 0.0 : sc.robots[0].y);
  std::vector<core::Vec2> path{p};
  double t = 0;
  for (const auto& seg : sc.reference) {
    const double end = std::min(seg.until, sc.duration);
    if (end > t) {
      p += seg.v * (end - t);
      path.push_back(p);
      t = end;
    }
    if (t >= sc.duration) break;
  }
  return path;
}

void StepRows::add(const TrajectoryRow& r) {
  if (r.robot == 0) rows_.clear();
  rows_.push_back(r);
  if (r.robot == n_ && rows_.size() == static_cast<size_t>(n_) + 1) complete_ = true;
  else complete_ = false;
}

fs::path write_run_mcap(const fs::path& dir, const core::Scenario& sc, const json& summary) {
  const fs::path file = dir / "run.mcap";
  RunMcapWriter w(file, sc, reference_path(sc), summary);
  StepRows step(sc.n());
  for_each_trajectory_row(dir / "trajectory.csv", [&](const TrajectoryRow& r) {
    if (step.add(r), step.complete()) w.step(step.rows());
  });
  w.close();
  return file;
}

}  // namespace cefc::io
