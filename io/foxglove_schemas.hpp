// JSON Schemas (encoding "jsonschema") of the Foxglove message types run.mcap uses, for
// MCAP Schema records: foxglove.SceneUpdate and foxglove.FrameTransform with every
// nested type inline (Foxglove's published schemas have no $ref), built from one field
// table that follows Foxglove's message definitions (field names, types, enums; every
// field required). The messages cefc writes validate against Foxglove's own published
// schemas (@foxglove/schemas, checked by tests/io/read_mcap.mjs).
#pragma once

#include <string>

namespace cefc::io::foxglove {

/// The schema of "foxglove.SceneUpdate", "foxglove.FrameTransform" (or of any of their
/// nested types, "foxglove.Pose", ...) as JSON text. Throws std::invalid_argument for
/// another name.
std::string json_schema(const std::string& name);

}  // namespace cefc::io::foxglove
