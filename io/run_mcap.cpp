// run.mcap's channels and messages. Contract in io/run_mcap.hpp.
#include "io/run_mcap.hpp"

#include <cmath>
#include <stdexcept>

#include "io/build_info.hpp"
#include "io/foxglove_schemas.hpp"
#include "io/polyline.hpp"

namespace cefc::io {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

json stamp(std::uint64_t ns) { return {{"sec", ns / 1000000000u}, {"nsec", ns % 1000000000u}}; }
json vec3(double x, double y, double z) { return {{"x", x}, {"y", y}, {"z", z}}; }
json yaw(double theta) {
  return {{"x", 0.0}, {"y", 0.0}, {"z", std::sin(theta / 2)}, {"w", std::cos(theta / 2)}};
}
json pose(double x, double y, double z, double theta = 0.0) { return {{"position", vec3(x, y, z)}, {"orientation", yaw(theta)}}; }
json color(double r, double g, double b, double a) { return {{"r", r}, {"g", g}, {"b", b}, {"a", a}}; }

// A SceneEntity in the world frame with every primitive list empty.
json entity(const std::string& id, std::uint64_t ns) {
  json e = {{"timestamp", stamp(ns)}, {"frame_id", "world"}, {"id", id}, {"lifetime", {{"sec", 0}, {"nsec", 0}}},
            {"frame_locked", false}, {"metadata", json::array()}};
  for (const char* k : {"arrows", "cubes", "spheres", "cylinders", "lines", "triangles", "texts", "models"}) {
    e[k] = json::array();
  }
  return e;
}

json line(int type, const std::vector<core::Vec2>& points, double thickness, const json& c) {
  json pts = json::array();
  for (const auto& p : points) pts.push_back(vec3(p.x(), p.y(), 0.02));
  return {{"type", type}, {"pose", pose(0, 0, 0)}, {"thickness", thickness}, {"scale_invariant", false},
          {"points", pts}, {"color", c}, {"colors", json::array()}, {"indices", json::array()}};
}

json robot_entity(const TrajectoryRow& r, std::uint64_t ns) {
  json e = entity("robot_" + std::to_string(r.robot), ns);
  const json c = r.robot == 0 ? color(0.6, 0.6, 0.6, 0.5) : r.robot == 1 ? color(0.9, 0.25, 0.2, 1) : color(0.25, 0.5, 0.95, 1);
  const double x = r.pose.x, y = r.pose.y, th = r.pose.theta;
  e["cubes"].push_back({{"pose", pose(x, y, 0.1, th)}, {"size", vec3(0.5, 0.5, 0.2)}, {"color", c}});
  e["arrows"].push_back({{"pose", pose(x, y, 0.22, th)}, {"shaft_length", 0.35}, {"shaft_diameter", 0.06},
                         {"head_length", 0.15}, {"head_diameter", 0.14}, {"color", color(1, 1, 1, 1)}});
  e["texts"].push_back({{"pose", pose(x, y, 0.6)}, {"billboard", true}, {"font_size", 14.0}, {"scale_invariant", true},
                        {"color", color(1, 1, 1, 1)}, {"text", r.robot == 0 ? "0 (reference)" : std::to_string(r.robot)}});
  return e;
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
    if (rows[i].robot != i || rows[i].t != rows[0].t) throw std::invalid_argument("run.mcap: rows are not one step's robots 0..n");
  }
  const std::uint64_t ns = log_time_ns(rows[0].t);
  if (first_) {
    json e = entity("reference", ns);
    e["lines"].push_back(line(0, reference_, 0.04, color(1.0, 0.75, 0.1, 0.9)));
    mcap_.write(reference_ch_, ns, json{{"deletions", json::array()}, {"entities", {e}}}.dump());
    first_ = false;
  }
  json entities = json::array();
  std::vector<core::Vec2> links;
  json desired = entity("desired", ns);
  for (int i = 0; i <= n_; ++i) {
    const TrajectoryRow& r = rows[i];
    entities.push_back(robot_entity(r, ns));
    if (i == 0) continue;
    const core::Vec2 pred(rows[i - 1].pose.x, rows[i - 1].pose.y);
    const core::Vec2 d = pred + offsets_[i];
    desired["spheres"].push_back({{"pose", pose(d.x(), d.y(), 0.1)}, {"size", vec3(0.2, 0.2, 0.2)},
                                  {"color", color(0.2, 0.9, 0.4, 0.8)}});
    links.push_back(pred);
    links.emplace_back(r.pose.x, r.pose.y);
  }
  entities.push_back(desired);
  json link_entity = entity("links", ns);
  link_entity["lines"].push_back(line(2, links, 0.03, color(0.85, 0.85, 0.85, 0.9)));
  entities.push_back(link_entity);
  mcap_.write(scene_, ns, json{{"deletions", json::array()}, {"entities", entities}}.dump());
  for (const TrajectoryRow& r : rows) {
    mcap_.write(tf_, ns, json{{"timestamp", stamp(ns)}, {"parent_frame_id", "world"},
                              {"child_frame_id", "robot_" + std::to_string(r.robot)},
                              {"translation", vec3(r.pose.x, r.pose.y, 0)}, {"rotation", yaw(r.pose.theta)}}
                             .dump());
  }
  for (int i = 1; i <= n_; ++i) {
    const TrajectoryRow& r = rows[i];
    mcap_.write(control_[i - 1], ns,
                json{{"t", r.t}, {"robot", i}, {"e", {{"x", r.e.x()}, {"y", r.e.y()}}}, {"e_norm", r.e.norm()},
                     {"E", {{"x", r.E.x()}, {"y", r.E.y()}}}, {"E_norm", r.E.norm()}, {"q", r.q}, {"V", r.V},
                     {"command", {{"x", r.v.x()}, {"y", r.v.y()}}}}
                    .dump());
  }
}

void RunMcapWriter::close() {
  std::map<std::string, std::string> meta{{"git_commit", git_commit()}, {"tool", std::string("cefc ") + tool_version()},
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

fs::path write_run_mcap(const fs::path& dir, const core::Scenario& sc, const json& summary) {
  const fs::path csv = dir / "trajectory.csv";
  StraightRuns path;
  for_each_trajectory_row(csv, [&path](const TrajectoryRow& r) {
    if (r.robot == 0) path.add({r.pose.x, r.pose.y});
  });
  const fs::path file = dir / "run.mcap";
  RunMcapWriter w(file, sc, path.points(), summary);
  std::vector<TrajectoryRow> step;
  for_each_trajectory_row(csv, [&](const TrajectoryRow& r) {
    if (r.robot == 0) step.clear();
    step.push_back(r);
    if (r.robot == sc.n()) w.step(step);
  });
  w.close();
  return file;
}

}  // namespace cefc::io
