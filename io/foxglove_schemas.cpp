// The field table of the message types in run.mcap and the JSON Schemas built from it.
// Contract in io/foxglove_schemas.hpp.
#include "io/foxglove_schemas.hpp"

#include <stdexcept>
#include <vector>

#include <nlohmann/json.hpp>

namespace cefc::io::foxglove {
namespace {

using json = nlohmann::ordered_json;

enum class Kind { kNumber, kInteger, kUnsignedInt, kBoolean, kString, kBytes, kObject, kArray, kEnum };

struct Field {
  const char* name;
  Kind kind;
  const char* type;  ///< kObject/kArray of objects: the type; kArray of primitives: nullptr
  Kind item = Kind::kNumber;  ///< kArray of primitives
};
struct Type {
  const char* name;
  std::vector<Field> fields;
};
struct Enum {
  const char* name;
  std::vector<const char*> values;  ///< value i is the constant i
};

const std::vector<Enum>& enums() {
  static const std::vector<Enum> e{{"foxglove.LineType", {"LINE_STRIP", "LINE_LOOP", "LINE_LIST"}},
                                   {"foxglove.SceneEntityDeletionType", {"MATCHING_ID", "ALL"}}};
  return e;
}

const std::vector<Type>& types() {
  using K = Kind;
  static const std::vector<Type> t{
      {"time", {{"sec", K::kUnsignedInt, nullptr}, {"nsec", K::kUnsignedInt, nullptr}}},
      {"duration", {{"sec", K::kInteger, nullptr}, {"nsec", K::kUnsignedInt, nullptr}}},
      {"foxglove.Vector3", {{"x", K::kNumber, nullptr}, {"y", K::kNumber, nullptr}, {"z", K::kNumber, nullptr}}},
      {"foxglove.Point3", {{"x", K::kNumber, nullptr}, {"y", K::kNumber, nullptr}, {"z", K::kNumber, nullptr}}},
      {"foxglove.Quaternion",
       {{"x", K::kNumber, nullptr}, {"y", K::kNumber, nullptr}, {"z", K::kNumber, nullptr}, {"w", K::kNumber, nullptr}}},
      {"foxglove.Color",
       {{"r", K::kNumber, nullptr}, {"g", K::kNumber, nullptr}, {"b", K::kNumber, nullptr}, {"a", K::kNumber, nullptr}}},
      {"foxglove.Pose", {{"position", K::kObject, "foxglove.Vector3"}, {"orientation", K::kObject, "foxglove.Quaternion"}}},
      {"foxglove.KeyValuePair", {{"key", K::kString, nullptr}, {"value", K::kString, nullptr}}},
      {"foxglove.ArrowPrimitive",
       {{"pose", K::kObject, "foxglove.Pose"}, {"shaft_length", K::kNumber, nullptr},
        {"shaft_diameter", K::kNumber, nullptr}, {"head_length", K::kNumber, nullptr},
        {"head_diameter", K::kNumber, nullptr}, {"color", K::kObject, "foxglove.Color"}}},
      {"foxglove.CubePrimitive",
       {{"pose", K::kObject, "foxglove.Pose"}, {"size", K::kObject, "foxglove.Vector3"},
        {"color", K::kObject, "foxglove.Color"}}},
      {"foxglove.SpherePrimitive",
       {{"pose", K::kObject, "foxglove.Pose"}, {"size", K::kObject, "foxglove.Vector3"},
        {"color", K::kObject, "foxglove.Color"}}},
      {"foxglove.CylinderPrimitive",
       {{"pose", K::kObject, "foxglove.Pose"}, {"size", K::kObject, "foxglove.Vector3"},
        {"bottom_scale", K::kNumber, nullptr}, {"top_scale", K::kNumber, nullptr},
        {"color", K::kObject, "foxglove.Color"}}},
      {"foxglove.LinePrimitive",
       {{"type", K::kEnum, "foxglove.LineType"}, {"pose", K::kObject, "foxglove.Pose"},
        {"thickness", K::kNumber, nullptr}, {"scale_invariant", K::kBoolean, nullptr},
        {"points", K::kArray, "foxglove.Point3"}, {"color", K::kObject, "foxglove.Color"},
        {"colors", K::kArray, "foxglove.Color"}, {"indices", K::kArray, nullptr, K::kUnsignedInt}}},
      {"foxglove.TriangleListPrimitive",
       {{"pose", K::kObject, "foxglove.Pose"}, {"points", K::kArray, "foxglove.Point3"},
        {"color", K::kObject, "foxglove.Color"}, {"colors", K::kArray, "foxglove.Color"},
        {"indices", K::kArray, nullptr, K::kUnsignedInt}}},
      {"foxglove.TextPrimitive",
       {{"pose", K::kObject, "foxglove.Pose"}, {"billboard", K::kBoolean, nullptr}, {"font_size", K::kNumber, nullptr},
        {"scale_invariant", K::kBoolean, nullptr}, {"color", K::kObject, "foxglove.Color"},
        {"text", K::kString, nullptr}}},
      {"foxglove.ModelPrimitive",
       {{"pose", K::kObject, "foxglove.Pose"}, {"scale", K::kObject, "foxglove.Vector3"},
        {"color", K::kObject, "foxglove.Color"}, {"override_color", K::kBoolean, nullptr},
        {"url", K::kString, nullptr}, {"media_type", K::kString, nullptr}, {"data", K::kBytes, nullptr}}},
      {"foxglove.SceneEntityDeletion",
       {{"timestamp", K::kObject, "time"}, {"type", K::kEnum, "foxglove.SceneEntityDeletionType"},
        {"id", K::kString, nullptr}}},
      {"foxglove.SceneEntity",
       {{"timestamp", K::kObject, "time"}, {"frame_id", K::kString, nullptr}, {"id", K::kString, nullptr},
        {"lifetime", K::kObject, "duration"}, {"frame_locked", K::kBoolean, nullptr},
        {"metadata", K::kArray, "foxglove.KeyValuePair"}, {"arrows", K::kArray, "foxglove.ArrowPrimitive"},
        {"cubes", K::kArray, "foxglove.CubePrimitive"}, {"spheres", K::kArray, "foxglove.SpherePrimitive"},
        {"cylinders", K::kArray, "foxglove.CylinderPrimitive"}, {"lines", K::kArray, "foxglove.LinePrimitive"},
        {"triangles", K::kArray, "foxglove.TriangleListPrimitive"}, {"texts", K::kArray, "foxglove.TextPrimitive"},
        {"models", K::kArray, "foxglove.ModelPrimitive"}}},
      {"foxglove.SceneUpdate",
       {{"deletions", K::kArray, "foxglove.SceneEntityDeletion"}, {"entities", K::kArray, "foxglove.SceneEntity"}}},
      {"foxglove.FrameTransform",
       {{"timestamp", K::kObject, "time"}, {"parent_frame_id", K::kString, nullptr},
        {"child_frame_id", K::kString, nullptr}, {"translation", K::kObject, "foxglove.Vector3"},
        {"rotation", K::kObject, "foxglove.Quaternion"}}},
  };
  return t;
}

json primitive(Kind k) {
  switch (k) {
    case Kind::kNumber: return {{"type", "number"}};
    case Kind::kInteger: return {{"type", "integer"}};
    case Kind::kUnsignedInt: return {{"type", "integer"}, {"minimum", 0}};
    case Kind::kBoolean: return {{"type", "boolean"}};
    case Kind::kString: return {{"type", "string"}};
    case Kind::kBytes: return {{"type", "string"}, {"contentEncoding", "base64"}};
    default: return {};
  }
}

json schema_of(const std::string& name);

json field_schema(const Field& f) {
  if (f.kind == Kind::kObject) return schema_of(f.type);
  if (f.kind == Kind::kArray) return {{"type", "array"}, {"items", f.type ? schema_of(f.type) : primitive(f.item)}};
  if (f.kind == Kind::kEnum) {
    for (const auto& e : enums()) {
      if (f.type != std::string(e.name)) continue;
      json one = json::array();
      for (std::size_t i = 0; i < e.values.size(); ++i) one.push_back({{"title", e.values[i]}, {"const", i}});
      return {{"title", e.name}, {"oneOf", one}};
    }
  }
  return primitive(f.kind);
}

json schema_of(const std::string& name) {
  for (const auto& t : types()) {
    if (name != t.name) continue;
    json props = json::object(), required = json::array();
    for (const auto& f : t.fields) {
      props[f.name] = field_schema(f);
      required.push_back(f.name);
    }
    return {{"title", t.name}, {"type", "object"}, {"properties", props}, {"required", required}};
  }
  throw std::invalid_argument("no JSON schema for \"" + name + "\"");
}

}  // namespace

std::string json_schema(const std::string& name) { return schema_of(name).dump(); }

}  // namespace cefc::io::foxglove
