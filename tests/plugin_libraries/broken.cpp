// tests/plugin_libraries/broken.cpp: plugins that load and render but break what
// `relief plugins --check` holds them to, one fault each (tests/unit/plugin_library_test.cpp):
//  - energy_gain: a Lambertian BSDF reflecting 1.5 times its reflectance (1.35 at 0.9);
//  - wrong_sampler: samples the uniform hemisphere but claims the cosine density, in sample()
//    and pdf() alike (consistent, so only the chi-square test sees it);
//  - one_way: f(wo, wi) depends on wo alone (not reciprocal);
//  - lopsided: a detail technique whose shading normal has length 2 and that ignores its
//    `strength` (no identity at 0).
#include "renderer/shading/plugin_sdk.h"

namespace {

using namespace relief;

PluginInfo bsdf_info(const char* name, const char* summary) {
    PluginInfo info;
    info.name = name;
    info.kind = PluginKind::Bsdf;
    info.summary = summary;
    declare_param(info, "reflectance", ParamType::Rgb, nlohmann::json::array({0.8, 0.8, 0.8}), 0.0,
                  1.0, "Reflectance.");
    return info;
}

class BrokenBsdf : public BsdfPlugin {
  public:
    explicit BrokenBsdf(const Params& p) : m_reflectance(p.get_color("reflectance")) {}
    void setup(const ShadingPoint&, BsdfInstance& out) const override {
        out.albedo = m_reflectance;
    }
    float pdf(const BsdfInstance&, const vec3& wo, const vec3& wi) const override {
        return wo.z > 0.0f && wi.z > 0.0f ? cosine_hemisphere_pdf(wi.z) : 0.0f;
    }
    BsdfSample sample(const BsdfInstance& b, const vec3& wo, float, const vec2& u) const override {
        BsdfSample s;
        const vec3 wi = sample_cosine_hemisphere(u);
        if (wo.z <= 0.0f || wi.z <= 0.0f) return s;
        s.wi = wi;
        s.f = eval(b, wo, wi);
        s.pdf = pdf(b, wo, wi);
        return s;
    }

  protected:
    Color m_reflectance;
};

class EnergyGain final : public BrokenBsdf {
  public:
    using BrokenBsdf::BrokenBsdf;
    static PluginInfo info() { return bsdf_info("energy_gain", "Reflects more than it receives"); }
    Color eval(const BsdfInstance&, const vec3& wo, const vec3& wi) const override {
        return wo.z > 0.0f && wi.z > 0.0f ? m_reflectance * (1.5f * kInvPi) : Color(0.0f);
    }
};

class WrongSampler final : public BrokenBsdf {
  public:
    using BrokenBsdf::BrokenBsdf;
    static PluginInfo info() {
        return bsdf_info("wrong_sampler", "Samples another density than it claims");
    }
    Color eval(const BsdfInstance&, const vec3& wo, const vec3& wi) const override {
        return wo.z > 0.0f && wi.z > 0.0f ? m_reflectance * kInvPi : Color(0.0f);
    }
    BsdfSample sample(const BsdfInstance& b, const vec3& wo, float, const vec2& u) const override {
        BsdfSample s;
        const float z = u.x, r = std::sqrt(std::max(0.0f, 1.0f - z * z)), phi = 2.0f * kPi * u.y;
        const vec3 wi(r * std::cos(phi), r * std::sin(phi), z);  // uniform, not cosine
        if (wo.z <= 0.0f || wi.z <= 0.0f) return s;
        s.wi = wi;
        s.f = eval(b, wo, wi);
        s.pdf = pdf(b, wo, wi);
        return s;
    }
};

class OneWay final : public BrokenBsdf {
  public:
    using BrokenBsdf::BrokenBsdf;
    static PluginInfo info() { return bsdf_info("one_way", "Not reciprocal"); }
    Color eval(const BsdfInstance&, const vec3& wo, const vec3& wi) const override {
        return wo.z > 0.0f && wi.z > 0.0f ? m_reflectance * (kInvPi * (0.5f + 0.5f * wo.z))
                                          : Color(0.0f);
    }
};

class Lopsided final : public DetailPlugin {
  public:
    explicit Lopsided(const Params&) {}
    static PluginInfo info() {
        PluginInfo info;
        info.name = "lopsided";
        info.kind = PluginKind::Detail;
        info.summary = "A shading normal of length 2, whatever its strength";
        info.detail_mode = "normal";
        info.identity_param = "strength";
        declare_param(info, "strength", ParamType::Float, 1.0, 0.0, 10.0, "Ignored.");
        return info;
    }
    void apply(ShadingPoint& sp) const override {
        sp.n_shading = 2.0f * glm::normalize(sp.n_shading + vec3(0.2f, 0.0f, 0.0f));
    }
    const char* mode() const override { return "normal"; }
};

RELIEF_REGISTER_PLUGIN(EnergyGain);
RELIEF_REGISTER_PLUGIN(WrongSampler);
RELIEF_REGISTER_PLUGIN(OneWay);
RELIEF_REGISTER_PLUGIN(Lopsided);

}  // namespace
