// renderer/scene/ply_loader.h: PLY (Stanford polygon file) import into a Scene.
#pragma once

#include <string>
#include <string_view>

#include "renderer/scene/mesh_import.h"

namespace relief {

/// Parses a PLY file's bytes (ascii, binary_little_endian or binary_big_endian 1.0): the
/// `vertex` element's x, y, z, optional nx, ny, nz, uv (u/v, s/t, texture_u/texture_v or
/// texture_s/texture_t; v flipped to glTF's convention) and red, green, blue[, alpha] (integer
/// colours are sRGB-encoded and decoded to linear, float ones are linear), and the `face`
/// element's vertex_indices (or vertex_index) polygons, fanned into triangles. Other elements
/// and properties are skipped. Throws InputError naming `file` and the line (ascii) or the
/// element and item (binary).
ObjectMesh parse_ply(std::string_view bytes, const std::string& file);

/// Appends a PLY file through `transform` as one mesh with a plain grey material (gltf_pbr:
/// base 0.8, metallic 0, roughness 0.5, as Blender's default). Throws InputError naming the
/// file and the place in it.
AssetImport append_ply(const std::string& path, const mat4& transform, Scene& scene);

}  // namespace relief
