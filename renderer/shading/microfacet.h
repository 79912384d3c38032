// renderer/shading/microfacet.h: the GGX (Trowbridge-Reitz) microfacet distribution, its Smith
// masking-shadowing terms, visible-normal sampling and Schlick's Fresnel approximation.
//
// Everything works in the local shading frame (z = normal) and is isotropic. Directions point
// away from the surface and are unit length; `h` is a unit microfacet normal.
//
// References:
//  - Trowbridge and Reitz 1975; Walter, Marschner, Li, Torrance, "Microfacet Models for
//    Refraction through Rough Surfaces", EGSR 2007 (GGX: eq. 33 for D, eq. 34 for G1).
//  - Heitz, "Understanding the Masking-Shadowing Function in Microfacet-Based BRDFs", JCGT 3(2),
//    2014 (the Smith Lambda of GGX; the separable and the height-correlated masking-shadowing
//    functions).
//  - Heitz, "Sampling the GGX Distribution of Visible Normals", JCGT 7(4), 2018 (the sampling
//    routine, listing 1, and the visible-normal pdf D_wo(h), eq. 1).
//  - Schlick, "An Inexpensive BRDF Model for Physically-based Rendering", CGF 13(3), 1994.
#pragma once

#include "renderer/math/math.h"

namespace relief {

/// Smallest GGX alpha used. alpha = 0 is a mirror (a delta distribution) that D cannot
/// represent: D(n) = 1 / (pi alpha^2) overflows and the reflected lobe becomes narrower than
/// float precision of the half vector. Clamping at 1e-3 keeps D <= ~3.2e5 and every term finite;
/// such a surface is visually a mirror.
inline constexpr float kMinGgxAlpha = 1e-3f;

/// GGX alpha from glTF perceptual roughness: alpha = roughness^2 (glTF 2.0, Appendix B),
/// clamped below at kMinGgxAlpha.
inline float ggx_alpha_from_roughness(float roughness) {
    return std::max(sqr(std::clamp(roughness, 0.0f, 1.0f)), kMinGgxAlpha);
}

/// GGX alpha widened by the slope variance of a filtered normal map (per axis, in the
/// normal's tangent plane): alpha'^2 = alpha^2 + 2 variance, capped at 1. The sum is exact for
/// Beckmann lobes, whose slopes have variance alpha^2 / 2 per axis and convolve with the map's
/// (Toksvig 2005; Olano and Baker 2010, "LEAN mapping", section 3); GGX, whose slope variance
/// is unbounded, takes the same mapping as engines do.
inline float ggx_alpha_with_slope_variance(float alpha, float variance) {
    if (!(variance > 0.0f)) return alpha;
    return std::min(1.0f, std::sqrt(alpha * alpha + 2.0f * variance));
}

/// GGX normal distribution D(h) (Walter et al. 2007, eq. 33), written as
/// alpha^2 / (pi (alpha^2 cos^2 + sin^2)^2) with sin^2 = hx^2 + hy^2, which avoids the
/// cancellation of 1 - cos^2 for near-normal h at small alpha. Zero for h.z <= 0.
inline float ggx_d(const vec3& h, float alpha) {
    if (h.z <= 0.0f) return 0.0f;
    const float a2 = alpha * alpha;
    const float denom = a2 * h.z * h.z + h.x * h.x + h.y * h.y;
    return a2 / (kPi * denom * denom);
}

/// Smith Lambda for GGX (Heitz 2014): (sqrt(1 + alpha^2 tan^2 theta) - 1) / 2.
/// Infinite for directions on or below the horizon.
inline float ggx_lambda(const vec3& w, float alpha) {
    if (w.z <= 0.0f) return kInfinity;
    const float a2_tan2 = alpha * alpha * (w.x * w.x + w.y * w.y) / (w.z * w.z);
    return 0.5f * (std::sqrt(1.0f + a2_tan2) - 1.0f);
}

/// Smith masking G1(w) = 1 / (1 + Lambda(w)) (Heitz 2014). The caller checks that
/// w and h are on the same side of the microfacet (the chi+ term).
inline float ggx_g1(const vec3& w, float alpha) { return 1.0f / (1.0f + ggx_lambda(w, alpha)); }

/// Height-correlated Smith masking-shadowing for reflection (Heitz 2014):
/// G2 = 1 / (1 + Lambda(wo) + Lambda(wi)). Symmetric in wo and wi.
inline float ggx_g2_height_correlated(const vec3& wo, const vec3& wi, float alpha) {
    return 1.0f / (1.0f + (ggx_lambda(wo, alpha) + ggx_lambda(wi, alpha)));
}

/// Separable Smith masking-shadowing G2 = G1(wo) G1(wi) (Heitz 2014); the form written in the
/// glTF 2.0 spec's Appendix B. Never larger than the height-correlated form, since
/// (1 + a)(1 + b) >= 1 + a + b.
inline float ggx_g2_separable(const vec3& wo, const vec3& wi, float alpha) {
    return ggx_g1(wo, alpha) * ggx_g1(wi, alpha);
}

/// Samples a microfacet normal from the distribution of normals visible from wo,
/// D_wo(h) = G1(wo) max(0, wo.h) D(h) / wo.z (Heitz 2018, section 2 and listing 1). wo.z > 0.
/// The method: stretch wo to the configuration where alpha = 1, sample the projected area of a
/// hemisphere seen from that direction (a disk whose far half is squashed), lift the point onto
/// the hemisphere, and unstretch the resulting normal.
inline vec3 ggx_sample_visible_normal(const vec3& wo, float alpha, const vec2& u) {
    const vec3 v_hemi = glm::normalize(vec3(alpha * wo.x, alpha * wo.y, wo.z));
    // Orthonormal basis around v_hemi; the first axis is horizontal so that the squash below
    // acts along the direction facing away from the viewer.
    const float len2 = v_hemi.x * v_hemi.x + v_hemi.y * v_hemi.y;
    const vec3 t1 =
        len2 > 0.0f ? vec3(-v_hemi.y, v_hemi.x, 0.0f) / std::sqrt(len2) : vec3(1.0f, 0.0f, 0.0f);
    const vec3 t2 = glm::cross(v_hemi, t1);
    // Uniform point on the unit disk (polar map), then squash its far half so that the disk
    // matches the projection of the hemisphere's visible part (an ellipse half and a disk half).
    const float r = std::sqrt(u.x);
    const float phi = 2.0f * kPi * u.y;
    const float p1 = r * std::cos(phi);
    const float s = 0.5f * (1.0f + v_hemi.z);
    const float p2 = (1.0f - s) * safe_sqrt(1.0f - p1 * p1) + s * r * std::sin(phi);
    // Back-project onto the hemisphere and return to the ellipsoid configuration.
    const vec3 n_hemi = p1 * t1 + p2 * t2 + safe_sqrt(1.0f - p1 * p1 - p2 * p2) * v_hemi;
    return glm::normalize(vec3(alpha * n_hemi.x, alpha * n_hemi.y, std::max(n_hemi.z, 0.0f)));
}

/// Density of ggx_sample_visible_normal over microfacet normals (Heitz 2018, eq. 1).
inline float ggx_visible_normal_pdf(const vec3& wo, const vec3& h, float alpha) {
    if (wo.z <= 0.0f) return 0.0f;
    return ggx_g1(wo, alpha) * std::max(glm::dot(wo, h), 0.0f) * ggx_d(h, alpha) / wo.z;
}

/// Half vector of a reflection pair, normalize(wo + wi). Returns false when it is undefined:
/// wo and wi (nearly) opposite, which for a pair above the horizon means both at the horizon.
inline bool reflection_half_vector(const vec3& wo, const vec3& wi, vec3& h) {
    const vec3 sum = wo + wi;
    const float len2 = glm::dot(sum, sum);
    if (!(len2 > 1e-12f)) return false;
    h = sum / std::sqrt(len2);
    return true;
}

/// Mirror reflection of wo about the unit normal h.
inline vec3 reflect_about(const vec3& wo, const vec3& h) { return 2.0f * glm::dot(wo, h) * h - wo; }

/// Density over wi of reflecting wo about a visible normal: D_wo(h) / (4 |wo.h|) (the
/// reflection Jacobian, Walter et al. 2007, eq. 14), which simplifies to G1(wo) D(h) / (4 wo.z).
/// h must be the half vector of wo and wi.
inline float ggx_reflection_pdf(const vec3& wo, const vec3& h, float alpha) {
    if (wo.z <= 0.0f || glm::dot(wo, h) <= 0.0f) return 0.0f;
    return ggx_g1(wo, alpha) * ggx_d(h, alpha) / (4.0f * wo.z);
}

/// Schlick's Fresnel approximation F0 + (1 - F0) (1 - cos)^5 (Schlick 1994, eq. 15).
inline float fresnel_schlick(float f0, float cos_theta) {
    const float m = std::clamp(1.0f - cos_theta, 0.0f, 1.0f);
    const float m2 = m * m;
    return f0 + (1.0f - f0) * (m2 * m2 * m);
}
/// Schlick's approximation per colour channel (conductors: F0 = base colour).
inline Color fresnel_schlick(const Color& f0, float cos_theta) {
    const float m = std::clamp(1.0f - cos_theta, 0.0f, 1.0f);
    const float m2 = m * m;
    return f0 + (Color(1.0f) - f0) * (m2 * m2 * m);
}

/// Normal-incidence reflectance of a dielectric interface with relative index of refraction
/// `ior`: ((1 - ior) / (1 + ior))^2 (0.04 for ior = 1.5, as glTF).
inline float f0_from_ior(float ior) { return sqr((1.0f - ior) / (1.0f + ior)); }

}  // namespace relief
