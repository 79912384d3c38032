// renderer/scene/displace.h: true displacement as geometry processing, before the BVH is built.
#pragma once

#include <string>
#include <vector>

#include "renderer/scene/scene.h"

namespace relief {

/// Welds vertices whose positions agree within 1e-6 of the mesh's bounding-box diagonal: the id
/// per vertex is the index of the first vertex of its group, in input order.
std::vector<uint32_t> weld_positions(const Mesh& mesh);

/// What displacement built, for the render summary and the EXR header.
struct DisplacementStats {
    size_t meshes = 0;           ///< meshes replaced by their displaced tessellation
    size_t base_triangles = 0;   ///< of those meshes
    size_t micro_triangles = 0;  ///< of the displaced meshes (degenerate stitching ones included)
    size_t micro_vertices = 0;
    size_t bytes = 0;   ///< Relief's own arrays of the displaced meshes
    int min_level = 0;  ///< micro-edges along a base edge, smallest and largest
    int max_level = 0;
    double seconds = 0.0;  ///< tessellation and displacement (the BVH build is separate)
    float max_micro_edge_pixels = 0.0f;  ///< the longest micro-edge on screen (render camera)
    float max_micro_edge_texels = 0.0f;  ///< the longest visible one in height texels (0: none)
    /// Visible base edges whose micro-edges are over 1 height texel (image heights) or over
    /// 1 px (procedural heights): the convergence rule of docs/displacement.md.
    size_t unconverged_edges = 0;
    std::string method;  ///< "tessellate", "embree_grid", or several, comma-separated
    /// One line for humans ("" when nothing was displaced).
    std::string summary() const;
    /// "converged (...)" or "NOT converged on N base edges: ..." with what to change.
    std::string convergence() const;
};

/// Replaces every mesh whose material has a displacement technique (DetailPlugin::displacement)
/// by its displaced tessellation, then removes the technique from the stack (the geometry now
/// carries the relief and its shading normals). `camera` and the image size drive adaptive
/// levels; throws InputError when a mesh cannot be displaced (no uvs) or the result would be
/// absurdly large. texel_density 0 (renders): adaptive levels never dice finer than one
/// micro-edge per height texel. d > 0 (comparison references): at least d micro-edges per height
/// texel on every visible base edge, however small its texels are on screen.
DisplacementStats displace_scene(Scene& scene, const Camera& camera, int image_width,
                                 int image_height, float texel_density = 0.0f);

}  // namespace relief
