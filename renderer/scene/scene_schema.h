// renderer/scene/scene_schema.h: a JSON Schema (draft 2020-12) of the scene format
// (docs/scene-format.md), its plugin objects generated from the registry's schemas, so that an
// editor completes and checks scene files ("$schema" in a scene file names it; `relief schema`
// prints it).
#pragma once

#include <nlohmann/json.hpp>

namespace relief {

/// The schema, for the plugins registered now (built in and loaded).
nlohmann::json scene_json_schema();

}  // namespace relief
