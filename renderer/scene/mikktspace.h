// renderer/scene/mikktspace.h: vertex tangents by the MikkTSpace algorithm (Mikkelsen,
// "Simulation of Wrinkled Surfaces Revisited", 2008), implemented from the published
// description, in glTF's sign convention.
#pragma once

#include <span>
#include <vector>

#include "renderer/math/math.h"

namespace relief {

/// A triangle mesh as MikkTSpace reads it: indexed per-vertex attributes. Normals are unit
/// (glTF NORMAL); uvs are in glTF's convention (origin at the top-left of the image, v down).
struct TangentInput {
    std::span<const vec3> positions;
    std::span<const vec3> normals;
    std::span<const vec2> uvs;
    std::span<const uint32_t> indices;  ///< 3 per triangle
};

/// The tangent space MikkTSpace assigns to one triangle corner.
struct CornerTangent {
    vec3 tangent{1, 0, 0};    ///< unit, in the tangent plane of the vertex normal
    float sign = 1.0f;        ///< glTF TANGENT.w: bitangent = sign * cross(normal, tangent)
    vec3 bitangent{0, 1, 0};  ///< MikkTSpace's "real" bitangent (unit, not forced orthogonal),
                              ///< in glTF's convention: roughly sign * cross(normal, tangent)
    float mag_s = 0.0f;       ///< |dP/ds|: world length per unit of u
    float mag_t = 0.0f;       ///< |dP/dt|: world length per unit of v
};

/// One tangent space per triangle corner (3 per triangle, in index order), unindexed as the
/// algorithm defines it. `angular_threshold_degrees` 180 is MikkTSpace's default (no split).
/// Corners the algorithm leaves undefined (no triangle with a uv area at the vertex, derivatives
/// that cancel) get a unit tangent orthogonal to the normal; nothing is ever NaN. Throws
/// std::invalid_argument when the attribute counts differ or an index is out of range.
std::vector<CornerTangent> mikktspace_tangents(const TangentInput& mesh,
                                               float angular_threshold_degrees = 180.0f);

/// Re-indexes a mesh after tangent generation: corners that share a vertex index and got the
/// same tangent (bit-equal xyz and sign) keep sharing one vertex; other corners get a copy of
/// the vertex. `vertex_of_new[k]` is the original vertex of new vertex k, `tangents[k]` its
/// tangent, and `indices` the new index list (same triangles, same corner order).
struct TangentWelding {
    std::vector<uint32_t> vertex_of_new;
    std::vector<vec4> tangents;
    std::vector<uint32_t> indices;
};
TangentWelding weld_tangents(std::span<const uint32_t> indices,
                             std::span<const CornerTangent> corners, size_t vertex_count);

}  // namespace relief
