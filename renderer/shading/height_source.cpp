// renderer/shading/height_source.cpp
#include "renderer/shading/height_source.h"

#include "renderer/util/lookups.h"

namespace relief {

namespace {

/// Uniform cubic B-spline weights for fractional position t in [0, 1), and their derivatives.
void bspline_weights(float t, float w[4], float dw[4]) {
    const float s = 1.0f - t, t2 = t * t, t3 = t2 * t;
    w[0] = s * s * s / 6.0f;
    w[1] = (3.0f * t3 - 6.0f * t2 + 4.0f) / 6.0f;
    w[2] = (-3.0f * t3 + 3.0f * t2 + 3.0f * t + 1.0f) / 6.0f;
    w[3] = t3 / 6.0f;
    dw[0] = -0.5f * s * s;
    dw[1] = 1.5f * t2 - 2.0f * t;
    dw[2] = -1.5f * t2 + t + 0.5f;
    dw[3] = 0.5f * t2;
}

}  // namespace

HeightImage::HeightImage(int width, int height, std::vector<float> texels, Wrap wrap_s, Wrap wrap_t)
    : m_width(width),
      m_height(height),
      m_texels(std::move(texels)),
      m_wrap_s(wrap_s),
      m_wrap_t(wrap_t) {
    // The 4 x 4 windows' extremes, as a row pass then a column pass over wrapped indices.
    const size_t count = size_t(m_width) * size_t(m_height);
    if (m_texels.size() != count) return;
    std::vector<float> row_min(count), row_max(count);
    for (int y = 0; y < m_height; ++y)
        for (int x = 0; x < m_width; ++x) {
            float lo = kInfinity, hi = -kInfinity;
            for (int k = -1; k <= 2; ++k) {
                const float t = texel(x + k, y);
                lo = std::min(lo, t);
                hi = std::max(hi, t);
            }
            row_min[size_t(y) * size_t(m_width) + size_t(x)] = lo;
            row_max[size_t(y) * size_t(m_width) + size_t(x)] = hi;
        }
    m_window_min.resize(count);
    m_window_max.resize(count);
    for (int y = 0; y < m_height; ++y) {
        // The window's four rows, wrapped once per row rather than once per texel.
        size_t rows[4];
        for (int k = -1; k <= 2; ++k)
            rows[k + 1] = size_t(wrap(y + k, m_height, m_wrap_t)) * size_t(m_width);
        for (int x = 0; x < m_width; ++x) {
            float lo = kInfinity, hi = -kInfinity;
            for (const size_t row : rows) {
                lo = std::min(lo, row_min[row + size_t(x)]);
                hi = std::max(hi, row_max[row + size_t(x)]);
            }
            // bspline_value rounds a convex combination of differences from one texel:
            // within a few ulps of the window's range, far inside this margin.
            const float margin = 1e-5f * (std::abs(lo) + std::abs(hi) + 1.0f);
            m_window_min[size_t(y) * size_t(m_width) + size_t(x)] = lo - margin;
            m_window_max[size_t(y) * size_t(m_width) + size_t(x)] = hi + margin;
        }
    }
}

int HeightImage::wrap(int i, int n, Wrap mode) const {
    switch (mode) {
        case Wrap::Repeat:
            return ((i % n) + n) % n;
        case Wrap::Mirror: {
            const int period = 2 * n;
            int k = ((i % period) + period) % period;
            return k < n ? k : period - 1 - k;
        }
        default:  // Clamp, Black (heights have no "outside": clamp)
            return std::clamp(i, 0, n - 1);
    }
}

float HeightImage::texel(int x, int y) const {
    // Inside the image no index needs wrapping, nor wrap()'s integer divisions.
    if (x >= 0 && x < m_width && y >= 0 && y < m_height)
        return m_texels[size_t(y) * size_t(m_width) + size_t(x)];
    return m_texels[size_t(wrap(y, m_height, m_wrap_t)) * size_t(m_width) +
                    size_t(wrap(x, m_width, m_wrap_s))];
}

void HeightImage::footprint(vec2 uv, size_t columns[4], size_t rows[4], float& tx,
                            float& ty) const {
    const float x = uv.x * float(m_width) - 0.5f, y = uv.y * float(m_height) - 0.5f;
    const float fx = std::floor(x), fy = std::floor(y);
    const int ix = int(fx), iy = int(fy);
    // Inside the image the indices need no wrapping, nor wrap()'s integer divisions (the
    // wrapped indices are the same).
    if (ix >= 1 && ix + 2 < m_width) {
        for (int k = 0; k < 4; ++k) columns[k] = size_t(ix - 1 + k);
    } else {
        for (int k = 0; k < 4; ++k) columns[k] = size_t(wrap(ix - 1 + k, m_width, m_wrap_s));
    }
    if (iy >= 1 && iy + 2 < m_height) {
        for (int k = 0; k < 4; ++k) rows[k] = size_t(iy - 1 + k) * size_t(m_width);
    } else {
        for (int k = 0; k < 4; ++k)
            rows[k] = size_t(wrap(iy - 1 + k, m_height, m_wrap_t)) * size_t(m_width);
    }
    tx = x - fx;
    ty = y - fy;
}

float HeightImage::bspline_value(vec2 uv) const {
    // bspline()'s arithmetic without the derivatives: bit-identical heights.
    size_t xs[4], ys[4];
    float tx, ty;
    footprint(uv, xs, ys, tx, ty);
    float wx[4], dwx[4], wy[4], dwy[4];
    bspline_weights(tx, wx, dwx);
    bspline_weights(ty, wy, dwy);
    const float ref = m_texels[ys[1] + xs[1]];
    float h = 0.0f;
    for (int j = 0; j < 4; ++j) {
        const float* row_texels = &m_texels[ys[j]];
        float row = 0.0f;
        for (int i = 0; i < 4; ++i) row += wx[i] * (row_texels[xs[i]] - ref);
        h += wy[j] * row;
    }
    return ref + h;
}

HeightSample HeightImage::bspline(vec2 uv) const {
    size_t xs[4], ys[4];
    float tx, ty;
    footprint(uv, xs, ys, tx, ty);
    float wx[4], dwx[4], wy[4], dwy[4];
    bspline_weights(tx, wx, dwx);
    bspline_weights(ty, wy, dwy);
    // Relative to one texel, so that a constant image gives exactly its value and exactly zero
    // derivatives (the weights sum to 1 only up to rounding).
    const float ref = m_texels[ys[1] + xs[1]];
    float h = 0.0f, hx = 0.0f, hy = 0.0f;
    for (int j = 0; j < 4; ++j) {
        const float* row_texels = &m_texels[ys[j]];
        float row = 0.0f, drow = 0.0f;
        for (int i = 0; i < 4; ++i) {
            const float c = row_texels[xs[i]] - ref;
            row += wx[i] * c;
            drow += dwx[i] * c;
        }
        h += wy[j] * row;
        hx += wy[j] * drow;
        hy += dwy[j] * row;
    }
    return {ref + h, hx * float(m_width), hy * float(m_height)};
}

HeightSample HeightImage::bilinear(vec2 uv) const {
    const float x = uv.x * float(m_width) - 0.5f, y = uv.y * float(m_height) - 0.5f;
    const float fx = std::floor(x), fy = std::floor(y);
    const int ix = int(fx), iy = int(fy);
    const float tx = x - fx, ty = y - fy;
    const float c00 = texel(ix, iy), c10 = texel(ix + 1, iy), c01 = texel(ix, iy + 1),
                c11 = texel(ix + 1, iy + 1);
    const float top = c00 + tx * (c10 - c00), bottom = c01 + tx * (c11 - c01);
    return {top + ty * (bottom - top),
            ((1.0f - ty) * (c10 - c00) + ty * (c11 - c01)) * float(m_width),
            (bottom - top) * float(m_height)};
}

void HeightSource::declare(PluginInfo& info) {
    declare_param(
        info, "height", ParamType::FloatTexture, 0.5, 0.0, 1.0,
        "Height h in [0, 1]: a constant or an image ({\"texture\": file, \"uv\": set, \"wrap\": "
        "...}; read raw, reconstructed with a cubic B-spline). Ignored when `pattern` is set.");
    declare_param(info, "height_channel", ParamType::Enum, "auto", 0, 0,
                  "Which channel of a height image: `auto` (the only channel of a grey image, the "
                  "luminance of a colour one), `luminance`, `r`, `g`, `b` or `a`.",
                  {"auto", "luminance", "r", "g", "b", "a"});
    declare_param(
        info, "pattern", ParamType::Enum, "none", 0, 0,
        "A procedural height with exact derivatives instead of `height`: `bricks` (running "
        "bond: mortar 0, bevelled bricks near 1), `cobbles` (domed cobblestones on a "
        "jittered grid, joints 0), `sine` (0.5 + 0.5 sin sin), `bumps` (a grid "
        "of smooth round bumps), `dimples` (a golf ball, for the uv layout of the built-in "
        "`sphere`).",
        {"none", "bricks", "cobbles", "sine", "bumps", "dimples"});
    declare_param(
        info, "pattern_repeat", ParamType::Vec3, nlohmann::json::array({0.0, 0.0, 0.0}), 0.0, 4096,
        "Repeats across the uv square: bricks [columns, rows] (0 = 4 x 8), cobbles [columns, "
        "rows] (0 = 8 x 8), sine [periods u, "
        "v] (0 = 4 x 4), bumps [cells u, v] (0 = 8 x 8), dimples [count, radius in degrees] "
        "(0 = 320 of 6.3 degrees). The third value is unused.");
    declare_param(info, "scale", ParamType::Float, 0.02, 0.0, 1e6,
                  "Relief depth D in world units: the surface is at P + (h - midlevel) D N.");
    declare_param(info, "midlevel", ParamType::Float, 0.5, 0.0, 1.0,
                  "The height that lies on the base surface (Blender's Midlevel).");
}

HeightSource::HeightSource(const Params& params)
    : m_scale(params.get_float("scale")), m_midlevel(params.get_float("midlevel")) {
    const std::string pattern = params.get_string("pattern");
    const vec3 repeat = params.get_vec3("pattern_repeat");
    const TextureParam height = params.get_texture("height");
    m_uv_set = height.uv_set;
    if (pattern == "bricks") {
        m_kind = Kind::Bricks;
        if (repeat.x > 0.0f) m_bricks.columns = std::max(1, int(repeat.x));
        if (repeat.y > 0.0f) m_bricks.rows = std::max(1, int(repeat.y));
    } else if (pattern == "cobbles") {
        m_kind = Kind::Cobbles;
        if (repeat.x > 0.0f) m_cobbles.columns = std::max(1, int(repeat.x));
        if (repeat.y > 0.0f) m_cobbles.rows = std::max(1, int(repeat.y));
    } else if (pattern == "sine") {
        m_kind = Kind::Sine;
        m_repeat = vec2(repeat.x > 0.0f ? repeat.x : 4.0f, repeat.y > 0.0f ? repeat.y : 4.0f);
    } else if (pattern == "bumps") {
        m_kind = Kind::Bumps;
        m_repeat = vec2(repeat.x > 0.0f ? repeat.x : 8.0f, repeat.y > 0.0f ? repeat.y : 8.0f);
    } else if (pattern == "dimples") {
        m_kind = Kind::Dimples;
        m_dimples = DimplePattern(repeat.x > 0.0f ? int(repeat.x) : 320,
                                  repeat.y > 0.0f ? glm::radians(repeat.y) : 0.11f);
    } else if (height.has_texture()) {
        if (height.srgb)
            throw ParamError("height", "heights are read raw; remove \"colorspace\": \"srgb\"");
        int w = 0, h = 0, n = 0;
        std::vector<float> pixels;
        params.textures().read_pixels(height.texture, w, h, n, pixels);
        const std::string channel = params.get_string("height_channel");
        int c = channel == "r"   ? 0
                : channel == "g" ? 1
                : channel == "b" ? 2
                : channel == "a" ? 3
                                 : -1;
        if (c >= n)
            throw ParamError("height_channel", "the height image has " + std::to_string(n) +
                                                   " channel(s); there is no channel " + channel);
        const bool luminance = c < 0 && n >= 3;  // auto / luminance on a colour image
        std::vector<float> texels(size_t(w) * size_t(h));
        for (size_t i = 0; i < texels.size(); ++i) {
            const float* px = &pixels[i * size_t(n)];
            float v =
                luminance ? 0.2126f * px[0] + 0.7152f * px[1] + 0.0722f * px[2] : px[c < 0 ? 0 : c];
            if (!std::isfinite(v))
                throw ParamError("height", "the height image has a non-finite texel at (" +
                                               std::to_string(i % size_t(w)) + ", " +
                                               std::to_string(i / size_t(w)) + ")");
            texels[i] = v * height.factor.x;
            // Heights are fractions of the relief's depth: the shell of parallax, POM and
            // displacement spans [0, 1], and a float image's 1e20 sent rays Embree aborts on.
            // (1e-3 of slack for a baker's rounding.)
            if (!(texels[i] >= -1e-3f && texels[i] <= 1.001f))
                throw ParamError("height", "the height image's texel at (" +
                                               std::to_string(i % size_t(w)) + ", " +
                                               std::to_string(i / size_t(w)) + ") is " +
                                               std::to_string(texels[i]) +
                                               ", outside [0, 1] (heights are fractions of the "
                                               "relief depth: rescale the image, or the depth)");
        }
        const TextureDesc& desc = params.textures().desc(height.texture);
        m_image = HeightImage(w, h, std::move(texels), desc.wrap_s, desc.wrap_t);
        m_kind = Kind::Image;
        m_uv = height.transform;
    } else {
        m_kind = Kind::Constant;
        m_constant = height.factor.x;
    }
}

HeightSource::HeightSource(std::shared_ptr<const HeightFunction> function, float scale,
                           float midlevel, int uv_set)
    : m_kind(function ? Kind::Function : Kind::Constant),
      m_function(std::move(function)),
      m_uv_set(uv_set),
      m_scale(scale),
      m_midlevel(midlevel) {}

vec2 HeightSource::texel_size() const {
    if (m_kind != Kind::Image) return vec2(0.0f);
    const vec2 texel(1.0f / float(m_image.width()), 1.0f / float(m_image.height()));
    if (m_uv.identity) return texel;
    // A texel of the transformed lookup, in the surface's uv: the smaller of the inverse
    // map's steps along each image axis (finer, so displacement's texel rule stays met).
    const mat2 inv = glm::inverse(m_uv.linear);
    const float step =
        std::min(glm::length(inv * vec2(texel.x, 0.0f)), glm::length(inv * vec2(0.0f, texel.y)));
    return vec2(step);
}

HeightSample HeightSource::eval(vec2 uv) const {
    return counted_lookup(t_lookups.height, t_lookups.height_ns, [&] { return evaluate(uv); });
}

HeightSample HeightSource::evaluate(vec2 uv) const {
    switch (m_kind) {
        case Kind::Constant:
            return {m_constant, 0.0f, 0.0f};
        case Kind::Image: {
            if (m_uv.identity) return m_image.bspline(uv);
            // h(T(uv)): the gradient is the image's, through the linear part (chain rule).
            const HeightSample s = m_image.bspline(m_uv.apply(uv));
            const vec2 g = glm::transpose(m_uv.linear) * vec2(s.dh_du, s.dh_dv);
            return {s.h, g.x, g.y};
        }
        case Kind::Bricks:
            return m_bricks.eval(uv);
        case Kind::Cobbles:
            return m_cobbles.eval(uv);
        case Kind::Sine: {
            const float a = 2.0f * kPi * m_repeat.x, b = 2.0f * kPi * m_repeat.y;
            const float su = std::sin(a * uv.x), cu = std::cos(a * uv.x);
            const float sv = std::sin(b * uv.y), cv = std::cos(b * uv.y);
            return {0.5f + 0.5f * su * sv, 0.5f * a * cu * sv, 0.5f * b * su * cv};
        }
        case Kind::Bumps: {
            // Per cell, h = (1 - r^2)^2 inside radius R = 0.45 of the cell (C1 at the rim).
            const vec2 c = uv * m_repeat;
            const vec2 f = c - glm::floor(c) - vec2(0.5f);
            constexpr float kR2 = 0.45f * 0.45f;
            const float r2 = glm::dot(f, f) / kR2;
            if (r2 >= 1.0f) return {0.0f, 0.0f, 0.0f};
            const float k = -4.0f * (1.0f - r2) / kR2;  // dh/df = k * f
            return {(1.0f - r2) * (1.0f - r2), k * f.x * m_repeat.x, k * f.y * m_repeat.y};
        }
        case Kind::Dimples: {
            // The built-in sphere: u around (phi = 2 pi u), v from the north pole (theta = pi v).
            const float phi = 2.0f * kPi * uv.x, theta = kPi * uv.y;
            const vec3 around(-std::sin(phi), 0.0f, -std::cos(phi));
            const vec3 d = around * std::sin(theta) + vec3(0.0f, std::cos(theta), 0.0f);
            vec3 g;
            const float h = m_dimples.eval(d, g);
            const vec3 dd_du =
                2.0f * kPi * std::sin(theta) * vec3(-std::cos(phi), 0.0f, std::sin(phi));
            const vec3 dd_dv = kPi * (around * std::cos(theta) - vec3(0.0f, std::sin(theta), 0.0f));
            return {h, glm::dot(g, dd_du), glm::dot(g, dd_dv)};
        }
        case Kind::Function:
            return m_function->eval(uv);
    }
    return {};
}

float HeightSource::height(vec2 uv) const {
    if (m_kind != Kind::Image) return eval(uv).h;
    return counted_lookup(t_lookups.height, t_lookups.height_ns,
                          [&] { return m_image.bspline_value(m_uv.apply(uv)); });
}

float HeightSource::height_bilinear(vec2 uv) const {
    if (m_kind != Kind::Image) return eval(uv).h;
    return counted_lookup(t_lookups.height, t_lookups.height_ns,
                          [&] { return m_image.bilinear(m_uv.apply(uv)).h; });
}

HeightSample HeightSource::eval_differences(vec2 uv, float du, float dv) const {
    const float h = eval(uv).h;
    const float hu0 = eval(uv - vec2(du, 0.0f)).h, hu1 = eval(uv + vec2(du, 0.0f)).h;
    const float hv0 = eval(uv - vec2(0.0f, dv)).h, hv1 = eval(uv + vec2(0.0f, dv)).h;
    return {h, (hu1 - hu0) / (2.0f * du), (hv1 - hv0) / (2.0f * dv)};
}

}  // namespace relief
