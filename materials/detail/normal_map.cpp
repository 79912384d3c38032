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
    int tangent_uv_set() const override {
        return m_object_space || m_frame != FrameKind::Vertex ? -1 : m_texture.uv_set;
    }

  private:
    /// The map's value as a unit vector in its own space (tangent or object).
    vec3 decode(const ShadingPoint& sp) const;
    TextureParam bake_pattern(const Params& params) const;

    TextureParam m_texture;
    bool m_object_space = false;
    bool m_dx = false;
    enum class FrameKind { Vertex, Face, Unsigned } m_frame = FrameKind::Vertex;
    float m_scale = 1.0f;
    float m_strength = 1.0f;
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

vec3 NormalMap::decode(const ShadingPoint& sp) const {
    // glTF's scale tilts tangent-space maps only.
    return decode_normal_texel(eval_texture(m_texture, sp), m_dx, m_object_space ? 1.0f : m_scale);
}

void NormalMap::apply(ShadingPoint& sp) const {
    if (m_strength == 0.0f) return;
    const vec3 c = decode(sp);
    if (!(glm::dot(c, c) > 0.0f)) return;  // a zero texel carries no direction
    const vec3 base = sp.n_shading;        // the unperturbed (or previously detailed) normal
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
