// renderer/scene/tangents.h: geometry preparation for tangent frames (glTF 2.0 3.7.2.1): a
// primitive that is normal-mapped but has no TANGENT gets MikkTSpace tangents from its
// positions, normals and the uv set of the normal texture; one without NORMAL first gets flat
// normals (its corners are unwelded, one face normal each).
#pragma once

#include <span>
#include <vector>

#include "renderer/scene/mikktspace.h"

namespace relief {

/// Replaces v by v[vertex_of_new[k]] for every new vertex k.
template <class T>
void remap_vertices(std::vector<T>& v, std::span<const uint32_t> vertex_of_new) {
    if (v.empty()) return;
    std::vector<T> out;
    out.reserve(vertex_of_new.size());
    for (uint32_t i : vertex_of_new) out.push_back(v[i]);
    v = std::move(out);
}

/// Gives every corner its own vertex and the vertex the triangle's face normal (object space,
/// from `object_positions`), so that flat shading and MikkTSpace agree.
template <class M>
void unweld_with_flat_normals(M& m, std::vector<vec3>& object_positions) {
    std::vector<uint32_t> corner_vertex(m.indices.begin(), m.indices.end());
    std::vector<vec3> normals(m.indices.size());
    for (size_t c = 0; c < m.indices.size(); c += 3) {
        const vec3& a = object_positions[m.indices[c]];
        const vec3 n = glm::cross(object_positions[m.indices[c + 1]] - a,
                                  object_positions[m.indices[c + 2]] - a);
        const float len = glm::length(n);
        normals[c] = normals[c + 1] = normals[c + 2] = len > 0.0f ? n / len : vec3(0, 0, 1);
    }
    remap_vertices(m.positions, corner_vertex);
    remap_vertices(object_positions, corner_vertex);
    for (auto& set : m.uvs) remap_vertices(set, corner_vertex);
    m.normals = std::move(normals);
    for (size_t c = 0; c < m.indices.size(); ++c) m.indices[c] = uint32_t(c);
}

/// Generates MikkTSpace tangents for mesh `m` (fields positions, normals, tangents, uvs,
/// indices) from object-space positions and uv set `uv_set`, and splits vertices where corners
/// of one vertex got different tangents. `orientation` is -1 when m.indices were re-wound
/// (a mirroring instance): MikkTSpace's sign follows the winding, so it is flipped back.
/// Returns false (nothing changed) when the uv set is missing.
template <class M>
bool add_mikktspace_tangents(M& m, std::vector<vec3> object_positions, int uv_set,
                             float orientation = 1.0f) {
    if (uv_set < 0 || size_t(uv_set) >= m.uvs.size() || m.uvs[size_t(uv_set)].empty()) return false;
    if (m.normals.empty()) unweld_with_flat_normals(m, object_positions);
    const TangentInput input{object_positions, m.normals, m.uvs[size_t(uv_set)], m.indices};
    const std::vector<CornerTangent> corners = mikktspace_tangents(input);
    TangentWelding welded = weld_tangents(m.indices, corners, m.positions.size());
    remap_vertices(m.positions, welded.vertex_of_new);
    remap_vertices(m.normals, welded.vertex_of_new);
    for (auto& set : m.uvs) remap_vertices(set, welded.vertex_of_new);
    for (vec4& t : welded.tangents) t.w *= orientation;
    m.tangents = std::move(welded.tangents);
    m.indices = std::move(welded.indices);
    return true;
}

}  // namespace relief
