// renderer/film/height_maps.h: image-space conversion between height maps and tangent-space
// normal maps, in Relief's height units (docs/height-maps.md).
//
// A height map h in [0, 1] of depth D over a texture spanning Lu x Lv world units is the relief
// z = D h. With texel pitch dx = Lu / W, dy = Lv / H the tangent-space
// normal is n = normalize(-D/dx dh/di, +D/dy dh/dj, 1) where dh/di, dh/dj are slopes per texel
// along the image's columns (+u) and rows (j down, +v); tangent-space y points up the image
// (glTF/OpenGL). This is tangent_normal_from_gradient() with dh/du = W dh/di, dh/dv = H dh/dj.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace relief {

/// Finite-difference slope estimators, each normalised so that a unit ramp gives slope 1.
enum class SlopeFilter {
    Central,  ///< (h[i+1] - h[i-1]) / 2
    Sobel,    ///< [-1 0 1; -2 0 2; -1 0 1] / 8
    Scharr,   ///< [-3 0 3; -10 0 10; -3 0 3] / 32
};
/// What lies beyond the image border: the periodic continuation or the edge texel.
enum class HeightWrap { Repeat, Clamp };
/// Tangent-space y of the normal map: up the image (glTF/OpenGL) or down it (DirectX).
enum class NormalY { Gl, Dx };

/// How a height slope per texel becomes a tangent-space slope: dz/dX = per_texel_u * dh/di.
struct HeightScale {
    double per_texel_u = 1.0;  ///< D / dx = D W / Lu
    double per_texel_v = 1.0;  ///< D / dy = D H / Lv
    /// World units: depth D over a texture of W x H texels spanning Lu x Lv.
    static HeightScale from_units(double depth, double extent_u, double extent_v, int width,
                                  int height);
    /// A unitless strength S, the slope that a height difference of 1 between the two
    /// neighbours gives (the seed article's heightToNormal): S = D / (2 pitch), per_texel = 2S.
    static HeightScale from_strength(double strength);
};

struct HeightToNormalParams {
    SlopeFilter filter = SlopeFilter::Central;
    HeightWrap wrap = HeightWrap::Repeat;
    NormalY y = NormalY::Gl;
    HeightScale scale;
    std::function<void(double)> progress;  ///< completed fraction; may be called concurrently
};

/// Unit tangent-space normals (3 floats per texel, row-major, row 0 at the image's top) of a
/// height map of `width` x `height` texels.
std::vector<float> height_to_normal(const float* heights, int width, int height,
                                    const HeightToNormalParams& params);

struct NormalToHeightParams {
    HeightWrap wrap = HeightWrap::Repeat;  ///< Repeat: periodic solve; Clamp: Neumann border
    NormalY y = NormalY::Gl;
    HeightScale scale;  ///< converts the normals' slopes into height units per texel
    std::function<void(double)> progress;
};

/// An integrated height field, shifted so that its lowest texel is 0, in the height units of
/// the scale (units of D for HeightScale::from_units).
struct HeightField {
    std::vector<float> heights;
    double range = 0.0;  ///< highest minus lowest texel
    /// RMS over the texels of |slope of the result - slope of the normals| (per texel, height
    /// units): how far the normal map is from being the gradient of any height field.
    double residual_rms = 0.0;
};

/// Integrates a tangent-space normal map (3 floats per texel, components in [-1, 1]) into the
/// least-squares height field: solves the Poisson equation laplacian(h) = div(g) with the
/// 5-point Laplacian and g = (-n.x / n.z, +n.y / n.z) per texel (gl), averaged onto the
/// half-texel edges. Repeat solves it with periodic boundaries by FFT (Frankot and Chellappa
/// 1988, "A method for enforcing integrability in shape from shading algorithms", with the
/// discrete Laplacian's eigenvalues); Clamp with Neumann boundaries by DCT-II (Simchony,
/// Chellappa and Shao 1990). Normals with n.z <= 0.01 are clamped to a slope of 100.
HeightField normal_to_height(const float* normals, int width, int height,
                             const NormalToHeightParams& params);

/// Parses "central"/"sobel"/"scharr", "repeat"/"clamp", "gl"/"dx"; InputError listing the
/// valid names otherwise.
SlopeFilter parse_slope_filter(const std::string& name);
HeightWrap parse_height_wrap(const std::string& name);
NormalY parse_normal_y(const std::string& name);

}  // namespace relief
