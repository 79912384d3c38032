// renderer/math/sampling.h: warps from the unit square to common distributions, with pdfs.
#pragma once

#include "renderer/math/math.h"

namespace relief {

/// Concentric map of the square to the unit disk (Shirley and Chiu 1997).
inline vec2 sample_concentric_disk(const vec2& u) {
    const vec2 o = 2.0f * u - vec2(1.0f);
    // theta = pi/4 (o.y / o.x), or pi/2 - pi/4 (o.x / o.y) whose cos and sin are the sin and
    // cos of pi/4 (o.x / o.y): either way one angle within +-pi/4. Selected without a branch
    // (which major axis is random), and the centre too (0 / 0 there, thrown away), so that a
    // loop of these vectorizes (BsdfPlugin::sample_lanes of `diffuse`).
    const bool x_major = std::abs(o.x) > std::abs(o.y);
    const float num = x_major ? o.y : o.x, den = x_major ? o.x : o.y;
    float s, c;
    sincos_small((kPi / 4.0f) * (num / den), s, c);
    const bool centre = (o.x == 0.0f) & (o.y == 0.0f);
    const float a = x_major ? c : s, b = x_major ? s : c;
    return vec2(centre ? 0.0f : den * a, centre ? 0.0f : den * b);
}

/// Cosine-weighted hemisphere around +z; pdf = cos(theta) / pi.
inline vec3 sample_cosine_hemisphere(const vec2& u) {
    const vec2 d = sample_concentric_disk(u);
    return vec3(d.x, d.y, safe_sqrt(1.0f - d.x * d.x - d.y * d.y));
}
inline float cosine_hemisphere_pdf(float cos_theta) { return std::max(cos_theta, 0.0f) * kInvPi; }

/// Uniform direction on the unit sphere; pdf = 1 / (4 pi).
inline vec3 sample_uniform_sphere(const vec2& u) {
    const float z = 1.0f - 2.0f * u.x;
    const float r = safe_sqrt(1.0f - z * z);
    float s, c;
    sincos_turns(u.y, s, c);
    return vec3(r * c, r * s, z);
}

/// Uniform direction in the cone around +z with cos(half angle) = cos_max; pdf below.
inline vec3 sample_uniform_cone(const vec2& u, float cos_max) {
    const float cos_theta = (1.0f - u.x) + u.x * cos_max;
    const float sin_theta = safe_sqrt(1.0f - cos_theta * cos_theta);
    float s, c;
    sincos_turns(u.y, s, c);
    return vec3(sin_theta * c, sin_theta * s, cos_theta);
}
inline float uniform_cone_pdf(float cos_max) { return 1.0f / (2.0f * kPi * (1.0f - cos_max)); }

/// Uniform barycentrics on a triangle (Heitz 2019 low-distortion map is not needed here).
inline vec2 sample_uniform_triangle(const vec2& u) {
    const float su = std::sqrt(u.x);
    return vec2(1.0f - su, u.y * su);
}

}  // namespace relief
