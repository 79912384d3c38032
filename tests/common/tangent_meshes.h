// tests/common/tangent_meshes.h: meshes for the MikkTSpace tests (tests/unit/mikktspace_test.cpp,
// tests/oracle/mikktspace_oracle_test.cpp): the triangle primitives of a glTF file read as
// they are stored (object space), procedural meshes that exercise every rule of the algorithm,
// and re-indexings of a mesh that must not change its tangents.
#pragma once

#include <string>
#include <vector>

#include "renderer/scene/mikktspace.h"

namespace relief::test {

/// An indexed triangle mesh with the attributes MikkTSpace reads.
struct TangentMesh {
    std::string name;
    std::vector<vec3> positions;
    std::vector<vec3> normals;   ///< unit
    std::vector<vec2> uvs;       ///< glTF convention (v down)
    std::vector<vec4> tangents;  ///< the file's TANGENT accessor, empty when it has none
    std::vector<uint32_t> indices;

    TangentInput input() const { return {positions, normals, uvs, indices}; }
    size_t triangle_count() const { return indices.size() / 3; }
};

/// Every triangle-list primitive of a .gltf file that has POSITION, NORMAL and TEXCOORD_0,
/// named "file mesh[i].primitives[j]", in object space (node transforms are not applied),
/// normals normalised (MikkTSpace expects unit normals). Throws std::runtime_error on a file
/// tinygltf cannot read or an attribute layout this reader does not handle.
std::vector<TangentMesh> read_gltf_meshes(const std::string& path);

/// The same triangles with one vertex per corner (what MikkTSpace's own interface takes).
TangentMesh unindexed(const TangentMesh& mesh);

/// The same triangles with a scrambled vertex order and some vertices duplicated (corners that
/// shared a vertex may now use different copies), from a deterministic seed.
TangentMesh scrambled(const TangentMesh& mesh, uint32_t seed);

/// A bumpy nx x ny grid over [0,1]^2 (z = a smooth height field) with four uv islands: as
/// laid out, mirrored in u, mirrored in v, and both. The islands meet at x = 0.5 and y = 0.5
/// with equal uvs, so the vertices there weld across handedness changes.
TangentMesh make_mirrored_grid(int nx, int ny);

/// A grid whose cells are uv islands of their own (unwelded borders), each rotated by a
/// different angle, some mirrored.
TangentMesh make_rotated_islands(int cells);

/// A bumpy grid where whole strips and some single triangles have zero uv area (repeated or
/// collinear uvs): "group with any" triangles.
TangentMesh make_zero_uv_area_grid(int n);

/// A bumpy grid with degenerate triangles added (two or three equal positions, some with uvs
/// of their own), interleaved with the good ones.
TangentMesh make_degenerate_position_grid(int n);

/// A UV sphere with a seam (duplicated vertices at u = 0 and 1) and a single vertex at each
/// pole (one uv) shared by a fan of triangles.
TangentMesh make_seam_sphere(int segments, int rings);

/// Three fins sharing one edge (a non-manifold "butterfly" edge) plus a mirrored fin.
TangentMesh make_fins();

/// About `triangles` triangles of a bumpy welded grid with u mirrored at x = 0.5, for timing
/// and scale. With an odd cell count the column of cells across the fold has zero uv area
/// ("group with any" triangles between the two handedness groups).
TangentMesh make_large_grid(int triangles);

/// The angle in degrees between two non-zero vectors (robust near 0 and 180).
double angle_degrees(const vec3& a, const vec3& b);

}  // namespace relief::test
