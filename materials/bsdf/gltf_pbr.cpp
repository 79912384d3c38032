// materials/bsdf/gltf_pbr.cpp: the glTF 2.0 metallic-roughness material.
//
// The BRDF is the one of the glTF 2.0 specification, Appendix B ("BRDF Implementation"):
//
//   material        = mix(dielectric_brdf, metal_brdf, metallic)
//   dielectric_brdf = fresnel_mix(ior, base = diffuse_brdf(base_color),
//                                 layer = specular_brdf(alpha))
//   metal_brdf      = conductor_fresnel(f0 = base_color, bsdf = specular_brdf(alpha))
//
// with alpha = roughness^2, Schlick's Fresnel on V.H (F0 = ((1 - ior) / (1 + ior))^2, 0.04 for
// the default ior 1.5), diffuse_brdf = base_color / pi and
// specular_brdf = D G / (4 |N.L| |N.V|), D the GGX distribution. For G the appendix writes the
// separable Smith form; Relief uses the height-correlated Smith form (Heitz 2014), which the
// appendix's own reference recommends and which the Khronos sample renderer uses.
//
// Energy, as measured by tests/stat/bsdf_stat_test.cpp, and kept on purpose to match glTF:
//  - the GGX layer is single scattering: rough surfaces lose the light that bounces between
//    microfacets (a white metal of roughness 1 reflects 1 - ln 2 = 31% at normal incidence);
//  - fresnel_mix weights the diffuse base by 1 - F(V.H), not by what the layer reflects from
//    wo, so a smooth white dielectric reflects more than 1 at grazing angles (~1.6 at 85
//    degrees). An energy-conserving coupling would need albedo scaling (Kulla and Conty 2017).
//
// The BRDF is one-sided reflection in the shading frame: zero when wo or wi is below the
// shading horizon. Emission is on the front side only. A `terminator` term
// (renderer/shading/terminator.h) shadows the diffuse base, as Blender 3.4's Cycles applies its
// bump shadowing to diffuse closures; the GGX layer has its own Smith shadowing.
//
// Under a filtered normal map (normal_map `filtering`) the GGX alpha is widened by the map's
// slope variance inside the footprint, and the layer becomes the mean over the footprint's
// texels of their own narrow lobes (filtered_specular below; docs/normal-mapping.md,
// "Normal-map filtering"). Without filtering the variance is 0 and nothing changes.
//
// Sampling picks the GGX visible-normal lobe (Heitz 2018) or a cosine lobe with a probability
// from the Fresnel-weighted estimate of the two lobes' reflectance at wo; sample() returns the
// full BRDF and the mixture pdf, so that MIS sees exactly pdf().
#include "renderer/math/sampling.h"
#include "renderer/shading/microfacet.h"
#include "renderer/shading/plugin.h"
#include "renderer/shading/terminator.h"
#include "renderer/shading/texture_param.h"

namespace relief {

namespace {

// BsdfInstance::data layout.
constexpr int kBaseColor = 0;    // [0..2] base colour, linear RGB in [0, 1]
constexpr int kMetallic = 3;     // metallic in [0, 1]
constexpr int kAlpha = 4;        // GGX alpha = roughness^2, clamped to >= kMinGgxAlpha
constexpr int kF0 = 5;           // dielectric normal-incidence reflectance from ior
constexpr int kEmission = 6;     // [6..8] emitted radiance = emissive * emissive_strength
constexpr int kSmooth = 9;       // [9..11] the smooth normal in the shading frame (terminator)
constexpr int kAlphaPoint = 12;  // the unwidened alpha when a filtered normal map widened kAlpha
constexpr int kMapShare = 13;    // the map's share of the widened alpha^2 (0: not filtered)

/// Probability of sampling the specular lobe for the given instance and wo.z > 0.
float specular_probability(const float* d, float cos_o) {
    const Color base(d[kBaseColor], d[kBaseColor + 1], d[kBaseColor + 2]);
    const float metallic = d[kMetallic];
    const float f_dielectric = fresnel_schlick(d[kF0], cos_o);
    const float diffuse_weight = (1.0f - metallic) * (1.0f - f_dielectric) * luminance(base);
    if (!(diffuse_weight > 0.0f)) return 1.0f;
    const float specular_weight =
        (1.0f - metallic) * f_dielectric + metallic * luminance(fresnel_schlick(base, cos_o));
    // Keep both lobes sampled often enough that neither leaves high-variance gaps.
    return std::clamp(specular_weight / (specular_weight + diffuse_weight), 0.1f, 0.9f);
}

/// The GGX layer under a filtered normal map (normal_map `filtering`), whose alpha was widened
/// by the map's slope variance. What it stands for is the mean, over the footprint's texels, of
/// a narrow lobe around each texel's normal n with no masking between texels, since a normal
/// map has none: for a lobe of vanishing width that mean is
///   f cos_i = D_wide(h) F (h.z) / (4 h.wo),
/// because the texels' normals per solid angle are D_wide(h) h.z (D's projected-area
/// normalisation) and each texel contributes D/(4 n.wo) at n = h. Against the microfacet form
/// D G2 / (4 cos_o) the masking term is thus replaced by cos_o h.z / (h.wo) (at a grazing view,
/// G2 of the widened alpha would darken what the texels show by several times). The per-texel
/// lobe keeps its own Smith masking, and the map's share of alpha^2 blends the two forms, so
/// that a map with little spread leaves the plain layer.
float filtered_specular(const vec3& wo, const vec3& wi, const vec3& h, float alpha_wide,
                        float alpha_point, float map_share) {
    const float cos_ho = glm::dot(h, wo);
    if (!(cos_ho > 0.0f) || h.z <= 0.0f) return 0.0f;
    const float texel_average = wo.z * h.z / cos_ho;
    const float masking = ggx_g2_height_correlated(wo, wi, alpha_point) *
                          std::pow(std::min(texel_average, 1.0f), map_share);
    return ggx_d(h, alpha_wide) * masking / (4.0f * wo.z * wi.z);
}

}  // namespace

class GltfPbr final : public BsdfPlugin {
  public:
    /// Name, summary and parameter schema.
    static PluginInfo info();
    /// Reads every parameter of the schema.
    explicit GltfPbr(const Params& params);

    void setup(const ShadingPoint& sp, BsdfInstance& out) const override;
    Color eval(const BsdfInstance& b, const vec3& wo, const vec3& wi) const override;
    float pdf(const BsdfInstance& b, const vec3& wo, const vec3& wi) const override;
    BsdfSample sample(const BsdfInstance& b, const vec3& wo, float u_lobe,
                      const vec2& u) const override;
    void eval_lanes(const BsdfInstance* const* b, const vec3* wo, const vec3* wi, int n, Color* f,
                    float* pdfs) const override {
        for (int i = 0; i < n; ++i) f[i] = eval_pdf(*b[i], wo[i], wi[i], pdfs ? &pdfs[i] : nullptr);
    }
    Color emitted(const BsdfInstance& b, const vec3& wo) const override;
    bool offsets_shadow_origin() const override { return m_terminator_offset; }
    std::shared_ptr<const BsdfPlugin> with_terminator(Terminator t) const override {
        auto copy = std::make_shared<GltfPbr>(*this);
        copy->m_terminator = t;
        return copy;
    }
    float ambient_occlusion(const ShadingPoint& sp) const override {
        const float occlusion = std::clamp(eval_float_texture(m_occlusion, sp), 0.0f, 1.0f);
        return 1.0f + m_occlusion_strength * (occlusion - 1.0f);
    }
    bool reads_textures() const override {
        return m_base_color.has_texture() || m_metallic.has_texture() ||
               m_roughness.has_texture() || m_occlusion.has_texture() || m_emissive.has_texture();
    }

  private:
    /// eval() and, with `pdf`, pdf(), sharing the half vector and the GGX distribution: the
    /// same values, bit for bit.
    Color eval_pdf(const BsdfInstance& b, const vec3& wo, const vec3& wi, float* pdf) const;
    TextureParam m_base_color;
    TextureParam m_metallic;
    TextureParam m_roughness;
    TextureParam m_occlusion;
    float m_occlusion_strength;
    TextureParam m_emissive;
    float m_emissive_strength;
    float m_f0;
    Terminator m_terminator;
    bool m_terminator_offset;
};

PluginInfo GltfPbr::info() {
    PluginInfo info;
    info.name = "gltf_pbr";
    info.kind = PluginKind::Bsdf;
    info.summary =
        "glTF 2.0 metallic-roughness BRDF (spec Appendix B): Lambert base under a GGX layer, "
        "blended with a GGX conductor by metallic";
    auto add = [&info](const char* name, ParamType type, nlohmann::json default_value, double min,
                       double max, bool srgb, const char* doc) {
        ParamSpec spec;
        spec.name = name;
        spec.type = type;
        spec.default_value = std::move(default_value);
        spec.min = min;
        spec.max = max;
        spec.srgb = srgb;
        spec.doc = doc;
        info.params.push_back(std::move(spec));
    };
    add("base_color", ParamType::ColorTexture, nlohmann::json::array({1.0, 1.0, 1.0, 1.0}), 0.0,
        1.0, true,
        "Base colour RGBA (glTF baseColorFactor * baseColorTexture, sRGB textures): the "
        "diffuse colour of dielectrics and F0 of metals. Alpha is the coverage (opacity).");
    add("metallic", ParamType::FloatTexture, 1.0, 0.0, 1.0, false,
        "Metalness: 0 = dielectric, 1 = conductor, linear blend between (glTF metallicFactor; "
        "the glTF metallicRoughnessTexture holds it in channel 2, blue).");
    add("roughness", ParamType::FloatTexture, 1.0, 0.0, 1.0, false,
        "Perceptual roughness; GGX alpha = roughness^2, clamped below at 1e-3 (glTF "
        "roughnessFactor; the metallicRoughnessTexture holds it in channel 1, green).");
    add("occlusion", ParamType::FloatTexture, 1.0, 0.0, 1.0, false,
        "Baked ambient occlusion (glTF occlusionTexture, channel 0, red). The raster "
        "integrator multiplies its ambient term (the article shader's 0.2) by 1 + "
        "occlusion_strength * (occlusion - 1), as a game engine does; the path tracer traces "
        "occlusion itself and ignores it.");
    add("occlusion_strength", ParamType::Float, 1.0, 0.0, 1.0, false,
        "How much of the occlusion applies (glTF occlusionTexture.strength).");
    add("emissive", ParamType::ColorTexture, nlohmann::json::array({0.0, 0.0, 0.0}), 0.0, 1.0, true,
        "Emitted colour, linear RGB (glTF emissiveFactor * emissiveTexture, sRGB textures); "
        "emitted from the front side only.");
    add("emissive_strength", ParamType::Float, 1.0, 0.0, 1e6, false,
        "Multiplier of the emission (KHR_materials_emissive_strength).");
    add("ior", ParamType::Float, 1.5, 1.0, 3.0, false,
        "Index of refraction of the dielectric: F0 = ((1 - ior) / (1 + ior))^2 "
        "(KHR_materials_ior; 1.5 gives F0 = 0.04).");
    declare_terminator_param(info);
    declare_terminator_offset_param(info);
    return info;
}

GltfPbr::GltfPbr(const Params& params)
    : m_base_color(params.get_texture("base_color")),
      m_metallic(params.get_texture("metallic")),
      m_roughness(params.get_texture("roughness")),
      m_occlusion(params.get_texture("occlusion")),
      m_occlusion_strength(params.get_float("occlusion_strength")),
      m_emissive(params.get_texture("emissive")),
      m_emissive_strength(params.get_float("emissive_strength")),
      m_f0(f0_from_ior(params.get_float("ior"))),
      m_terminator(read_terminator_param(params)),
      m_terminator_offset(params.get_bool("terminator_offset")) {}

void GltfPbr::setup(const ShadingPoint& sp, BsdfInstance& out) const {
    // glTF 3.9.2: the base colour is the factor times the texture times COLOR_0.
    const vec4 base =
        glm::clamp(eval_texture(m_base_color, sp) * sp.vertex_color, vec4(0.0f), vec4(1.0f));
    const float metallic = std::clamp(eval_float_texture(m_metallic, sp), 0.0f, 1.0f);
    const float roughness = eval_float_texture(m_roughness, sp);
    const Color emission =
        glm::max(Color(eval_texture(m_emissive, sp)), Color(0.0f)) * m_emissive_strength;
    float* d = out.data;
    d[kBaseColor] = base.x;
    d[kBaseColor + 1] = base.y;
    d[kBaseColor + 2] = base.z;
    d[kMetallic] = metallic;
    // A filtered normal map's variance inside the footprint becomes roughness (normal_map
    // `filtering`); it is zero otherwise.
    const float alpha_point = ggx_alpha_from_roughness(roughness);
    d[kAlpha] = ggx_alpha_with_slope_variance(alpha_point, sp.normal_variance);
    d[kAlphaPoint] = alpha_point;
    d[kMapShare] = d[kAlpha] > alpha_point ? 1.0f - sqr(alpha_point / d[kAlpha]) : 0.0f;
    d[kF0] = m_f0;
    d[kEmission] = emission.x;
    d[kEmission + 1] = emission.y;
    d[kEmission + 2] = emission.z;
    if (m_terminator != Terminator::None) {
        const vec3 n = local_smooth_normal(sp);
        d[kSmooth] = n.x;
        d[kSmooth + 1] = n.y;
        d[kSmooth + 2] = n.z;
    }
    out.albedo = Color(base);
    out.opacity = base.w;
}

Color GltfPbr::eval(const BsdfInstance& b, const vec3& wo, const vec3& wi) const {
    return eval_pdf(b, wo, wi, nullptr);
}

Color GltfPbr::eval_pdf(const BsdfInstance& b, const vec3& wo, const vec3& wi,
                        float* pdf_out) const {
    if (pdf_out) *pdf_out = 0.0f;
    if (wo.z <= 0.0f || wi.z <= 0.0f) return Color(0.0f);
    const float* d = b.data;
    // An undefined half vector means wo = -wi at the horizon, where f cos vanishes anyway.
    vec3 h(0.0f, 0.0f, 1.0f);
    const bool half = reflection_half_vector(wo, wi, h);
    float distribution = 0.0f;  // ggx_d(h, alpha), once `have_distribution`
    bool have_distribution = false;
    if (pdf_out) {
        // pdf()'s expressions (ggx_reflection_pdf inline, its D kept for eval).
        const float p_specular = specular_probability(d, wo.z);
        float pdf_specular = 0.0f;
        if (half && !(glm::dot(wo, h) <= 0.0f)) {
            distribution = ggx_d(h, d[kAlpha]);
            have_distribution = true;
            pdf_specular = ggx_g1(wo, d[kAlpha]) * distribution / (4.0f * wo.z);
        }
        *pdf_out = p_specular * pdf_specular + (1.0f - p_specular) * cosine_hemisphere_pdf(wi.z);
    }
    // The product test also catches cosines so small that N.L N.V underflows to 0.
    const float cos_product = wo.z * wi.z;
    if (!(cos_product > 0.0f) || !half) return Color(0.0f);
    const Color base(d[kBaseColor], d[kBaseColor + 1], d[kBaseColor + 2]);
    const float metallic = d[kMetallic];
    const float alpha = d[kAlpha];
    // Every term is written symmetrically in wo and wi (V.H as the mean of V.H and L.H, which
    // are equal for the exact half vector; commuting products), so that reciprocity holds to
    // the last bit rather than to rounding.
    const float cos_vh = std::max(0.5f * (glm::dot(wo, h) + glm::dot(wi, h)), 0.0f);
    // specular_brdf = D G2 / (4 N.L N.V), the same microfacet layer for both blends.
    const float specular =
        d[kMapShare] > 0.0f ? filtered_specular(wo, wi, h, d[kAlpha], d[kAlphaPoint], d[kMapShare])
                            : (have_distribution ? distribution : ggx_d(h, alpha)) *
                                  ggx_g2_height_correlated(wo, wi, alpha) / (4.0f * cos_product);
    // fresnel_mix: the diffuse base takes what the Schlick-weighted layer does not reflect.
    const float f_dielectric = fresnel_schlick(d[kF0], cos_vh);
    const float shadowing =
        m_terminator == Terminator::None
            ? 1.0f
            : terminator_shadowing(m_terminator, vec3(d[kSmooth], d[kSmooth + 1], d[kSmooth + 2]),
                                   wi);
    const Color dielectric =
        (1.0f - f_dielectric) * kInvPi * shadowing * base + Color(f_dielectric * specular);
    // conductor_fresnel: Schlick with F0 = base colour.
    const Color metal = fresnel_schlick(base, cos_vh) * specular;
    return (1.0f - metallic) * dielectric + metallic * metal;
}

float GltfPbr::pdf(const BsdfInstance& b, const vec3& wo, const vec3& wi) const {
    if (wo.z <= 0.0f || wi.z <= 0.0f) return 0.0f;
    const float p_specular = specular_probability(b.data, wo.z);
    vec3 h;
    const float pdf_specular =
        reflection_half_vector(wo, wi, h) ? ggx_reflection_pdf(wo, h, b.data[kAlpha]) : 0.0f;
    return p_specular * pdf_specular + (1.0f - p_specular) * cosine_hemisphere_pdf(wi.z);
}

BsdfSample GltfPbr::sample(const BsdfInstance& b, const vec3& wo, float u_lobe,
                           const vec2& u) const {
    BsdfSample s;
    if (wo.z <= 0.0f) return s;
    const float p_specular = specular_probability(b.data, wo.z);
    vec3 wi;
    if (u_lobe < p_specular) {
        const vec3 h = ggx_sample_visible_normal(wo, b.data[kAlpha], u);
        wi = reflect_about(wo, h);
    } else {
        wi = sample_cosine_hemisphere(u);
    }
    // Reflections of wo about a visible normal can still point below the horizon.
    if (wi.z <= 0.0f) return s;
    wi = glm::normalize(wi);
    float pdf_value;
    const Color f = eval_pdf(b, wo, wi, &pdf_value);
    if (!(pdf_value > 0.0f)) return s;
    s.pdf = pdf_value;
    s.wi = wi;
    s.f = f;
    return s;
}

Color GltfPbr::emitted(const BsdfInstance& b, const vec3& wo) const {
    if (wo.z <= 0.0f) return Color(0.0f);
    return Color(b.data[kEmission], b.data[kEmission + 1], b.data[kEmission + 2]);
}

RELIEF_REGISTER_PLUGIN(GltfPbr);

}  // namespace relief
