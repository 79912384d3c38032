// materials/detail/bump_map.cpp: bump mapping from the material's height field.
//
// The bumped surface is P' = P + d N with d = (h - midlevel) D (renderer/shading/height_source.h).
// Its tangents are dP'/du = dP/du + (dd/du) N and dP'/dv = dP/dv + (dd/dv) N (the d dN/du term is
// dropped: Relief's meshes give no dN/du, and it vanishes on flat faces), and the shading normal
// is N' = normalize(cross(dP'/du, dP'/dv)) on the side of N (pbrt-v4 BumpMap). dP/du and dP/dv
// are the triangle's own, so skewed and non-orthogonal uvs are exact; N is the current shading
// normal and dP/du, dP/dv are projected into its tangent plane, so a bump stacks on a normal
// map. dd/du and dd/dv are exact for procedural heights; for images they are forward
// central differences over the pixel footprint (ray differentials, half the sum of |du/dx| and
// |du/dy| as pbrt-v4 takes for its forward differences, at least a quarter texel) on the B-spline
// reconstruction, or the B-spline's own derivatives with `step: analytic`.
//
// `step: cycles` is Blender 3.4's Bump node instead, for like-with-like comparisons: forward
// differences of the bilinearly interpolated height over a whole pixel's width at the hit
// (the camera ray's compact differential times its length, not projected onto the surface),
// along two orthonormal tangent directions that Cycles fixes in its world frame, and its
// normal formula normalize(|det| N - D sign(det) (dh_x R_x + dh_y R_y)).
#include "materials/detail/height_detail.h"
#include "renderer/shading/tangent_frame.h"

namespace relief {

/// The `normal` technique for a material that carries only a height: the normal map that
/// height2normal would bake for this surface (tangent-space slopes D dh/du / |dP/du| and
/// D dh/dv / |dP/dv|, the local world size of a uv unit), rotated out by the per-hit MikkTSpace
/// frame like any normal map. It differs from the bump where a tangent frame cannot express
/// the surface (skewed uvs), as a real normal map would.
class HeightNormalMap final : public DetailPlugin {
  public:
    HeightNormalMap(std::shared_ptr<const HeightSource> height, float strength)
        : m_height(std::move(height)), m_strength(strength) {}
    const char* mode() const override { return "normal"; }
    int tangent_uv_set() const override { return m_height->uv_set(); }
    void apply(ShadingPoint& sp) const override {
        if (m_height->is_constant()) return;
        const HeightSample s = m_height->eval(sp.uv[0]);
        if (s.dh_du == 0.0f && s.dh_dv == 0.0f) return;
        const vec2 extent(glm::length(sp.dpdu), glm::length(sp.dpdv));
        if (!(extent.x > 0.0f && extent.y > 0.0f)) return;
        const vec3 c =
            tangent_normal_from_gradient(s.dh_du, s.dh_dv, m_height->scale() * m_strength, extent);
        vec3 mapped;
        if (tangent_normal_to_world(sp, c, mapped)) sp.n_shading = mapped;
    }

  private:
    std::shared_ptr<const HeightSource> m_height;
    float m_strength;
};

class BumpMap final : public DetailPlugin {
  public:
    static PluginInfo info();
    explicit BumpMap(const Params& params);
    BumpMap(std::shared_ptr<const HeightSource> height, float strength, bool footprint)
        : m_height(std::move(height)),
          m_step(footprint ? Step::Footprint : Step::Analytic),
          m_strength(strength) {}
    void apply(ShadingPoint& sp) const override;
    const char* mode() const override { return "bump"; }
    /// Tangents too: `--detail normal` turns this height into a tangent-space normal map.
    int tangent_uv_set() const override { return m_height->uv_set(); }
    std::shared_ptr<const DetailPlugin> as_mode(const std::string& mode) const override {
        return mode == "bump" ? nullptr : height_as_mode(m_height, mode, m_strength);
    }

  private:
    std::shared_ptr<const HeightSource> m_height;
    enum class Step { Footprint, Analytic, Cycles };
    /// Blender 3.4's Bump node (step: cycles); false when it cannot run here (no pixel width:
    /// rays without differentials), and the footprint step runs instead.
    bool apply_cycles(ShadingPoint& sp) const;
    Step m_step = Step::Footprint;
    float m_strength = 1.0f;
};

PluginInfo BumpMap::info() {
    PluginInfo info;
    info.name = "bump_map";
    info.kind = PluginKind::Detail;
    info.summary =
        "Shading normal from the gradient of a height field (image or procedural), in "
        "world units, through the surface's dP/du and dP/dv";
    info.detail_mode = "bump";
    info.identity_param = "strength";
    info.needs.height = true;
    HeightSource::declare(info);
    declare_param(info, "step", ParamType::Enum, "auto", 0, 0,
                  "How the height's derivatives are taken: `footprint` (central differences over "
                  "the pixel footprint from ray differentials, pbrt-v4's step), `analytic` (exact "
                  "for patterns, B-spline derivatives for images), `auto` (analytic for patterns, "
                  "footprint for images), `cycles` (Blender 3.4's Bump node: forward differences "
                  "of the bilinear height over a whole pixel's width, for comparisons with "
                  "Cycles).",
                  {"auto", "footprint", "analytic", "cycles"});
    declare_param(info, "strength", ParamType::Float, 1.0, 0.0, 100.0,
                  "Multiplies the height's slopes (1 = the relief of depth `scale`).");
    return info;
}

BumpMap::BumpMap(const Params& params)
    : m_height(std::make_shared<HeightSource>(params)), m_strength(params.get_float("strength")) {
    const std::string step = params.get_string("step");
    m_step = step == "cycles"                                                  ? Step::Cycles
             : step == "footprint" || (step == "auto" && m_height->is_image()) ? Step::Footprint
                                                                               : Step::Analytic;
    if (m_height->uv_set() != 0)
        throw ParamError("height", "bump_map reads uv set 0 only (dP/du is that set's)");
}

bool BumpMap::apply_cycles(ShadingPoint& sp) const {
    const float width = sp.pixel_width;
    if (!(width > 0.0f)) return false;
    const vec3 n = sp.n_shading, ng = sp.n_geometric;
    // The steps: Cycles' make_orthonormals(Ng), a = normalize(cross((1, 1, 1), Ng)) in Blender's
    // world, whose (1, 1, 1) is (1, 1, -1) here (Relief's (x, y, z) is Blender's (x, -z, y)).
    vec3 a = glm::cross(vec3(1.0f, 1.0f, -1.0f), ng);
    if (!(glm::dot(a, a) > 1e-12f)) a = glm::cross(vec3(-1.0f, 1.0f, -1.0f), ng);
    a = glm::normalize(a);
    const vec3 dx = width * a, dy = width * glm::cross(ng, a);
    const vec2 uv = sp.uv[0];
    const float hc = m_height->height_bilinear(uv);
    const float hx = m_height->height_bilinear(uv + solve_uv_differential(sp.dpdu, sp.dpdv, dx));
    const float hy = m_height->height_bilinear(uv + solve_uv_differential(sp.dpdu, sp.dpdv, dy));
    const vec3 rx = glm::cross(dy, n), ry = glm::cross(n, dx);
    const float det = glm::dot(dx, rx);
    const vec3 gradient = (hx - hc) * rx + (hy - hc) * ry;
    const float distance = m_height->scale() * m_strength;
    const vec3 bumped = std::abs(det) * n - distance * (det < 0.0f ? -1.0f : 1.0f) * gradient;
    const float len = glm::length(bumped);
    if (len > 0.0f && std::isfinite(len)) sp.n_shading = bumped / len;
    return true;
}

void BumpMap::apply(ShadingPoint& sp) const {
    if (m_height->is_constant() || m_strength == 0.0f) return;
    if (m_step == Step::Cycles && apply_cycles(sp)) return;
    const vec2 uv = sp.uv[0];
    HeightSample s;
    if (m_step != Step::Analytic) {
        const vec2 texel = m_height->texel_size();
        float du = 0.5f * (std::abs(sp.duv_dx[0].x) + std::abs(sp.duv_dy[0].x));
        float dv = 0.5f * (std::abs(sp.duv_dx[0].y) + std::abs(sp.duv_dy[0].y));
        // No footprint (point filtering, secondary rays): the smallest step, a quarter texel,
        // close to the B-spline's own derivative.
        du = std::max(du, 0.25f * texel.x);
        dv = std::max(dv, 0.25f * texel.y);
        s = m_height->eval_differences(uv, du, dv);
    } else {
        s = m_height->eval(uv);
    }
    const float k = m_height->scale() * m_strength;
    const float dd_du = k * s.dh_du, dd_dv = k * s.dh_dv;
    if (dd_du == 0.0f && dd_dv == 0.0f) return;  // flat here: exactly the unbumped normal
    const vec3 n = sp.n_shading;
    const vec3 tu = sp.dpdu - glm::dot(sp.dpdu, n) * n;
    const vec3 tv = sp.dpdv - glm::dot(sp.dpdv, n) * n;
    vec3 bumped = glm::cross(tu + dd_du * n, tv + dd_dv * n);
    // cross(dP/du, dP/dv) points along -N where the uvs are mirrored; keep N's side.
    if (glm::dot(glm::cross(tu, tv), n) < 0.0f) bumped = -bumped;
    const float len = glm::length(bumped);
    if (len > 0.0f && std::isfinite(len)) sp.n_shading = bumped / len;
}

RELIEF_REGISTER_PLUGIN(BumpMap);

std::shared_ptr<const DetailPlugin> make_bump_detail(std::shared_ptr<const HeightSource> height,
                                                     float strength, bool footprint) {
    return std::make_shared<BumpMap>(std::move(height), strength, footprint);
}

std::shared_ptr<const DetailPlugin> make_height_normal_detail(
    std::shared_ptr<const HeightSource> height, float strength) {
    return std::make_shared<HeightNormalMap>(std::move(height), strength);
}

}  // namespace relief
