// examples/ripple/ripple.cpp: a detail plugin library built outside Relief's tree. It defines a
// procedural height, ripples spreading from a point of the uv square,
//
//   h(uv) = 0.5 + 0.5 exp(-decay r^2) cos(2 pi rings r),   r = |uv - center|,
//
// with its exact derivatives, and hands it to Relief's own height techniques (HeightSource with
// a HeightFunction, height_detail.h): the one plugin renders as a bump map, parallax, POM or true
// displacement (`technique`, and every `--detail` mode through as_mode), so that all of them see
// the same surface, as they do for Relief's built-in heights.
#include "renderer/shading/plugin_sdk.h"

namespace {

using namespace relief;

class RippleHeight final : public HeightFunction {
  public:
    RippleHeight(vec2 center, float rings, float decay)
        : m_center(center), m_omega(2.0f * kPi * rings), m_decay(decay) {}
    HeightSample eval(vec2 uv) const override {
        const vec2 d = uv - m_center;
        const float r2 = glm::dot(d, d), r = std::sqrt(r2);
        const float envelope = std::exp(-m_decay * r2);
        const float c = std::cos(m_omega * r), s = std::sin(m_omega * r);
        // dh/dr = -0.5 e (2 decay r cos + omega sin); dr/duv = d / r. The omega sin / r term
        // tends to omega^2 at the centre, where it is smooth (d -> 0).
        const float sinc = r > 1e-6f ? s / r : m_omega;
        const float dh_dr_over_r = -0.5f * envelope * (2.0f * m_decay * c + m_omega * sinc);
        return {0.5f + 0.5f * envelope * c, dh_dr_over_r * d.x, dh_dr_over_r * d.y};
    }

  private:
    vec2 m_center;
    float m_omega, m_decay;
};

class Ripple final : public DetailPlugin {
  public:
    explicit Ripple(const Params& p) {
        const vec3 c = p.get_vec3("center");
        m_height = std::make_shared<HeightSource>(
            std::make_shared<RippleHeight>(vec2(c.x, c.y), p.get_float("rings"),
                                           p.get_float("decay")),
            p.get_float("scale"), p.get_float("midlevel"), p.get_int("uv"));
        m_technique = height_as_mode(m_height, p.get_string("technique"));
        if (!m_technique) throw ParamError("technique", "no technique for this height");
    }

    static PluginInfo info() {
        PluginInfo info;
        info.name = "ripple";
        info.kind = PluginKind::Detail;
        info.summary =
            "Procedural ripples as a height, through Relief's bump, parallax, POM or "
            "displacement (an example plugin library)";
        info.needs.height = true;
        info.detail_mode = "bump parallax pom displacement";
        declare_param(info, "technique", ParamType::Enum, "bump", 0, 0,
                      "How the height becomes detail: `bump`, `parallax` (offset limiting), `pom` "
                      "or `displacement`, each with its built-in plugin's defaults.",
                      {"bump", "parallax", "pom", "displacement"});
        declare_param(info, "center", ParamType::Vec3, nlohmann::json::array({0.5, 0.5, 0.0}),
                      -10.0, 10.0, "Where the ripples start, in uv (the third value is unused).");
        declare_param(info, "rings", ParamType::Float, 6.0, 0.0, 1000.0,
                      "Wave crests per uv unit of distance.");
        declare_param(info, "decay", ParamType::Float, 4.0, 0.0, 1e4,
                      "The amplitude falls as exp(-decay r^2) with the distance r in uv.");
        declare_param(info, "scale", ParamType::Float, 0.02, 0.0, 1e6,
                      "Relief depth D in world units: the surface is at P + (h - midlevel) D N.");
        declare_param(info, "midlevel", ParamType::Float, 0.5, 0.0, 1.0,
                      "The height that lies on the base surface.");
        declare_param(info, "uv", ParamType::Int, 0, 0, 7, "The uv set the ripples follow.");
        return info;
    }

    // Everything is the technique's; this plugin only chose the height.
    void apply(ShadingPoint& sp) const override { m_technique->apply(sp); }
    const char* mode() const override { return m_technique->mode(); }
    int tangent_uv_set() const override { return m_technique->tangent_uv_set(); }
    std::shared_ptr<const DetailPlugin> as_mode(const std::string& mode) const override {
        return height_as_mode(m_height, mode);
    }
    const DisplacementSpec* displacement() const override { return m_technique->displacement(); }
    bool moves_point() const override { return m_technique->moves_point(); }
    float shell_transmission(const ShadingPoint& sp, const vec3& wi, vec3& exit) const override {
        return m_technique->shell_transmission(sp, wi, exit);
    }
    bool shell_bounce(ShadingPoint& sp, const vec3& wi, vec3& exit) const override {
        return m_technique->shell_bounce(sp, wi, exit);
    }

  private:
    std::shared_ptr<const HeightSource> m_height;
    std::shared_ptr<const DetailPlugin> m_technique;
};

RELIEF_REGISTER_PLUGIN(Ripple);

}  // namespace
