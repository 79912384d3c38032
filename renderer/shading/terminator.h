// renderer/shading/terminator.h: shadowing terms for shading normals that a map tilted away from
// the surface's own normal (the "bump terminator"), shared by the BSDF plugins that offer them.
//
// A normal or bump map tilts the shading normal Ns away from the surface's smooth normal N
// (interpolated, before detail). Light that arrives from the side Ns leans away from is then
// weighted by cos(Ns, wi) although the real surface sees it at cos(N, wi), and the terminator
// of a lit bump turns into a hard line. Both terms below darken those directions smoothly; both
// are 1 where Ns = N. They multiply the BSDF value for the light direction wi (not its
// sampling density), so that the path tracer's estimators stay unbiased for the shadowed BSDF.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "renderer/math/math.h"
#include "renderer/shading/params.h"

namespace relief {

enum class Terminator { None, Chiang, Conty };

/// "none", "chiang", "conty": the parameter's values, in the order of the enum.
inline const std::vector<std::string>& terminator_names() {
    static const std::vector<std::string> kNames = {"none", "chiang", "conty"};
    return kNames;
}

/// False for anything but a name of terminator_names().
inline bool parse_terminator(const std::string& name, Terminator& terminator) {
    const auto& names = terminator_names();
    for (size_t i = 0; i < names.size(); ++i)
        if (name == names[i]) {
            terminator = Terminator(i);
            return true;
        }
    return false;
}

/// Declares the `terminator` parameter on a BSDF plugin's schema.
inline void declare_terminator_param(PluginInfo& info) {
    declare_param(info, "terminator", ParamType::Enum, "none", 0, 0,
                  "Shadowing of light by the relief a normal or bump map stands for (the bump "
                  "terminator), applied to the diffuse reflection: `none`, `chiang` (Chiang, Li "
                  "& Burley 2019, \"Taming the shadow terminator\": G = min(1, cos(N, wi) / "
                  "(cos(Ns, wi) cos(N, Ns))) smoothed to -G^3 + G^2 + G, as Blender 3.4's Cycles "
                  "applies it to diffuse closures) or `conty` (Conty Estevez, Lecocq & Stein "
                  "2019: the Smith shadowing G1 of a GGX surface with alpha^2 = tan^2(N, Ns) / 8 "
                  "around N). N is the smooth normal before detail, Ns the shading normal. Off by "
                  "default, so that plain results compare with renderers that have none.",
                  terminator_names());
}

/// Declares the `terminator_offset` parameter (Hanika 2021) on a BSDF plugin's schema.
inline void declare_terminator_offset_param(PluginInfo& info) {
    declare_param(info, "terminator_offset", ParamType::Bool, false, 0, 0,
                  "Hanika 2021 (\"Hacking the shadow terminator\"): shadow rays leave from the "
                  "point lifted onto the surface the vertex normals describe (each corner's "
                  "tangent plane, blended by the barycentrics), not from the flat triangle, so "
                  "that a coarse smooth-shaded mesh has no stair-stepped geometric terminator "
                  "(the lit side's own neighbouring triangles no longer shadow it). Off by "
                  "default.");
}

/// Reads it.
inline Terminator read_terminator_param(const Params& params) {
    Terminator t = Terminator::None;
    parse_terminator(params.get_string("terminator"), t);  // the schema checked the name
    return t;
}

/// The shadowing of light from wi for the unit smooth normal n (both in the local shading
/// frame, z = Ns, wi unit and above the shading horizon), in [0, 1].
inline float terminator_shadowing(Terminator kind, const vec3& n, const vec3& wi) {
    if (kind == Terminator::None) return 1.0f;
    const float cos_d = n.z;  // cos(N, Ns)
    if (kind == Terminator::Chiang) {
        // The fraction of the tilted facet's projected area that the surface of normal N
        // would show to wi, smoothed (C1 at g = 1) so that no terminator line appears.
        const float den = wi.z * cos_d;
        if (!(den > 0.0f)) return 1.0f;
        const float g = glm::dot(n, wi) / den;
        if (g >= 1.0f) return 1.0f;
        if (!(g > 0.0f)) return 0.0f;
        return g + g * g - g * g * g;
    }
    // Conty Estevez et al.: the shading normal's tilt stands for a GGX roughness around N whose
    // mean slope grows with the tilt; wi is shadowed as Smith's G1 for that roughness says.
    const float c_d = std::min(std::abs(cos_d), 1.0f);
    if (!(c_d > 0.0f)) return 1.0f;
    const float alpha2 = std::clamp(0.125f * (1.0f - c_d * c_d) / (c_d * c_d), 0.0f, 1.0f);
    const float c_i = std::max(std::abs(glm::dot(n, wi)), 1e-6f);
    const float tan2_i = (1.0f - c_i * c_i) / (c_i * c_i);
    return 2.0f / (1.0f + std::sqrt(1.0f + alpha2 * tan2_i));
}

/// Hanika's lifted point: p - sum_i b_i min(0, (p - p_i) . n_i) n_i for the triangle's corners
/// p_i, unit vertex normals n_i (on the side of the hit's normals) and barycentrics b_i: each
/// corner pushes p up onto its tangent plane where p lies below it, and the pushes are blended.
inline vec3 lift_to_vertex_normals(const vec3& p, const vec3 corners[3], const vec3 normals[3],
                                   const float barycentric[3]) {
    vec3 lifted = p;
    for (int i = 0; i < 3; ++i)
        lifted -=
            barycentric[i] * std::min(0.0f, glm::dot(p - corners[i], normals[i])) * normals[i];
    return lifted;
}

/// The smooth normal in the local shading frame of sp (what terminator_shadowing takes): the
/// normalised interpolated normal, which the detail stack started from.
template <class ShadingPointT>
inline vec3 local_smooth_normal(const ShadingPointT& sp) {
    const float len = glm::length(sp.n_smooth);
    const vec3 n = len > 0.0f ? sp.n_smooth / len : sp.n_geometric;
    return sp.frame.to_local(n);
}

}  // namespace relief
