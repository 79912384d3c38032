// examples/oren_nayar/oren_nayar.cpp: a BSDF plugin library built outside Relief's tree against
// the installed package (find_package(Relief), Relief::plugin_sdk). Oren and Nayar's rough
// diffuse reflection ("Generalization of Lambert's Reflectance Model", SIGGRAPH 1994), in the
// qualitative form of their section 4.4:
//
//   f(wo, wi) = rho / pi (A + B max(0, cos(phi_i - phi_o)) sin(alpha) tan(beta))
//   A = 1 - 0.5 s^2 / (s^2 + 0.33),  B = 0.45 s^2 / (s^2 + 0.09)
//   alpha = max(theta_i, theta_o),   beta = min(theta_i, theta_o)
//
// with s the standard deviation of the facet slope angle (radians). s = 0 is Lambert. Sampled
// by the cosine-weighted hemisphere, as Lambert is. `relief plugins --check oren_nayar` runs the
// conformance checks every BSDF gets.
#include "renderer/shading/plugin_sdk.h"

namespace {

using namespace relief;

class OrenNayar final : public BsdfPlugin {
  public:
    explicit OrenNayar(const Params& p) : m_reflectance(p.get_texture("reflectance")) {
        const float s = glm::radians(p.get_float("sigma"));
        const float s2 = s * s;
        m_a = 1.0f - 0.5f * s2 / (s2 + 0.33f);
        m_b = 0.45f * s2 / (s2 + 0.09f);
    }

    static PluginInfo info() {
        PluginInfo info;
        info.name = "oren_nayar";
        info.kind = PluginKind::Bsdf;
        info.summary = "Oren-Nayar rough diffuse reflection (an example plugin library)";
        ParamSpec reflectance;
        reflectance.name = "reflectance";
        reflectance.type = ParamType::ColorTexture;
        reflectance.default_value = nlohmann::json::array({0.8, 0.8, 0.8});
        reflectance.min = 0.0;
        reflectance.max = 1.0;
        reflectance.srgb = true;
        reflectance.doc = "Diffuse reflectance rho, linear RGB; textures are sRGB-decoded.";
        info.params.push_back(reflectance);
        declare_param(info, "sigma", ParamType::Float, 20.0, 0.0, 90.0,
                      "Roughness: the standard deviation of the facets' slope angle, in degrees "
                      "(0 is Lambert).");
        return info;
    }

    void setup(const ShadingPoint& sp, BsdfInstance& out) const override {
        const vec4 r = glm::clamp(eval_texture(m_reflectance, sp), vec4(0.0f), vec4(1.0f));
        out.data[0] = r.x;
        out.data[1] = r.y;
        out.data[2] = r.z;
        out.albedo = Color(r);
        out.opacity = 1.0f;
    }
    bool reads_textures() const override { return m_reflectance.has_texture(); }

    Color eval(const BsdfInstance& b, const vec3& wo, const vec3& wi) const override {
        if (wo.z <= 0.0f || wi.z <= 0.0f) return Color(0.0f);
        const float sin_o = std::sqrt(std::max(0.0f, 1.0f - wo.z * wo.z));
        const float sin_i = std::sqrt(std::max(0.0f, 1.0f - wi.z * wi.z));
        // cos(phi_i - phi_o) from the directions' projections onto the tangent plane.
        float cos_dphi = 0.0f;
        if (sin_o > 1e-4f && sin_i > 1e-4f)
            cos_dphi = std::max(0.0f, (wi.x * wo.x + wi.y * wo.y) / (sin_i * sin_o));
        // sin(alpha) tan(beta): alpha the larger polar angle, beta the smaller.
        float sin_alpha, tan_beta;
        if (wi.z < wo.z) {  // theta_i > theta_o
            sin_alpha = sin_i;
            tan_beta = sin_o / wo.z;
        } else {
            sin_alpha = sin_o;
            tan_beta = sin_i / wi.z;
        }
        const float k = m_a + m_b * cos_dphi * sin_alpha * tan_beta;
        return Color(b.data[0], b.data[1], b.data[2]) * (kInvPi * k);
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
        s.f = eval(b, wo, wi);
        s.pdf = cosine_hemisphere_pdf(wi.z);
        return s;
    }

  private:
    TextureParam m_reflectance;
    float m_a = 1.0f, m_b = 0.0f;
};

RELIEF_REGISTER_PLUGIN(OrenNayar);

}  // namespace
