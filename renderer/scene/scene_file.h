// renderer/scene/scene_file.h: the Relief scene file (JSON), documented in
// docs/scene-format.md: cameras, lights, materials (plugin instances), objects (built-in
// shapes and glTF files with material overrides) and render settings.
#pragma once

#include <string>

#include "renderer/scene/scene.h"

namespace relief {

/// Reads and loads a scene file. Every problem in the file (unknown keys, wrong types,
/// out-of-range values, unknown plugins or references, missing files, errors inside referenced
/// glTF files) is collected and thrown as one InputError whose lines name the file and the
/// JSON path, e.g. "scene.json: lights[1].intensity: must be >= 0, got -3".
Scene load_scene_file(const std::string& path);

/// Loads a scene file from text already in memory; `path` names it in messages, and relative
/// paths inside it (textures, glTF files, environment maps) resolve against its folder.
Scene parse_scene_file(const std::string& text, const std::string& path);

}  // namespace relief
