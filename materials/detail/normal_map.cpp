// materials/detail/normal_map.cpp: normal mapping, to the letter of glTF 2.0 and MikkTSpace.
//
// Tangent space (docs/normal-mapping.md): the map's value c = 2 rgb - 1 (y negated for DirectX
// maps, then glTF `scale` on x and y, then normalised) is rotated out of the tangent frame built
// per hit from the *unnormalised* interpolated object-space vertex normal n and tangent t, with
// the bitangent b = w cross(n, t) computed per hit: N = normalize(c.x t + c.y b + c.z n). The
// result goes to world space through the inverse transpose of the node transform and is
// negated on back faces of double-sided materials. Only then does the integrator build the
// orthonormal BSDF frame. Object space: N = normalize(normal_to_world * c).
//
// The map is read raw: it is never sRGB-decoded, whatever the file says (a texture parameter
// that asks for "colorspace": "srgb" is refused). `strength` blends the final normal towards
// the unperturbed one, N' = normalize(N0 + strength (N - N0)) like Cycles; it is not glTF's
// `scale`, which tilts the tangent-space vector before normalisation.
//
// `pattern` bakes a built-in procedural normal map (renderer/shading/height_pattern.h) into an
// in-memory float texture at load, so that scenes need no external asset; from then on it is
// an ordinary normal texture.
//
// `filtering` turns the spread of the map's normals inside a lookup's footprint into roughness
// (normal-map filtering under minification). At load the map is decoded texel by texel (y
// convention, glTF scale, normalisation) into a float texture that OIIO then MIP-filters over
// the same footprint as any lookup:
//  - toksvig (Toksvig 2005, "Mipmapping normal maps"): the unit normals themselves. Their
//    filtered mean N is shorter than 1 where they disagree; the slope variance per axis is
//    (1 - |N|) / |N|, Toksvig's Gaussian fit.
//  - lean (Olano and Baker 2010, "LEAN mapping", sections 3-4): the slopes s = (x/z, y/z) and
//    |s|^2, whose filtered moments give the variance (E|s|^2 - |E s|^2) / 2 per axis exactly,
//    and the normal normalize(E s, 1). (LEAN's full 2x2 covariance needs an anisotropic lobe;
//    gltf_pbr's GGX is isotropic, so the mean of the two axes is kept.)
// The variance goes to ShadingPoint::normal_variance, which gltf_pbr adds to its GGX alpha^2
// (microfacet.h); Lambert has no roughness and ignores it. A point lookup (zero footprint)
// still sees the bilinear blend of up to four texels, and so a little variance where they
// differ.
#include <tbb/parallel_for.h>

#include "renderer/shading/height_pattern.h"
#include "renderer/shading/plugin.h"
#include "renderer/shading/tangent_frame.h"
#include "renderer/shading/texture_param.h"

namespace relief {

class NormalMap final : public DetailPlugin {
  public:
    static PluginInfo info();
    explicit NormalMap(const Params& params);
    void apply(ShadingPoint& sp) const override;
    const char* mode() const override { return "normal"; }
    std::shared_ptr<const DetailPlugin> with_filtering(NormalFiltering filtering,
                                                       TextureStore& textures) const override;
    int tangent_uv_set() const override {
        return m_object_space || m_frame != FrameKind::Vertex ? -1 : m_texture.uv_set;
    }

  private:
    /// The map's value as a unit vector in its own space (tangent or object).
    /// With filtering, also the slope variance per axis inside the footprint (else 0).
    vec3 decode(const ShadingPoint& sp, float& variance) const;
    TextureParam bake_pattern(const Params& params) const;
    /// Builds in `textures` the decoded float texture that m_filtering reads (file comment);
    /// none without filtering or a texture.
    TextureParam build_filtered(TextureStore& textures) const;

    TextureParam m_texture;
    bool m_object_space = false;
    bool m_dx = false;
    enum class FrameKind { Vertex, Face, Unsigned } m_frame = FrameKind::Vertex;
    float m_scale = 1.0f;
    float m_strength = 1.0f;
    NormalFiltering m_filtering = NormalFiltering::None;
    TextureParam m_filtered;
};

PluginInfo NormalMap::info() {
    PluginInfo info;
    info.name = "normal_map";
    info.kind = PluginKind::Detail;
    info.summary =
        "Shading normal from a tangent-space or object-space normal map (glTF normalTexture, "
        "MikkTSpace-exact per-hit frame), or from a built-in procedural pattern";
    info.needs.tangents = true;
    info.detail_mode = "normal";
    info.identity_param = "strength";
    declare_param(info, "texture", ParamType::ColorTexture, nlohmann::json::array({0.5, 0.5, 1.0}),
                  0.0, 1.0,
                  "The normal map, read raw (never sRGB-decoded); RGB in [0,1] maps to [-1,1]. A "
                  "constant [0.5, 0.5, 1] is the unperturbed normal. Its `uv` is glTF's texCoord.");
    declare_param(
        info, "space", ParamType::Enum, "tangent", 0, 0,
        "`tangent`: relative to the mesh's tangent frame (glTF); `object`: in the object space "
        "of the mesh (transformed with the node's inverse transpose).",
        {"tangent", "object"});
    declare_param(
        info, "y", ParamType::Enum, "gl", 0, 0,
        "Green channel convention: `gl` (+Y up, glTF, Blender) or `dx` (+Y down, DirectX, "
        "Unreal); `dx` negates y.",
        {"gl", "dx"});
    declare_param(
        info, "scale", ParamType::Float, 1.0, -1e3, 1e3,
        "glTF normalTexture.scale: multiplies the tangent-space x and y before normalisation "
        "(tangent space only).");
    declare_param(
        info, "strength", ParamType::Float, 1.0, 0.0, 10.0,
        "Blend towards the unperturbed normal after mapping: normalize(N0 + strength (N - N0)) "
        "(Cycles' Strength); 0 = no effect, 1 = the map as is.");
    declare_param(
        info, "frame", ParamType::Enum, "vertex", 0, 0,
        "Tangent frame: `vertex` (MikkTSpace-exact, interpolated vertex tangents with their "
        "sign; the only correct choice). The others reproduce known renderer faults for "
        "comparisons and tests: `face` (per-face tangent from dP/du, sign from the uv "
        "orientation), `unsigned` (dP/du with b = cross(n, t), ignoring handedness and any "
        "supplied tangents, like pbrt-v4).",
        {"vertex", "face", "unsigned"});
    declare_param(
        info, "pattern", ParamType::Enum, "none", 0, 0,
        "Bake a built-in procedural map instead of reading `texture`: `bricks` (running bond on "
        "the uv square) or `dimples` (a golf ball, for the uv layout of the built-in `sphere`).",
        {"none", "bricks", "dimples"});
    declare_param(
        info, "pattern_depth", ParamType::Float, 0.02, 0.0, 1e3,
        "Relief depth of the pattern: world units for `bricks` (with `pattern_extent`), a "
        "fraction of the radius for `dimples`.");
    declare_param(info, "pattern_extent", ParamType::Vec3, nlohmann::json::array({1.0, 1.0, 1.0}),
                  1e-6, 1e6,
                  "`bricks`: world size [Lu, Lv, unused] that the uv square spans on the surface.");
    declare_param(info, "pattern_repeat", ParamType::Vec3, nlohmann::json::array({0.0, 0.0, 0.0}),
                  0.0, 4096,
                  "`bricks`: [columns, rows, unused] bricks across the uv square (0 = 4 x 8); "
                  "`dimples`: [count, angular radius in degrees, unused] (0 = 320 dimples of 6.3 "
                  "degrees).");
    declare_param(
        info, "filtering", ParamType::Enum, "none", 0, 0,
        "Normal-map filtering under minification: the spread of the map's normals inside each "
        "lookup's footprint becomes extra GGX roughness (gltf_pbr; Lambert ignores it). "
        "`toksvig`: from the length of the filtered mean normal (Toksvig 2005); `lean`: from "
        "filtered slope moments (Olano and Baker 2010; tangent space only). `none` reads the "
        "map as it is.",
        normal_filtering_names());
    declare_param(info, "pattern_resolution", ParamType::Int, 1024, 16, 8192,
                  "Width in texels of the baked pattern (dimples: height = width / 2).");
    return info;
}

NormalMap::NormalMap(const Params& params)
    : m_object_space(params.get_string("space") == "object"),
      m_dx(params.get_string("y") == "dx"),
      m_scale(params.get_float("scale")),
      m_strength(params.get_float("strength")) {
    const std::string frame = params.get_string("frame");
    m_frame = frame == "face"       ? FrameKind::Face
              : frame == "unsigned" ? FrameKind::Unsigned
                                    : FrameKind::Vertex;
    m_texture = params.get_texture("texture");
    if (m_texture.srgb)
        throw ParamError("texture",
                         "normal maps hold vectors, not colours: they are read raw and cannot "
                         "be sRGB-decoded (remove \"colorspace\": \"srgb\")");
    if (m_texture.has_texture() && params.textures().channels(m_texture.texture) < 3)
        throw ParamError("texture",
                         params.textures().desc(m_texture.texture).path + ": has " +
                             std::to_string(params.textures().channels(m_texture.texture)) +
                             " channel(s); a tangent-space normal map needs 3 (R, G, B = X, Y, "
                             "Z)");
    if (params.get_string("pattern") != "none") {
        if (m_texture.has_texture())
            throw ParamError("pattern", "give either a texture or a pattern, not both");
        m_texture = bake_pattern(params);
    }
    const auto& names = normal_filtering_names();
    m_filtering = NormalFiltering(
        std::find(names.begin(), names.end(), params.get_string("filtering")) - names.begin());
    if (m_filtering == NormalFiltering::Lean && m_object_space)
        throw ParamError("filtering",
                         "`lean` filters tangent-space slopes; an object-space map takes "
                         "`toksvig`");
    m_filtered = build_filtered(params.textures());
}

std::shared_ptr<const DetailPlugin> NormalMap::with_filtering(NormalFiltering filtering,
                                                              TextureStore& textures) const {
    auto copy = std::make_shared<NormalMap>(*this);
    // An object-space map has no tangent-space slopes: LEAN falls back to Toksvig there.
    copy->m_filtering =
        filtering == NormalFiltering::Lean && m_object_space ? NormalFiltering::Toksvig : filtering;
    copy->m_filtered = copy->build_filtered(textures);
    return copy;
}

TextureParam NormalMap::build_filtered(TextureStore& store) const {
    if (m_filtering == NormalFiltering::None || !m_texture.has_texture()) return TextureParam{};
    int width = 0, height = 0, channels = 0;
    std::vector<float> texels;
    store.read_pixels(m_texture.texture, width, height, channels, texels);
    if (channels < 3)
        throw ParamError("texture", store.desc(m_texture.texture).path + ": needs 3 channels");
    // Slopes of normals past ~84 degrees are clamped: such texels would otherwise own the
    // moments of a whole MIP level.
    constexpr float kMinZ = 0.1f;
    const float xy_scale = m_object_space ? 1.0f : m_scale;
    const size_t count = size_t(width) * size_t(height);
    std::vector<float> out(count * 3);
    tbb::parallel_for(size_t(0), count, [&](size_t i) {
        const float* px = &texels[i * size_t(channels)];
        const vec4 texel = m_texture.factor * vec4(px[0], px[1], px[2], 1.0f);
        vec3 c = decode_normal_texel(texel, m_dx, xy_scale);
        const float len = glm::length(c);
        c = len > 0.0f && std::isfinite(len) ? c / len : vec3(0.0f, 0.0f, 1.0f);
        float* o = &out[i * 3];
        if (m_filtering == NormalFiltering::Toksvig) {
            o[0] = c.x, o[1] = c.y, o[2] = c.z;
        } else {
            const float z = std::max(c.z, kMinZ);
            const vec2 s(c.x / z, c.y / z);
            o[0] = s.x, o[1] = s.y, o[2] = glm::dot(s, s);
        }
    });
    const TextureDesc& desc = store.desc(m_texture.texture);
    TextureParam t = m_texture;
    t.factor = vec4(1.0f);
    t.texture = store.add_image(desc.path + " (filtering)", width, height, 3, out, desc.wrap_s,
                                desc.wrap_t);
    return t;
}

TextureParam NormalMap::bake_pattern(const Params& params) const {
    const std::string pattern = params.get_string("pattern");
    const float depth = params.get_float("pattern_depth");
    const vec3 repeat = params.get_vec3("pattern_repeat");
    const vec3 extent = params.get_vec3("pattern_extent");
    const int width = params.get_int("pattern_resolution");
    const bool dimples = pattern == "dimples";
    const int height = dimples ? std::max(8, width / 2) : width;
    std::vector<float> rgb(size_t(width) * size_t(height) * 3);
    const auto store = [&](int x, int y, const vec3& n) {
        float* px = &rgb[(size_t(y) * size_t(width) + size_t(x)) * 3];
        for (int c = 0; c < 3; ++c) px[c] = 0.5f * n[c] + 0.5f;
    };
    if (dimples) {
        const int count = repeat.x > 0.0f ? int(repeat.x) : 320;
        const float radius = repeat.y > 0.0f ? glm::radians(repeat.y) : 0.11f;
        const DimplePattern field(count, radius);
        tbb::parallel_for(0, height, [&](int y) {
            for (int x = 0; x < width; ++x) {
                // The built-in sphere: u around (seam at -Z, eastwards), v from the north pole.
                const float u = (float(x) + 0.5f) / float(width);
                const float v = (float(y) + 0.5f) / float(height);
                const float phi = 2.0f * kPi * u, theta = kPi * v;
                const vec3 east(-std::cos(phi), 0.0f, std::sin(phi));
                const vec3 d = vec3(-std::sin(phi), 0.0f, -std::cos(phi)) * std::sin(theta) +
                               vec3(0.0f, std::cos(theta), 0.0f);
                const vec3 north = glm::cross(d, east);  // w = +1: b = cross(n, t)
                vec3 gradient;
                field.eval(d, gradient);
                const vec3 n = glm::normalize(d - depth * gradient);
                store(x, y, vec3(glm::dot(n, east), glm::dot(n, north), glm::dot(n, d)));
            }
        });
    } else {
        BrickPattern bricks;
        if (repeat.x > 0.0f) bricks.columns = std::max(1, int(repeat.x));
        if (repeat.y > 0.0f) bricks.rows = std::max(1, int(repeat.y));
        tbb::parallel_for(0, height, [&](int y) {
            for (int x = 0; x < width; ++x) {
                const vec2 uv((float(x) + 0.5f) / float(width), (float(y) + 0.5f) / float(height));
                const HeightSample s = bricks.eval(uv);
                store(x, y,
                      tangent_normal_from_gradient(s.dh_du, s.dh_dv, depth,
                                                   vec2(extent.x, extent.y)));
            }
        });
    }
    TextureParam t = m_texture;
    t.factor = vec4(1.0f);
    t.texture =
        params.textures().add_image("normal_map pattern \"" + pattern + "\"", width, height, 3, rgb,
                                    Wrap::Repeat, dimples ? Wrap::Clamp : Wrap::Repeat);
    return t;
}

vec3 NormalMap::decode(const ShadingPoint& sp, float& variance) const {
    variance = 0.0f;
    if (m_filtering == NormalFiltering::None || !m_filtered.has_texture())
        // glTF's scale tilts tangent-space maps only.
        return decode_normal_texel(eval_texture(m_texture, sp), m_dx,
                                   m_object_space ? 1.0f : m_scale);
    const vec4 m = eval_texture(m_filtered, sp);  // already decoded, scaled and unit per texel
    vec3 c;
    if (m_filtering == NormalFiltering::Toksvig) {
        c = vec3(m);
        const float len = glm::length(c);
        if (len > 0.0f && len < 1.0f) variance = (1.0f - len) / len;
    } else {
        const vec2 mean_slope(m.x, m.y);
        variance = std::max(0.0f, 0.5f * (m.z - glm::dot(mean_slope, mean_slope)));
        c = vec3(mean_slope, 1.0f);
    }
    // Filtering rounds a constant unit vector (or zero moments) by an ulp or so; that is no
    // spread, so that a flat map leaves the BSDF exactly as it was.
    constexpr float kRoundOff = 1e-6f;
    if (variance < kRoundOff) variance = 0.0f;
    return c;
}

void NormalMap::apply(ShadingPoint& sp) const {
    if (m_strength == 0.0f) return;
    float variance = 0.0f;
    const vec3 c = decode(sp, variance);
    if (!(glm::dot(c, c) > 0.0f)) return;  // a zero texel carries no direction
    // Strength scales the tilts, and so (to first order) the spread of slopes by its square.
    if (std::isfinite(variance)) sp.normal_variance += m_strength * m_strength * variance;
    const vec3 base = sp.n_shading;  // the unperturbed (or previously detailed) normal
    vec3 mapped;
    if (m_object_space) {
        mapped = sp.object_normal_to_world(c);
    } else if (m_frame != FrameKind::Vertex) {
        // The faulty frames of other renderers, in world space from the triangle's dP/du.
        const vec3 t = glm::normalize(sp.dpdu - glm::dot(sp.dpdu, base) * base);
        float sign = 1.0f;
        if (m_frame == FrameKind::Face)
            sign = glm::dot(glm::cross(base, sp.dpdu), -sp.dpdv) < 0.0f ? -1.0f : 1.0f;
        const vec3 v = c.x * t + c.y * sign * glm::cross(base, t) + c.z * base;
        if (!(glm::dot(v, v) > 0.0f)) return;
        mapped = v / glm::length(v);
    } else {
        // The normalisation of c cancels in the final one, so it is skipped.
        if (sp.t_object.w != 0.0f && c.x == 0.0f && c.y == 0.0f && c.z > 0.0f)
            return;  // exactly the vertex normal
        if (!tangent_normal_to_world(sp, c, mapped)) return;
    }
    if (m_strength != 1.0f) {
        const vec3 blended = base + m_strength * (mapped - base);
        const float len = glm::length(blended);
        mapped = len > 0.0f ? blended / len : base;
    }
    if (std::isfinite(mapped.x) && std::isfinite(mapped.y) && std::isfinite(mapped.z))
        sp.n_shading = mapped;
}

RELIEF_REGISTER_PLUGIN(NormalMap);

}  // namespace relief
