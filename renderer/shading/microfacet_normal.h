// renderer/shading/microfacet_normal.h: microfacet-based normal mapping (Schüssler, Heitz,
// Hanika & Dachsbacher 2017, "Microfacet-based normal mapping for robust Monte Carlo path
// tracing"), the `microfacet` normal policy: a BSDF around the material's own.
//
// A mapped normal wp is not used as the shading normal. The surface is instead a microsurface
// of two facets per point: one of normal wp, on which the material's BSDF scatters, and a
// vertical "tangent" facet of normal wt = -(wp's part along the surface), a perfect mirror, so
// that the two facets' projected areas add up to the flat surface's (the unperturbed normal is
// the local +z). Light then never meets a facet from behind: there are no black fringes, and
// the facets' mutual shadowing is part of the model instead of an ad-hoc fix.
//
// In the local frame of the unperturbed normal, with a_p(w) = <w, wp>+ / wp.z and
// a_t(w) = <w, wt>+ sin(wp) / wp.z the facets' projected areas, lambda_p = a_p / (a_p + a_t)
// the probability that a ray from w meets the wp facet first (lambda_t = 1 - lambda_p),
// G1(w) = min(1, w.z / a_p(w)) the fraction of the wp facet that w sees past the walls, r the
// mirror reflection in the tangent facet and f_p the material's BSDF on the wp facet, the
// paths of one scattering on wp, with at most one mirror reflection before or after, give
//
//   f1(wo, wi) = wp.z [f_p(wo, wi) lambda_p(wo) lambda_p(wi)
//                      + f_p(r(wo), wi) lambda_t(wo) lambda_p(wi)
//                      + f_p(wo, r(wi)) lambda_p(wo) lambda_t(wi)],
//
// reciprocal when f_p is (the derivation balances the light each facet receives and shows
// against the flat surface's projected area). Paths that meet wp twice or more are not in f1:
// for a white Lambertian wp its albedo A(w) is below 1 (cos(wp) at normal incidence). They are
// restored by a reciprocal compensation lobe (Kulla & Conty 2017),
//
//   f_ms(wo, wi) = albedo (1 - A(wo)) (1 - A(wi)) / (pi (1 - A_avg)),
//
// with A tabulated once per process for a white Lambertian wp (over the tilt, cos and azimuth
// of w) and A_avg its cosine-weighted mean: a white furnace then reflects exactly 1 (up to the
// table's interpolation), and the material's albedo (its reflectance or base colour) scales
// what the lobe gives back.
//
// Sampling follows the microsurface: with probability 1 - A(wo) the compensation lobe (cosine
// weighted), else wo meets wp (probability lambda_p(wo)) or the mirror and then wp, the material
// samples a direction d there, and d leaves (probability G1(d)), is mirrored once by the wall
// when wo met wp first, or is lost. pdf() is that walk's exact density.
#pragma once

#include "renderer/shading/plugin.h"

namespace relief {

class MicrofacetNormalMapping final : public BsdfPlugin {
  public:
    /// The steepest facet the model accepts: a mapped normal tilted further from the
    /// unperturbed one is brought back to this tilt (its wp.z would make the walls unbounded).
    static constexpr float kMaxTiltDegrees = 85.0f;

    MicrofacetNormalMapping() = default;
    /// Wraps `inner` (not owned) for a mapped normal `wp`, a unit vector in the local frame of
    /// the unperturbed normal (+z).
    void reset(const BsdfPlugin* inner, const vec3& wp);
    const vec3& facet_normal() const { return m_wp; }

    void setup(const ShadingPoint& sp, BsdfInstance& out) const override {
        m_inner->setup(sp, out);
    }
    Color eval(const BsdfInstance& b, const vec3& wo, const vec3& wi) const override;
    float pdf(const BsdfInstance& b, const vec3& wo, const vec3& wi) const override;
    BsdfSample sample(const BsdfInstance& b, const vec3& wo, float u_lobe,
                      const vec2& u) const override;
    Color emitted(const BsdfInstance& b, const vec3& wo) const override {
        return m_inner->emitted(b, wo);
    }
    bool offsets_shadow_origin() const override { return m_inner->offsets_shadow_origin(); }

    /// The directional albedo A(w) of f1 for a white Lambertian facet of this tilt (the table),
    /// and its cosine-weighted mean.
    float white_albedo(const vec3& w) const;
    float white_albedo_mean() const { return m_albedo_mean; }

  private:
    float lambda_p(const vec3& w) const;
    float g1(const vec3& w) const;
    vec3 mirror(const vec3& w) const { return w - 2.0f * glm::dot(w, m_wt) * m_wt; }
    float walk_pdf(const BsdfInstance& b, const vec3& wo, const vec3& wi) const;
    Color f_facet(const BsdfInstance& b, const vec3& wo, const vec3& wi) const {
        return m_inner->eval(b, m_frame.to_local(wo), m_frame.to_local(wi));
    }
    float pdf_facet(const BsdfInstance& b, const vec3& wo, const vec3& wi) const {
        return m_inner->pdf(b, m_frame.to_local(wo), m_frame.to_local(wi));
    }

    const BsdfPlugin* m_inner = nullptr;
    vec3 m_wp{0, 0, 1}, m_wt{1, 0, 0};
    float m_sin = 0.0f;          ///< sin of the tilt
    bool m_flat = true;          ///< wp = +z: the inner BSDF as is
    Frame m_frame;               ///< around wp
    float m_tilt_index = 0.0f;   ///< the tilt's place in the albedo table
    float m_albedo_mean = 1.0f;  ///< A_avg at this tilt
};

}  // namespace relief
