// renderer/scene/tangent_report.h: what a glTF file's tangent frames are made of, per mesh
// primitive (supplied or generated, uv islands, degenerate triangles, agreement with Relief's
// MikkTSpace), the per-corner tangents Relief uses, and a copy of the file with MikkTSpace
// tangents added. The engine of `relief tangents` (docs/tangents-and-lint.md).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "renderer/scene/gltf_loader.h"

namespace relief {

/// Where a primitive's tangent frame comes from (glTF 2.0 3.7.2.1).
enum class TangentSource {
    Supplied,   ///< TANGENT present with NORMAL
    Generated,  ///< TANGENT missing (or ignored: no NORMAL) and the material has a normalTexture
    Missing,    ///< would be generated, but the primitive lacks the normalTexture's uv set
    None,       ///< no normal map and no usable TANGENT: no tangent frame is needed
};
const char* tangent_source_name(TangentSource source);

/// The tangent report of one primitive.
struct PrimitiveTangentReport {
    size_t mesh = 0, primitive = 0;
    std::string path;       ///< "meshes[0].primitives[1]"
    bool triangles = true;  ///< false: points or lines, nothing else is filled
    int material = -1;
    bool normal_texture = false;
    bool has_normals = false;
    bool has_tangent_attribute = false;
    bool tangents_ignored = false;  ///< TANGENT present but NORMAL missing: the spec ignores it
    TangentSource source = TangentSource::None;
    int uv_set = 0;  ///< normalTexture.texCoord, else 0
    bool has_uv_set = false;
    size_t triangle_count = 0;
    size_t degenerate_position_triangles = 0;  ///< zero area: the loader drops them
    size_t degenerate_uv_triangles = 0;        ///< zero uv area (relative, as for positions)
    size_t uv_islands = 0;                     ///< components over uv-welded shared edges
    size_t mirrored_uv_islands = 0;            ///< islands of negative area in (u, 1 - v): w = -1
    size_t mixed_w_triangles = 0;              ///< corners disagree on w (tangents in effect)
    // Supplied tangents only:
    double max_normal_dot_tangent = 0.0;  ///< max |N . T/|T|| over vertices
    size_t non_unit_tangents = 0;         ///< | |T| - 1 | > kUnitTolerance
    bool compared = false;                ///< the comparison with MikkTSpace below was made
    double max_angle_to_mikktspace_degrees = 0.0;  ///< over corners, xyz directions
    size_t sign_disagreements = 0;                 ///< corners whose w differs from MikkTSpace's
};

/// Tolerance on the length of a supplied tangent before it counts as non-unit.
inline constexpr double kUnitTolerance = 1e-3;

/// Reports every primitive of a validated document.
std::vector<PrimitiveTangentReport> tangent_report(const GltfDocument& doc);

/// The report as JSON: {"model": file, "primitives": [{...}, ...]}.
nlohmann::json tangent_report_json(const std::string& model,
                                   const std::vector<PrimitiveTangentReport>& report);

/// The tangent Relief uses at each triangle corner, for primitives with a tangent frame:
/// {"model":..., "primitives":[{"mesh", "primitive", "source", "uv_set", "dropped_triangles",
/// "corners": [[x,y,z,w], ...]}]} with 3 corners per kept triangle in index order.
nlohmann::json tangent_dump_json(const GltfDocument& doc);

/// What write_with_tangents did.
struct TangentWriteResult {
    std::vector<std::string> added;    ///< paths of primitives that got TANGENT
    std::vector<std::string> skipped;  ///< "path: reason" for primitives without TANGENT left so
};

/// Writes `doc` to `out` (.gltf: buffers embedded as data: URIs; .glb: one BIN chunk) with
/// MikkTSpace TANGENT added to every triangle primitive that lacks one and has NORMAL and the
/// uv set (normalTexture.texCoord, else 0). Such a primitive's vertices are split as
/// weld_tangents says and its zero-area triangles dropped (as the loader does), so all its
/// attribute and morph-target accessors and its indices are new. Images inside `out`'s folder
/// keep a relative uri; others are embedded as data: URIs. Written to a temporary file and renamed.
/// Throws InputError when `out` is the input file.
TangentWriteResult write_with_tangents(const GltfDocument& doc, const std::string& out);

}  // namespace relief
