// renderer/shading/tangent_frame.h: a tangent-space normal to a world-space shading normal, by
// the MikkTSpace-exact per-hit frame (docs/normal-mapping.md, "The frame at a hit"), and the
// tangent-space blends of two normal maps (detail normal maps).
#pragma once

#include "renderer/shading/shading_point.h"

namespace relief {

/// The world normal of tangent-space vector c (x along +u, y up = towards -v, z out; not
/// necessarily unit) at sp: N = normalize(M^-T (c.x t + c.y w cross(n, t) + c.z n)) with the
/// unnormalised interpolated object-space n and t, negated on flipped (back-face) hits. Without
/// tangents, the frame of dP/du and -dP/dv around the current shading normal. Returns false
/// (out unchanged) when the result is degenerate.
inline bool tangent_normal_to_world(const ShadingPoint& sp, const vec3& c, vec3& out) {
    if (sp.t_object.w != 0.0f) {
        const vec3 n = sp.n_object, t(sp.t_object);
        const vec3 b = sp.t_object.w * glm::cross(n, t);
        const vec3 v = c.x * t + c.y * b + c.z * n;
        if (!(glm::dot(v, v) > 0.0f)) return false;
        out = sp.object_normal_to_world(v);
    } else {
        // No tangents (a mesh without UVs, or none generated): a last resort, since meshes
        // with UVs always get tangents (supplied, or MikkTSpace at load).
        const vec3 base = sp.n_shading;
        const vec3 t = sp.dpdu - glm::dot(sp.dpdu, base) * base;
        const vec3 up = -sp.dpdv - glm::dot(-sp.dpdv, base) * base;
        const vec3 v = c.x * t + c.y * up + c.z * glm::length(t) * base;
        if (!(glm::dot(v, v) > 0.0f)) return false;
        out = v / glm::length(v);
    }
    return std::isfinite(out.x) && std::isfinite(out.y) && std::isfinite(out.z);
}

/// The tangent-space vector of a normal-map texel: 2 rgb - 1 (alpha ignored), y negated for
/// DirectX maps, x and y multiplied by `xy_scale` (glTF scale), not normalised. Filtering rounds
/// a constant 0.5 to 0.5 +- 1 ulp; such round-off is no tilt, so that a flat map leaves an
/// image bit-identical (8-bit maps are never that close to 0.5).
inline vec3 decode_normal_texel(const vec4& texel, bool dx, float xy_scale) {
    vec3 c = 2.0f * vec3(texel) - 1.0f;
    constexpr float kRoundOff = 1.0f / (1 << 20);
    if (std::abs(c.x) < kRoundOff) c.x = 0.0f;
    if (std::abs(c.y) < kRoundOff) c.y = 0.0f;
    if (dx) c.y = -c.y;
    c.x *= xy_scale;
    c.y *= xy_scale;
    return c;
}

enum class NormalBlend { Rnm, Udn, Whiteout, Linear };

/// Blends a detail normal n2 onto a base normal n1 (both unit, tangent space, z > 0):
///  - Rnm: reoriented normal mapping (Barre-Brisebois and Hill 2012): n2 rotated by the rotation
///    that takes +z to n1, so the detail keeps its shape on a tilted base;
///  - Udn: normalize(n1.xy + n2.xy, n1.z) (Unreal's "UDN" blend);
///  - Whiteout: normalize(n1.xy + n2.xy, n1.z n2.z) (Christopher Oat's whiteout blend);
///  - Linear: normalize(n1 + n2).
inline vec3 blend_normals(NormalBlend method, const vec3& n1, const vec3& n2) {
    if (n2.x == 0.0f && n2.y == 0.0f) return n1;  // a flat detail changes nothing, exactly
    switch (method) {
        case NormalBlend::Rnm: {
            const vec3 t = n1 + vec3(0.0f, 0.0f, 1.0f);
            const vec3 u = n2 * vec3(-1.0f, -1.0f, 1.0f);
            return glm::normalize(t * (glm::dot(t, u) / t.z) - u);
        }
        case NormalBlend::Udn:
            return glm::normalize(vec3(n1.x + n2.x, n1.y + n2.y, n1.z));
        case NormalBlend::Whiteout:
            return glm::normalize(vec3(n1.x + n2.x, n1.y + n2.y, n1.z * n2.z));
        case NormalBlend::Linear:
            return glm::normalize(n1 + n2);
    }
    return n1;
}

}  // namespace relief
