// materials/detail/detail_blend.cpp: a base normal map with a finely tiled detail normal map
// blended on top (the seed article's detail normal maps), in tangent space, then rotated out
// by the same MikkTSpace-exact per-hit frame as normal_map (renderer/shading/tangent_frame.h).
//
// The detail is sampled at uv * tiling (its ray-differential footprint scaled alike) and
// weakened by `strength` (its xy scaled before normalisation, like glTF's scale); the blend is
// `rnm` (reoriented normal mapping: the detail keeps its shape on a tilted base), `udn`,
// `whiteout` or `linear`. Both maps are read raw with the `y` convention.
#include "renderer/shading/plugin.h"
#include "renderer/shading/tangent_frame.h"
#include "renderer/shading/texture_param.h"

namespace relief {

class DetailBlend final : public DetailPlugin {
  public:
    static PluginInfo info();
    explicit DetailBlend(const Params& params);
    void apply(ShadingPoint& sp) const override;
    const char* mode() const override { return "normal"; }
    int tangent_uv_set() const override { return m_base.uv_set; }

  private:
    /// Tangent-space vector of a normal texel, xy scaled, not normalised.
    vec3 decode(const vec4& texel, float xy_scale) const;

    TextureParam m_base, m_detail;
    float m_tiling = 8.0f;
    float m_strength = 1.0f;
    float m_scale = 1.0f;
    bool m_dx = false;
    NormalBlend m_method = NormalBlend::Rnm;
};

PluginInfo DetailBlend::info() {
    PluginInfo info;
    info.name = "detail_blend";
    info.kind = PluginKind::Detail;
    info.summary =
        "A base normal map with a tiled detail normal map blended on top (RNM, UDN, "
        "whiteout or linear), MikkTSpace-exact frame";
    info.detail_mode = "normal";
    info.needs.tangents = true;
    const nlohmann::json flat = nlohmann::json::array({0.5, 0.5, 1.0});
    declare_param(info, "base", ParamType::ColorTexture, flat, 0.0, 1.0,
                  "The base tangent-space normal map (read raw); its `uv` set carries both maps.");
    declare_param(info, "detail", ParamType::ColorTexture, flat, 0.0, 1.0,
                  "The detail tangent-space normal map (read raw), sampled at uv * tiling.");
    declare_param(info, "tiling", ParamType::Float, 8.0, 1e-3, 1e4,
                  "How many times the detail repeats per uv unit.");
    declare_param(info, "strength", ParamType::Float, 1.0, 0.0, 10.0,
                  "Detail strength: its x and y are scaled before normalisation (0 = no detail).");
    declare_param(info, "scale", ParamType::Float, 1.0, -1e3, 1e3,
                  "glTF-style scale of the base map's x and y.");
    declare_param(
        info, "method", ParamType::Enum, "rnm", 0, 0,
        "`rnm` (reoriented normal mapping, Barre-Brisebois and Hill 2012), `udn`, `whiteout` "
        "or `linear` (see docs/height-maps.md).",
        {"rnm", "udn", "whiteout", "linear"});
    declare_param(info, "y", ParamType::Enum, "gl", 0, 0,
                  "Green convention of both maps: `gl` or `dx`.", {"gl", "dx"});
    return info;
}

DetailBlend::DetailBlend(const Params& params)
    : m_base(params.get_texture("base")),
      m_detail(params.get_texture("detail")),
      m_tiling(params.get_float("tiling")),
      m_strength(params.get_float("strength")),
      m_scale(params.get_float("scale")),
      m_dx(params.get_string("y") == "dx") {
    if (m_base.srgb || m_detail.srgb)
        throw ParamError(m_base.srgb ? "base" : "detail",
                         "normal maps are read raw; remove \"colorspace\": \"srgb\"");
    const std::string method = params.get_string("method");
    m_method = method == "udn"        ? NormalBlend::Udn
               : method == "whiteout" ? NormalBlend::Whiteout
               : method == "linear"   ? NormalBlend::Linear
                                      : NormalBlend::Rnm;
}

vec3 DetailBlend::decode(const vec4& texel, float xy_scale) const {
    return decode_normal_texel(texel, m_dx, xy_scale);
}

namespace {
vec3 unit_or_flat(const vec3& c) {
    const float len = glm::length(c);
    return len > 0.0f && c.z > 0.0f ? c / len : vec3(0.0f, 0.0f, 1.0f);
}
}  // namespace

void DetailBlend::apply(ShadingPoint& sp) const {
    vec3 c = decode(eval_texture(m_base, sp), m_scale);
    if (m_strength > 0.0f) {
        ShadingPoint tiled = sp;
        const int set = m_detail.uv_set < sp.uv_count ? m_detail.uv_set : 0;
        tiled.uv[set] *= m_tiling;
        tiled.duv_dx[set] *= m_tiling;
        tiled.duv_dy[set] *= m_tiling;
        const vec3 d = decode(eval_texture(m_detail, tiled), m_strength);
        // A flat detail leaves the base exactly as normal_map would map it.
        if (d.x != 0.0f || d.y != 0.0f)
            c = blend_normals(m_method, unit_or_flat(c), unit_or_flat(d));
    }
    if (!(glm::dot(c, c) > 0.0f)) return;
    if (sp.t_object.w != 0.0f && c.x == 0.0f && c.y == 0.0f && c.z > 0.0f) return;
    vec3 mapped;
    if (tangent_normal_to_world(sp, c, mapped)) sp.n_shading = mapped;
}

RELIEF_REGISTER_PLUGIN(DetailBlend);

}  // namespace relief
