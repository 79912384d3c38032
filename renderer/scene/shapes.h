// renderer/scene/shapes.h: built-in shapes (plane, cube, UV sphere, cylinder) as meshes with
// unit normals, glTF-convention UVs (v down the image) and analytic tangents, plus the
// transform that places any mesh in the world.
//
// Tangent convention (glTF 2.0, section 3.7.2.1): tangent.xyz is the unit direction of dP/du
// and tangent.w is the handedness such that w * cross(n, tangent.xyz) points along -dP/dv,
// i.e. towards the top of the image, which is +Y of a tangent-space normal map.
#pragma once

#include "renderer/math/math.h"
#include "renderer/scene/scene.h"

namespace relief {

/// Largest accepted `resolution` of a built-in shape.
inline constexpr int kMaxShapeResolution = 1024;

/// A size x size square in the XZ plane, centred at the origin, facing +Y, split into
/// resolution x resolution quads. u runs along +X and v along +Z (the image's top edge lies
/// at -Z), so seen from above the image appears unmirrored with its top away from +Z.
Mesh make_plane(float size, int resolution);

/// An axis-aligned cube of edge `size` centred at the origin; each face is a
/// resolution x resolution grid with its own [0,1]^2 UVs, upright (top towards +Y) on the
/// four side faces and unmirrored seen from outside.
Mesh make_cube(float size, int resolution);

/// A sphere of `radius` at the origin with `resolution` segments around the Y axis and
/// max(2, resolution / 2) rings from pole to pole. u goes once around (the seam faces -Z, u
/// increases eastwards seen from outside), v runs from the north pole (+Y, v = 0) to the south.
Mesh make_uv_sphere(float radius, int resolution);

/// A closed cylinder of `radius` along Y from -height/2 to +height/2 with `resolution`
/// segments around; the side is split along its height and the caps into rings so that quads
/// are roughly square. The side maps u around (seam at -Z) and v from top to bottom; each cap
/// maps the disc onto [0,1]^2, unmirrored seen from outside.
Mesh make_cylinder(float radius, float height, int resolution);

/// Transforms a mesh: positions by `transform`; normals and tangents stay in object space and
/// the mesh's object_to_world / normal_to_world / handedness compose with the transform. A
/// negative determinant (mirror) swaps the winding of every triangle, so the front side
/// survives. Throws InputError when the transform is singular or not finite.
void transform_mesh(Mesh& mesh, const mat4& transform);

}  // namespace relief
