// renderer/math/math.h: vector types, colour, constants and small inline helpers.
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <glm/glm.hpp>

namespace relief {

using glm::dvec3;
using glm::mat2;
using glm::mat3;
using glm::mat4;
using glm::vec2;
using glm::vec3;
using glm::vec4;

/// Linear Rec.709 RGB radiance, reflectance or weight.
using Color = glm::vec3;

inline constexpr float kPi = 3.14159265358979323846f;
inline constexpr float kInvPi = 1.0f / kPi;
inline constexpr float kInv2Pi = 0.5f / kPi;
inline constexpr float kInv4Pi = 0.25f / kPi;
inline constexpr float kInfinity = 1e30f;

inline float sqr(float x) { return x * x; }
inline float safe_sqrt(float x) { return std::sqrt(std::max(x, 0.0f)); }
inline float luminance(const Color& c) { return 0.2126f * c.r + 0.7152f * c.g + 0.0722f * c.b; }
inline float max_component(const Color& c) { return std::max(c.r, std::max(c.g, c.b)); }
inline bool is_finite(const Color& c) {
    return std::isfinite(c.r) && std::isfinite(c.g) && std::isfinite(c.b);
}
inline bool is_black(const Color& c) { return c.r == 0.0f && c.g == 0.0f && c.b == 0.0f; }

/// sRGB electro-optical transfer function (IEC 61966-2-1): encoded value -> linear.
inline float srgb_to_linear(float v) {
    return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}
/// Inverse of srgb_to_linear, for PNG previews.
inline float linear_to_srgb(float v) {
    return v <= 0.0031308f ? v * 12.92f : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

/// Natural logarithm of a positive, normal, finite float, in plain arithmetic (no call, no
/// branch) so that a loop over lanes vectorizes, which libm's logf does not. x = m 2^e with m in
/// about [sqrt(1/2), sqrt(2)); log m = 2 atanh(s), s = (m - 1) / (m + 1), |s| <= 0.1716, by its
/// series to s^11, whose truncation error there is below 6e-11 relative. Within 3 units in the
/// last place of the exact logarithm (2.85 over every positive normal float); the pixel filter's
/// importance sampling uses it.
inline float log_positive(float x) {
    const uint32_t bits = std::bit_cast<uint32_t>(x);
    // The bits of a positive float grow with it, by 2^23 per octave: counted from the bits of
    // sqrt(1/2), their top (arithmetic shift, negative below sqrt(1/2)) is e, and taking e
    // octaves off leaves m.
    constexpr uint32_t kSqrtHalf = 0x3f3504f3U;
    const int32_t e = int32_t(bits - kSqrtHalf) >> 23;
    const uint32_t m_bits = bits - (uint32_t(e) << 23);
    const float m = std::bit_cast<float>(m_bits);
    const float s = (m - 1.0f) / (m + 1.0f);
    const float s2 = s * s;
    const float series =
        1.0f +
        s2 * (1.0f / 3.0f +
              s2 * (1.0f / 5.0f + s2 * (1.0f / 7.0f + s2 * (1.0f / 9.0f + s2 * (1.0f / 11.0f)))));
    return float(e) * 0.693147180559945309f + 2.0f * s * series;
}

/// sin and cos of x for |x| <= pi/4: Taylor polynomials to x^7 and x^8, whose truncation error
/// there is below 3.2e-7 and 2.5e-8 (float's own rounding is 6e-8). The sample warps call this
/// instead of libm's sincosf, which costs several times more and handles every argument.
inline void sincos_small(float x, float& s, float& c) {
    const float x2 = x * x;
    s = x * (1.0f + x2 * (-1.0f / 6.0f + x2 * (1.0f / 120.0f + x2 * (-1.0f / 5040.0f))));
    c = 1.0f + x2 * (-0.5f + x2 * (1.0f / 24.0f + x2 * (-1.0f / 720.0f + x2 * (1.0f / 40320.0f))));
}

/// sin and cos of 2 pi t for any finite t ("turns"): reduced to a quarter turn around the
/// nearest multiple of pi/2, then sincos_small. Absolute error below 4e-7.
inline void sincos_turns(float t, float& s, float& c) {
    const float q = std::nearbyint(4.0f * t);  // the nearest quarter turn
    float sq, cq;
    sincos_small((4.0f * t - q) * (0.5f * kPi), sq, cq);
    // Quarter turn k: (s, c) = (sq, cq), (cq, -sq), (-sq, -cq), (-cq, sq). Selected without a
    // branch: k is random in the sample warps, so a branch on it would mispredict.
    const int64_t k = int64_t(q);
    const bool odd = (k & 1) != 0;
    const float a = odd ? cq : sq, b = odd ? sq : cq;
    s = (k & 2) ? -a : a;
    c = ((k + 1) & 2) ? -b : b;
}

/// Power heuristic with beta = 2 (Veach 1997, section 9.2.4). Written as a select, without a
/// branch, so that loops calling it vectorize.
inline float power_heuristic(float pdf_a, float pdf_b) {
    const float a = pdf_a * pdf_a, b = pdf_b * pdf_b;
    const float sum = a + b, w = a / sum;
    return sum > 0.0f ? w : 0.0f;
}

/// Orthonormal basis; z is the normal. Directions are transformed with to_local/to_world.
struct Frame {
    vec3 x{1, 0, 0}, y{0, 1, 0}, z{0, 0, 1};

    /// Builds a frame around unit vector n (Duff et al. 2017, "Building an Orthonormal
    /// Basis, Revisited", JCGT 6(1)).
    static Frame from_z(const vec3& n) {
        Frame f;
        const float sign = std::copysign(1.0f, n.z);
        const float a = -1.0f / (sign + n.z);
        const float b = n.x * n.y * a;
        f.x = vec3(1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x);
        f.y = vec3(b, sign + n.y * n.y * a, -n.y);
        f.z = n;
        return f;
    }
    /// Frame with z = n and x as close as possible to t (Gram-Schmidt); falls back to from_z.
    static Frame from_zx(const vec3& n, const vec3& t) {
        const vec3 tx = t - n * glm::dot(n, t);
        const float len2 = glm::dot(tx, tx);
        if (!(len2 > 1e-12f)) return from_z(n);
        Frame f;
        f.z = n;
        f.x = tx / std::sqrt(len2);
        f.y = glm::cross(n, f.x);
        return f;
    }
    vec3 to_local(const vec3& v) const { return {glm::dot(v, x), glm::dot(v, y), glm::dot(v, z)}; }
    vec3 to_world(const vec3& v) const { return x * v.x + y * v.y + z * v.z; }
};

/// Offsets a ray origin along the geometric normal by an amount scaled with the coordinate
/// magnitude, so that the new ray does not re-hit the surface it leaves (cf. Embree tutorials,
/// Waechter and Binder, "A Fast and Robust Method for Avoiding Self-Intersection", RTG 2019).
/// Branch-free (the side is a select of +-1, exact), so that loops calling it vectorize.
inline vec3 offset_ray_origin(const vec3& p, const vec3& n_geometric, const vec3& dir) {
    const float magnitude =
        std::max(std::max(std::max(std::abs(p.x), std::abs(p.y)), std::abs(p.z)), 1.0f);
    const float eps = 1e-4f * magnitude;
    const float side = glm::dot(n_geometric, dir) < 0.0f ? -1.0f : 1.0f;
    return p + (side * n_geometric) * eps;
}

}  // namespace relief
