// renderer/shading/height_pattern.cpp
#include "renderer/shading/height_pattern.h"

#include "renderer/math/sampler.h"

namespace relief {

namespace {

/// smoothstep on [0, 1] and its derivative.
float smoothstep01(float x, float& derivative) {
    if (x <= 0.0f || x >= 1.0f) {
        derivative = 0.0f;
        return x <= 0.0f ? 0.0f : 1.0f;
    }
    derivative = 6.0f * x * (1.0f - x);
    return x * x * (3.0f - 2.0f * x);
}

}  // namespace

HeightSample BrickPattern::eval(vec2 uv) const {
    // Brick coordinates: one unit per brick height in y, and x scaled so that the mortar
    // width means the same length along both axes of a brick.
    const float y = uv.y * float(rows);
    const float row = std::floor(y);
    const float shift = (int64_t(row) & 1) ? 0.5f : 0.0f;
    const float x = uv.x * float(columns) + shift;
    const float column = std::floor(x);
    const float aspect = float(rows) / float(columns);  // brick width / height in uv
    // Distance to the brick's edges in brick-height units, with its derivative in (x, y).
    const float fx = x - column, fy = y - row;
    const float dx_left = fx * aspect, dx_right = (1.0f - fx) * aspect;
    const float dy_top = fy, dy_bottom = 1.0f - fy;
    float dist = dx_left;
    vec2 grad(aspect, 0.0f);  // d dist / d(x, y), x in brick widths, y in brick heights
    if (dx_right < dist) dist = dx_right, grad = vec2(-aspect, 0.0f);
    if (dy_top < dist) dist = dy_top, grad = vec2(0.0f, 1.0f);
    if (dy_bottom < dist) dist = dy_bottom, grad = vec2(0.0f, -1.0f);

    const uint32_t id =
        hash_combine(uint32_t(int32_t(column)) & 0xffffu, uint32_t(int32_t(row)) & 0xffffu);
    const float top = 1.0f - variation * u32_to_unit_float(hash_u32(id));
    const float half_mortar = 0.5f * mortar;
    HeightSample s;
    if (dist <= half_mortar) return s;  // mortar: height 0, flat
    if (!(bevel > 0.0f)) {
        s.h = top;
        return s;
    }
    float ds;
    const float ramp = smoothstep01((dist - half_mortar) / bevel, ds);
    s.h = top * ramp;
    const float dh_ddist = top * ds / bevel;
    // Chain rule: x = u * columns + shift, y = v * rows.
    s.dh_du = dh_ddist * grad.x * float(columns);
    s.dh_dv = dh_ddist * grad.y * float(rows);
    return s;
}

HeightSample CobblePattern::eval(vec2 uv) const {
    const vec2 cells{float(columns), float(rows)};
    const vec2 x = uv * cells;
    const vec2 base = glm::floor(x);
    // The two nearest jittered points among the 3 x 3 neighbouring cells.
    float r1 = 1e30f, r2 = 1e30f;
    vec2 p1(0.0f), p2(0.0f);
    uint32_t id1 = 0;
    for (int j = -1; j <= 1; ++j) {
        for (int i = -1; i <= 1; ++i) {
            const vec2 cell = base + vec2(float(i), float(j));
            // Wrapped cell index: the pattern tiles the uv square.
            const int ci = ((int(cell.x) % columns) + columns) % columns;
            const int cj = ((int(cell.y) % rows) + rows) % rows;
            const uint32_t id = hash_combine(uint32_t(ci), uint32_t(cj) + 0x9e37u);
            const vec2 jitter(u32_to_unit_float(hash_u32(id)),
                              u32_to_unit_float(hash_u32(id ^ 0x5bd1e995u)));
            const vec2 p = cell + vec2(0.5f) + 0.6f * (jitter - vec2(0.5f));
            const float r = glm::length(x - p);
            if (r < r1) {
                r2 = r1, p2 = p1;
                r1 = r, p1 = p, id1 = id;
            } else if (r < r2) {
                r2 = r, p2 = p;
            }
        }
    }
    HeightSample s;
    const float edge = 0.5f * (r2 - r1);
    const float half_joint = 0.5f * joint;
    if (edge <= half_joint || !(r1 > 0.0f) || !(r2 > 0.0f)) return s;  // joint: height 0, flat
    const vec2 g_edge = 0.5f * ((x - p2) / r2 - (x - p1) / r1);        // d edge / dx (cell units)
    float ds = 0.0f;
    const float ramp = bevel > 0.0f ? smoothstep01((edge - half_joint) / bevel, ds) : 1.0f;
    const vec2 g_ramp = bevel > 0.0f ? g_edge * (ds / bevel) : vec2(0.0f);
    const float cap = 1.0f - dome * std::min(r1 * r1, 1.0f);
    const vec2 g_cap = r1 < 1.0f ? -2.0f * dome * (x - p1) : vec2(0.0f);
    const float top = 1.0f - variation * u32_to_unit_float(hash_u32(id1 ^ 0x27d4eb2du));
    s.h = top * ramp * cap;
    const vec2 g = top * (g_ramp * cap + ramp * g_cap);
    s.dh_du = g.x * cells.x;  // chain rule: x = uv * cells
    s.dh_dv = g.y * cells.y;
    return s;
}

DimplePattern::DimplePattern(int count_, float radius_) : count(count_), radius(radius_) {
    // Fibonacci lattice: nearly uniform points, z evenly spaced, golden-angle longitude.
    const float golden = kPi * (3.0f - std::sqrt(5.0f));
    m_centres.reserve(size_t(count));
    for (int i = 0; i < count; ++i) {
        const float z = 1.0f - (2.0f * float(i) + 1.0f) / float(count);
        const float r = std::sqrt(std::max(0.0f, 1.0f - z * z));
        const float phi = golden * float(i);
        m_centres.push_back(vec3(r * std::cos(phi), z, r * std::sin(phi)));
    }
}

float DimplePattern::eval(const vec3& d, vec3& gradient) const {
    // The nearest centre is the one with the largest cosine. The lattice's heights (y) fall
    // evenly with the index, and a centre c can only beat the best so far if
    // |c.y - d.y| <= |c - d| <= the best chord sqrt(2 - 2 cos): so the search starts at the
    // index of d's height and walks both ways until that bound stops it. It visits a band of
    // about a tenth of the centres instead of all of them, and finds the same centre as a
    // full scan (ties go to the lower index).
    float best = -2.0f;
    int best_index = -1;
    const int n = int(m_centres.size());
    if (n > 0) {
        const float fi = (1.0f - d.y) * 0.5f * float(n) - 0.5f;
        const int start = std::clamp(int(std::lround(fi)), 0, n - 1);
        auto visit = [&](int i) {
            const float cos_angle = glm::dot(m_centres[size_t(i)], d);
            if (cos_angle > best || (cos_angle == best && i < best_index))
                best = cos_angle, best_index = i;
        };
        auto bound = [&] {
            return std::sqrt(std::max(0.0f, 2.0f - 2.0f * best)) * 1.0001f + 1e-6f;
        };
        visit(start);
        for (int lo = start - 1, hi = start + 1; lo >= 0 || hi < n;) {
            bool any = false;
            if (lo >= 0 && std::abs(m_centres[size_t(lo)].y - d.y) <= bound()) {
                visit(lo--);
                any = true;
            } else {
                lo = -1;
            }
            if (hi < n && std::abs(m_centres[size_t(hi)].y - d.y) <= bound()) {
                visit(hi++);
                any = true;
            } else {
                hi = n;
            }
            if (!any) break;
        }
    }
    const vec3* nearest = best_index >= 0 ? &m_centres[size_t(best_index)] : nullptr;
    gradient = vec3(0.0f);
    if (!nearest) return 1.0f;
    const float angle = std::acos(std::clamp(best, -1.0f, 1.0f));
    if (angle >= radius) return 1.0f;
    // h = (angle / radius)^2: 0 at the centre, 1 on the rim (C0 there, like a real dimple).
    const float t = angle / radius;
    const float sin_angle = std::sin(angle);
    if (sin_angle > 1e-6f) {
        // The unit tangent at d pointing away from the centre: (d cos - c) / sin.
        const vec3 away = (d * best - *nearest) / sin_angle;
        gradient = away * (2.0f * t / radius);
    }
    return t * t;
}

vec3 tangent_normal_from_gradient(float dh_du, float dh_dv, float depth, vec2 extent) {
    // The relief z = D h(u, v) over x = Lu u, y = -Lv v (v runs down, tangent-space y up).
    const vec3 n(-depth / extent.x * dh_du, depth / extent.y * dh_dv, 1.0f);
    return glm::normalize(n);
}

}  // namespace relief
