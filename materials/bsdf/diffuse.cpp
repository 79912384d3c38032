// materials/bsdf/diffuse.cpp: the Lambertian BRDF, f = reflectance / pi.
//
// One-sided reflection in the shading frame: zero whenever wo or wi is below the shading
// horizon. Sampled with the cosine-weighted hemisphere, so that f cos / pdf = reflectance.
// With a `terminator` term, f is reflectance / pi times that term's shadowing of wi
// (renderer/shading/terminator.h), and f cos / pdf the reflectance times it.
#include "renderer/math/sampling.h"
#include "renderer/shading/plugin.h"
#include "renderer/shading/terminator.h"
#include "renderer/shading/texture_param.h"

namespace relief {

class Diffuse final : public BsdfPlugin {
  public:
    /// Name, summary and parameter schema.
    static PluginInfo info();
    /// Reads `reflectance`.
    explicit Diffuse(const Params& params)
        : m_reflectance(params.get_texture("reflectance")),
          m_terminator(read_terminator_param(params)),
          m_terminator_offset(params.get_bool("terminator_offset")) {}

    void setup(const ShadingPoint& sp, BsdfInstance& out) const override;
    bool reads_textures() const override { return m_reflectance.has_texture(); }
    bool offsets_shadow_origin() const override { return m_terminator_offset; }
    std::shared_ptr<const BsdfPlugin> with_terminator(Terminator t) const override {
        auto copy = std::make_shared<Diffuse>(*this);
        copy->m_terminator = t;
        return copy;
    }
    Color eval(const BsdfInstance& b, const vec3& wo, const vec3& wi) const override;
    float pdf(const BsdfInstance& b, const vec3& wo, const vec3& wi) const override;
    BsdfSample sample(const BsdfInstance& b, const vec3& wo, float u_lobe,
                      const vec2& u) const override;
    void sample_lanes(const BsdfInstance* const* b, const vec3* wo, const float* u_lobe,
                      const vec2* u, int n, BsdfSample* out) const override;
    void eval_lanes(const BsdfInstance* const* b, const vec3* wo, const vec3* wi, int n, Color* f,
                    float* pdfs) const override {
        // eval's and pdf's expressions, inline, lane by lane.
        for (int i = 0; i < n; ++i) {
            const bool above = !(wo[i].z <= 0.0f || wi[i].z <= 0.0f);
            f[i] = above ? reflectance(*b[i]) * (kInvPi * shadowing(*b[i], wi[i])) : Color(0.0f);
            if (pdfs) pdfs[i] = above ? cosine_hemisphere_pdf(wi[i].z) : 0.0f;
        }
    }

  private:
    // Instance layout: data[0..2] = reflectance (linear RGB, clamped to [0, 1]); with a
    // terminator term, data[3..5] = the smooth normal in the shading frame.
    static Color reflectance(const BsdfInstance& b) {
        return Color(b.data[0], b.data[1], b.data[2]);
    }
    /// sample() once its direction is warped (wi = sample_cosine_hemisphere(u)).
    BsdfSample sample_towards(const BsdfInstance& b, const vec3& wo, const vec3& wi) const {
        BsdfSample s;
        if (wo.z <= 0.0f || wi.z <= 0.0f) return s;
        s.wi = wi;
        s.f = reflectance(b) * (kInvPi * shadowing(b, wi));
        s.pdf = cosine_hemisphere_pdf(wi.z);
        return s;
    }
    float shadowing(const BsdfInstance& b, const vec3& wi) const {
        if (m_terminator == Terminator::None) return 1.0f;
        return terminator_shadowing(m_terminator, vec3(b.data[3], b.data[4], b.data[5]), wi);
    }

    TextureParam m_reflectance;
    Terminator m_terminator;
    bool m_terminator_offset;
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
    declare_terminator_param(info);
    declare_terminator_offset_param(info);
    return info;
}

void Diffuse::setup(const ShadingPoint& sp, BsdfInstance& out) const {
    const vec4 r = glm::clamp(eval_texture(m_reflectance, sp), vec4(0.0f), vec4(1.0f));
    out.data[0] = r.x;
    out.data[1] = r.y;
    out.data[2] = r.z;
    if (m_terminator != Terminator::None) {
        const vec3 n = local_smooth_normal(sp);
        out.data[3] = n.x;
        out.data[4] = n.y;
        out.data[5] = n.z;
    }
    out.albedo = Color(r);
    out.opacity = 1.0f;
}

Color Diffuse::eval(const BsdfInstance& b, const vec3& wo, const vec3& wi) const {
    if (wo.z <= 0.0f || wi.z <= 0.0f) return Color(0.0f);
    return reflectance(b) * (kInvPi * shadowing(b, wi));
}

float Diffuse::pdf(const BsdfInstance&, const vec3& wo, const vec3& wi) const {
    if (wo.z <= 0.0f || wi.z <= 0.0f) return 0.0f;
    return cosine_hemisphere_pdf(wi.z);
}

BsdfSample Diffuse::sample(const BsdfInstance& b, const vec3& wo, float, const vec2& u) const {
    return sample_towards(b, wo, sample_cosine_hemisphere(u));
}

void Diffuse::sample_lanes(const BsdfInstance* const* b, const vec3* wo, const float*,
                           const vec2* u, int n, BsdfSample* out) const {
    // The warps of all lanes in one fixed-width loop (vector code), then the rest lane by lane.
    vec2 lanes[kLanes];
    for (int i = 0; i < kLanes; ++i) lanes[i] = i < n ? u[i] : vec2(0.5f);
    float wi[3][kLanes];
    for (int i = 0; i < kLanes; ++i) {
        const vec3 w = sample_cosine_hemisphere(lanes[i]);
        for (int c = 0; c < 3; ++c) wi[c][i] = w[c];
    }
    for (int i = 0; i < n && i < kLanes; ++i)
        out[i] = sample_towards(*b[i], wo[i], vec3(wi[0][i], wi[1][i], wi[2][i]));
}

RELIEF_REGISTER_PLUGIN(Diffuse);

}  // namespace relief
