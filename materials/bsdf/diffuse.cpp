// materials/bsdf/diffuse.cpp: the Lambertian BRDF, f = reflectance / pi.
//
// One-sided reflection in the shading frame: zero whenever wo or wi is below the shading
// horizon. Sampled with the cosine-weighted hemisphere, so that f cos / pdf = reflectance.
#include "renderer/math/sampling.h"
#include "renderer/shading/plugin.h"
#include "renderer/shading/texture_param.h"

namespace relief {

class Diffuse final : public BsdfPlugin {
  public:
    /// Name, summary and parameter schema.
    static PluginInfo info();
    /// Reads `reflectance`.
    explicit Diffuse(const Params& params) : m_reflectance(params.get_texture("reflectance")) {}

    void setup(const ShadingPoint& sp, BsdfInstance& out) const override;
    bool reads_textures() const override { return m_reflectance.has_texture(); }
    bool lambertian() const override { return true; }
    Color eval(const BsdfInstance& b, const vec3& wo, const vec3& wi) const override;
    float pdf(const BsdfInstance& b, const vec3& wo, const vec3& wi) const override;
    BsdfSample sample(const BsdfInstance& b, const vec3& wo, float u_lobe,
                      const vec2& u) const override;

  private:
    // Instance layout: data[0..2] = reflectance (linear RGB, clamped to [0, 1]).
    static Color reflectance(const BsdfInstance& b) {
        return Color(b.data[0], b.data[1], b.data[2]);
    }

    TextureParam m_reflectance;
};

PluginInfo Diffuse::info() {
    PluginInfo info;
    info.name = "diffuse";
    info.kind = PluginKind::Bsdf;
    info.summary = "Lambertian (ideal diffuse) reflection";
    ParamSpec reflectance;
    reflectance.name = "reflectance";
    reflectance.type = ParamType::ColorTexture;
    reflectance.default_value = nlohmann::json::array({0.8, 0.8, 0.8});
    reflectance.min = 0.0;
    reflectance.max = 1.0;
    reflectance.srgb = true;
    reflectance.doc =
        "Hemispherical reflectance (albedo), linear RGB; textures are sRGB-decoded by default. "
        "The BRDF is reflectance / pi.";
    info.params.push_back(reflectance);
    return info;
}

void Diffuse::setup(const ShadingPoint& sp, BsdfInstance& out) const {
    const vec4 r = glm::clamp(eval_texture(m_reflectance, sp), vec4(0.0f), vec4(1.0f));
    out.data[0] = r.x;
    out.data[1] = r.y;
    out.data[2] = r.z;
    out.albedo = Color(r);
    out.opacity = 1.0f;
}

Color Diffuse::eval(const BsdfInstance& b, const vec3& wo, const vec3& wi) const {
    if (wo.z <= 0.0f || wi.z <= 0.0f) return Color(0.0f);
    return reflectance(b) * kInvPi;
}

float Diffuse::pdf(const BsdfInstance&, const vec3& wo, const vec3& wi) const {
    if (wo.z <= 0.0f || wi.z <= 0.0f) return 0.0f;
    return cosine_hemisphere_pdf(wi.z);
}

BsdfSample Diffuse::sample(const BsdfInstance& b, const vec3& wo, float, const vec2& u) const {
    BsdfSample s;
    if (wo.z <= 0.0f) return s;
    const vec3 wi = sample_cosine_hemisphere(u);
    if (wi.z <= 0.0f) return s;
    s.wi = wi;
    s.f = reflectance(b) * kInvPi;
    s.pdf = cosine_hemisphere_pdf(wi.z);
    return s;
}

RELIEF_REGISTER_PLUGIN(Diffuse);

}  // namespace relief
