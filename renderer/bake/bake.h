// renderer/bake/bake.h: baking a high-poly mesh into maps on a low-poly one (`relief bake`).
//
// Every texel of the LOW mesh's uv layout is sampled samples x samples times (stratified). At
// each sample the LOW surface gives a point P, the ray normal n (by default the vertex normals
// averaged over each welded position, so that hard edges do not split the projection) and the
// MikkTSpace frame Relief renders with. A ray
// starts at P + front n and travels along -n for front + back (a cage at constant offset); its
// first hit on HIGH gives:
//  - the tangent-space normal c with normalize(c.x t + c.y b + c.z n_o) = HIGH's normal, where
//    t, n_o are the unnormalised interpolated object-space tangent and normal and b = w (n_o x
//    t): exactly the frame normal_map inverts per hit (docs/normal-mapping.md), so that the
//    bake and the render share one basis;
//  - the object-space normal (HIGH's normal in LOW's object space);
//  - the signed distance d of the hit from P along n (outwards positive): the height, such that
//    displacement's P + (h - midlevel) D n puts the surface back where HIGH is.
// With a cage mesh (same topology as LOW) the ray starts at the cage's point of the same
// triangle and barycentrics and passes through P instead. Samples of a texel are averaged;
// texels no LOW triangle covers are filled by dilation.
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

#include "renderer/scene/scene.h"

namespace relief {

struct BakeOptions {
    int size = 2048;      ///< map width and height in texels
    int samples = 4;      ///< per texel axis (samples^2 rays per texel)
    int uv_set = 0;       ///< LOW's uv set the maps follow
    float front = -1.0f;  ///< search distance outwards (world units); < 0: 2 % of LOW's diagonal
    float back = -1.0f;   ///< search distance inwards; < 0: the same as front
    bool averaged_normals = true;  ///< ray normals welded and averaged over coincident vertices
    bool dx = false;               ///< tangent-space y down (DirectX) instead of up (glTF)
    int padding = 16;              ///< dilation across island borders, in texels
    /// A cage: a mesh of LOW's topology (same meshes, vertices, triangles) enclosing HIGH. Rays
    /// then start on the cage and travel through P, as far as `back` beyond it; null: the
    /// constant-offset cage along the ray normals.
    const Scene* cage = nullptr;
    /// Bake only texel rows [row_begin, row_end) (row_end -1: to the last), and leave the
    /// others uncovered: one band of `relief bake --tile I/N`. Each row is baked on its own,
    /// so bands hold exactly the rows of the whole bake.
    int row_begin = 0, row_end = -1;
    /// Dilate and normalise the maps (finish_bake) after tracing; off for a band, whose maps
    /// are finished once every band is in.
    bool finish = true;
};

/// The baked maps (row 0 at the image's top, as uv (0, 0) in glTF) and what the bake met.
struct BakeResult {
    int size = 0;
    std::vector<float> normal_tangent;  ///< 3 per texel, unit vectors (components in [-1, 1])
    std::vector<float> normal_object;   ///< 3 per texel, unit vectors
    std::vector<float> distance;        ///< 1 per texel: signed world distance along n
    std::vector<float> coverage;        ///< 1 per texel: fraction of samples on LOW
    std::vector<float> hit;             ///< 1 per texel: fraction of its LOW samples that hit
    float front = 0.0f, back = 0.0f;    ///< the search distances used
    float distance_min = 0.0f, distance_max = 0.0f;  ///< over the samples that hit
    size_t texels_covered = 0, rays = 0, misses = 0;
    size_t samples_on_low = 0, overlaps = 0;  ///< samples one LOW triangle claims; more than one
    double overlap_fraction = 0.0;            ///< samples that more than one LOW triangle claims
    double seconds = 0.0;                     ///< tracing and filling, without building HIGH's BVH
    double build_seconds = 0.0;               ///< building HIGH's BVH
};

/// Bakes `high` (every mesh of the scene) onto `low` (every mesh with the uv set). Throws
/// InputError naming `low_name` when LOW has no such uv set, no normals or no area, or when
/// the cage's topology is not LOW's.
/// `progress` (optional) receives the completed fraction.
BakeResult bake_maps(const Scene& high, const Scene& low, const BakeOptions& options,
                     const std::string& low_name,
                     const std::function<void(double)>& progress = nullptr);

/// Sets result.size and its maps to `size` x `size` texels of zeros (nothing covered yet).
void allocate_maps(BakeResult& result, int size);

/// The step after tracing: fills the texels no sample hit from their neighbours (dilation
/// across island borders, `options.padding` texels), normalises the normals, and sets the
/// counts and fractions that follow from the traced values (texels_covered, overlap_fraction).
void finish_bake(BakeResult& result, const BakeOptions& options);

/// The displacement `scale` D and `midlevel` that turn the baked distances into heights in
/// [0, 1] (h = d / D + midlevel), with D the range of the distances (at least 1e-6).
void height_scale(const BakeResult& result, float& scale, float& midlevel);

}  // namespace relief
