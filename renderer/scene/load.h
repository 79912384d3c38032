// renderer/scene/load.h: one entry point that loads any scene the tools accept.
#pragma once

#include <string>

#include "renderer/scene/scene.h"

namespace relief {

/// Loads a scene by its file extension (case-insensitive): ".json" is a Relief scene file
/// (docs/scene-format.md); ".gltf"/".glb", ".obj" and ".ply" are mesh files rendered as they
/// are (append_asset), with default settings, a framing camera when they have no camera, and a
/// constant sky plus a sun when they have no lights. Anything else, and any problem in the file, is
/// an InputError naming the file.
Scene load_scene(const std::string& path);

/// load_scene of a scene file's text already in memory (the Python module's dicts): `path` names
/// it in messages, and relative paths in it resolve against its folder.
Scene load_scene_text(const std::string& text, const std::string& path);

/// Geometry preparation: every mesh whose material has a detail plugin that needs a tangent
/// frame (tangent-space normal maps) and has no tangents gets MikkTSpace tangents of that
/// plugin's uv set, computed in object space (load_scene calls it; glTF primitives with a
/// normalTexture already got theirs in the loader).
void prepare_tangents(Scene& scene);

/// Adds the lights used for a mesh file that brings none: a dim constant environment and a sun
/// from the front-left above, so that its shape and relief are visible and a white surface
/// stays below 1 (neutral exposure).
void add_default_lights(Scene& scene);
inline constexpr float kDefaultSkyRadiance = 0.3f;    ///< W/(m^2 sr)
inline constexpr float kDefaultSunIrradiance = 2.5f;  ///< W/m^2

}  // namespace relief
