// renderer/shading/height_source.h: the height field of a material, shared by every technique
// that turns height into shading or geometry (bump_map, parallax, displacement), so that all
// of them see the same surface (docs/height-maps.md: h in [0, 1], depth `scale` D in world units,
// `midlevel` m, surface at P + (h - m) D N).
//
// A height is an image (any format OpenImageIO reads; one channel or luminance) reconstructed
// with a uniform cubic B-spline, so that its derivatives are continuous (no per-texel stair
// steps in bump shading), or a procedural pattern with exact values and derivatives.
#pragma once

#include <memory>
#include <vector>

#include "renderer/shading/height_pattern.h"
#include "renderer/shading/params.h"

namespace relief {

/// A single-channel image with wrap modes, sampled bilinearly or by a cubic B-spline.
class HeightImage {
  public:
    HeightImage() = default;
    HeightImage(int width, int height, std::vector<float> texels, Wrap wrap_s, Wrap wrap_t);
    int width() const { return m_width; }
    int height() const { return m_height; }
    float texel(int x, int y) const;
    /// Cubic B-spline through the texels: C2 height, C1 derivatives (per uv unit).
    HeightSample bspline(vec2 uv) const;
    /// bspline(uv).h alone, bit-identical to it and cheaper (ray marching).
    float bspline_value(vec2 uv) const;
    /// Bilinear interpolation (derivatives are piecewise constant: the stair steps).
    HeightSample bilinear(vec2 uv) const;
    /// Bounds on bspline_value(uv): the least and the greatest of the 4 x 4 texels it weighs
    /// (its weights are positive and sum to one), widened by a rounding margin. One load
    /// each: a march skips the lookups of samples that lie above `hi` (empty-space skipping).
    void bounds(vec2 uv, float& lo, float& hi) const;

  private:
    int wrap(int i, int n, Wrap mode) const;
    /// The 4 x 4 texels under uv (wrapped column indices, row offsets) and the fractions.
    void footprint(vec2 uv, size_t columns[4], size_t rows[4], float& tx, float& ty) const;
    int m_width = 0, m_height = 0;
    std::vector<float> m_texels;
    /// Per texel (x, y): the least and greatest texel of the window x-1..x+2, y-1..y+2 that
    /// bspline_value reads when floor(uv * size - 0.5) = (x, y), widened by a rounding margin.
    std::vector<float> m_window_min, m_window_max;
    Wrap m_wrap_s = Wrap::Repeat, m_wrap_t = Wrap::Repeat;
};

/// The unit normal of the relief surface P + (h - m) D n over the tangent plane spanned by dP/du
/// and dP/dv around the unit normal n (dn/du ignored): cross(dP/du + D h_u n, dP/dv + D h_v n), on
/// n's side (mirrored uvs flip the cross product), or n when that is degenerate. The one formula
/// of parallax, displacement and their tessellations, so that the modes shade alike.
inline vec3 relief_normal(const vec3& dpdu, const vec3& dpdv, const vec3& n, float depth,
                          const HeightSample& s) {
    vec3 r = glm::cross(dpdu + n * (depth * s.dh_du), dpdv + n * (depth * s.dh_dv));
    if (glm::dot(glm::cross(dpdu, dpdv), n) < 0.0f) r = -r;
    const float len = glm::length(r);
    return len > 0.0f && std::isfinite(len) ? r / len : n;
}

/// A procedural height defined outside Relief's own patterns (a plugin's, docs/extending.md):
/// h in [0, 1] (the relief shell's bounds) and its exact derivatives per uv unit. Must be safe to
/// call from many threads at once.
class HeightFunction {
  public:
    virtual ~HeightFunction() = default;
    virtual HeightSample eval(vec2 uv) const = 0;
};

class HeightSource {
  public:
    /// Declares the height parameters (`height`, `height_channel`, `pattern`,
    /// `pattern_repeat`, `scale`, `midlevel`) on a plugin's schema.
    static void declare(PluginInfo& info);
    /// Reads them; image heights are loaded into memory once. Throws ParamError.
    explicit HeightSource(const Params& params);
    /// A plugin's procedural height of depth `scale` around `midlevel`, read at uv set `uv_set`.
    HeightSource(std::shared_ptr<const HeightFunction> function, float scale, float midlevel,
                 int uv_set = 0);

    /// h in [0, 1] and its exact (procedural) or B-spline (image) derivatives per uv unit.
    HeightSample eval(vec2 uv) const;
    /// eval(uv).h alone, bit-identical and cheaper (ray marching).
    float height(vec2 uv) const;
    /// The same by central differences of half-width (du, dv) in uv (footprint-sized steps).
    HeightSample eval_differences(vec2 uv, float du, float dv) const;
    /// h at uv with images interpolated bilinearly (what a renderer's "Linear" lookup gives);
    /// eval(uv).h for procedural heights.
    float height_bilinear(vec2 uv) const;
    /// Bounds on height(uv) that cost one load each (HeightImage::bounds); [0, 1] for the
    /// procedural heights, the constant for a constant.
    void height_bounds(vec2 uv, float& lo, float& hi) const;

    int uv_set() const { return m_uv_set; }
    float scale() const { return m_scale; }
    float midlevel() const { return m_midlevel; }
    bool is_image() const { return m_kind == Kind::Image; }
    /// True when h is the same everywhere (no relief at all).
    bool is_constant() const { return m_kind == Kind::Constant || m_scale == 0.0f; }
    /// Size of one texel in uv (images), 0 otherwise.
    vec2 texel_size() const;

  private:
    /// eval() without counting it.
    HeightSample evaluate(vec2 uv) const;
    enum class Kind { Constant, Image, Bricks, Cobbles, Sine, Bumps, Dimples, Function };
    Kind m_kind = Kind::Constant;
    float m_constant = 0.0f;
    HeightImage m_image;
    BrickPattern m_bricks;
    CobblePattern m_cobbles;
    DimplePattern m_dimples;
    std::shared_ptr<const HeightFunction> m_function;
    UvTransform m_uv;  ///< an image height's texture transform (applied before the lookup)
    vec2 m_repeat{1.0f};
    int m_uv_set = 0;
    float m_scale = 0.0f;
    float m_midlevel = 0.5f;
};

// The bounds are read at every march sample: inline.
inline void HeightImage::bounds(vec2 uv, float& lo, float& hi) const {
    const float x = uv.x * float(m_width) - 0.5f, y = uv.y * float(m_height) - 0.5f;
    const int ix = int(std::floor(x)), iy = int(std::floor(y));
    const bool in_x = ix >= 0 && ix < m_width, in_y = iy >= 0 && iy < m_height;
    // Outside the image a repeated or clamped window is the window at the wrapped index; a
    // mirrored one runs backwards there, and is not bounded here.
    if ((!in_x && m_wrap_s == Wrap::Mirror) || (!in_y && m_wrap_t == Wrap::Mirror)) {
        lo = -kInfinity;
        hi = kInfinity;
        return;
    }
    const int cx = in_x ? ix : wrap(ix, m_width, m_wrap_s);
    const int cy = in_y ? iy : wrap(iy, m_height, m_wrap_t);
    const size_t at = size_t(cy) * size_t(m_width) + size_t(cx);
    lo = m_window_min[at];
    hi = m_window_max[at];
}

inline void HeightSource::height_bounds(vec2 uv, float& lo, float& hi) const {
    switch (m_kind) {
        case Kind::Constant:
            lo = hi = m_constant;
            return;
        case Kind::Image:
            m_image.bounds(m_uv.apply(uv), lo, hi);
            return;
        default:  // the patterns' (and functions') h lies in [0, 1] (with a rounding margin)
            lo = -1e-5f;
            hi = 1.0f + 1e-5f;
            return;
    }
}

}  // namespace relief
