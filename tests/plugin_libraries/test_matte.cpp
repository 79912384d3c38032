// tests/plugin_libraries/test_matte.cpp: a Lambertian BSDF built as a plugin library with the
// SDK, with diffuse's maths (a constant reflectance), so that a scene rendered with it and with
// `diffuse` gives one image (tests/unit/plugin_library_test.cpp).
#include "renderer/math/sampling.h"
#include "renderer/shading/plugin_sdk.h"

namespace {

using namespace relief;

class TestMatte final : public BsdfPlugin {
  public:
    explicit TestMatte(const Params& p) : m_reflectance(p.get_color("reflectance")) {}
    static PluginInfo info() {
        PluginInfo info;
        info.name = "test_matte";
        info.kind = PluginKind::Bsdf;
        info.summary = "A test plugin library's Lambertian BSDF";
        declare_param(info, "reflectance", ParamType::Rgb, nlohmann::json::array({0.8, 0.8, 0.8}),
                      0.0, 1.0, "Hemispherical reflectance, linear RGB.");
        return info;
    }
    void setup(const ShadingPoint&, BsdfInstance& out) const override {
        out.albedo = m_reflectance;
        out.opacity = 1.0f;
    }
    bool reads_textures() const override { return false; }
    Color eval(const BsdfInstance&, const vec3& wo, const vec3& wi) const override {
        if (wo.z <= 0.0f || wi.z <= 0.0f) return Color(0.0f);
        return m_reflectance * kInvPi;
    }
    float pdf(const BsdfInstance&, const vec3& wo, const vec3& wi) const override {
        if (wo.z <= 0.0f || wi.z <= 0.0f) return 0.0f;
        return cosine_hemisphere_pdf(wi.z);
    }
    BsdfSample sample(const BsdfInstance& b, const vec3& wo, float, const vec2& u) const override {
        BsdfSample s;
        const vec3 wi = sample_cosine_hemisphere(u);
        if (wo.z <= 0.0f || wi.z <= 0.0f) return s;
        s.wi = wi;
        s.f = eval(b, wo, s.wi);
        s.pdf = pdf(b, wo, s.wi);
        return s;
    }

  private:
    Color m_reflectance;
};

RELIEF_REGISTER_PLUGIN(TestMatte);

}  // namespace
