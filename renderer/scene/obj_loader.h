// renderer/scene/obj_loader.h: Wavefront OBJ import (with its MTL materials) into a Scene.
#pragma once

#include <string>

#include "renderer/scene/mesh_import.h"

namespace relief {

/// Appends an OBJ file through `transform`: one mesh per object (`o`/`g`) and material, corners
/// welded where position, uv and normal agree, polygons fanned into triangles, v flipped to
/// glTF's convention. MTL materials become gltf_pbr (Kd/map_Kd base colour, d alpha, Pr or Ns
/// roughness, Pm metallic, Ke/map_Ke emission, Ni ior) with a normal_map (`norm`, or a
/// `map_Bump` whose texels are normals) or a bump_map (`map_Bump`/`bump` of heights);
/// docs/mesh-files.md has the whole mapping. Throws InputError naming the file and the line or
/// the object.
AssetImport append_obj(const std::string& path, const mat4& transform, Scene& scene);

/// What a `map_Bump` image holds: tangent-space normals (three or more channels whose texels,
/// as 2 c - 1, are unit vectors pointing out of the surface) or heights (anything else).
/// Blender's exporter writes normal maps as map_Bump; other tools write height maps there.
bool image_holds_normals(const std::string& file);

}  // namespace relief
