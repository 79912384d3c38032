// renderer/integrators/lights.cpp
#include "renderer/integrators/lights.h"

#include "renderer/math/sampling.h"
#include "renderer/shading/texture.h"
#include "renderer/util/error.h"

namespace relief {

vec2 direction_to_latlong(const vec3& d) {
    const float phi = std::atan2(d.x, -d.z);  // 0 along -Z, increasing towards +X
    const float theta = std::acos(std::clamp(d.y, -1.0f, 1.0f));
    return vec2(0.5f + phi * kInv2Pi, theta * kInvPi);
}

vec3 latlong_to_direction(const vec2& uv) {
    const float phi = (uv.x - 0.5f) * 2.0f * kPi;
    const float theta = uv.y * kPi;
    const float s = std::sin(theta);
    return vec3(s * std::sin(phi), std::cos(theta), -s * std::cos(phi));
}

// --- Distribution2D: marginal over rows, conditional within each row (pbrt-v3 13.6.7). ---

void Distribution2D::build(const std::vector<float>& weights, int width, int height) {
    m_width = width;
    m_height = height;
    m_conditional_cdf.assign(size_t(height) * (width + 1), 0.0f);
    m_conditional_sum.assign(size_t(height), 0.0f);
    m_marginal_cdf.assign(size_t(height) + 1, 0.0f);
    for (int y = 0; y < height; ++y) {
        float* cdf = &m_conditional_cdf[size_t(y) * (width + 1)];
        double sum = 0.0;
        for (int x = 0; x < width; ++x) {
            sum += std::max(weights[size_t(y) * width + x], 0.0f);
            cdf[x + 1] = float(sum);
        }
        m_conditional_sum[size_t(y)] = float(sum);
        m_marginal_cdf[size_t(y) + 1] = m_marginal_cdf[size_t(y)] + float(sum);
    }
    m_total = m_marginal_cdf[size_t(height)];
    if (!(m_total > 0.0f)) {  // all black: fall back to uniform
        std::vector<float> ones(size_t(width) * height, 1.0f);
        build(ones, width, height);
    }
}

static int find_interval(const float* cdf, int n, float value) {
    // Largest i in [0, n-1] with cdf[i] <= value.
    int lo = 0, hi = n;
    while (lo + 1 < hi) {
        const int mid = (lo + hi) / 2;
        if (cdf[mid] <= value)
            lo = mid;
        else
            hi = mid;
    }
    return lo;
}

vec2 Distribution2D::sample(const vec2& u, float& pdf) const {
    const float target_y = u.y * m_total;
    int y = find_interval(m_marginal_cdf.data(), m_height, target_y);
    while (y < m_height - 1 && m_conditional_sum[size_t(y)] <= 0.0f) ++y;
    const float row = m_conditional_sum[size_t(y)];
    const float dy = std::clamp((target_y - m_marginal_cdf[size_t(y)]) / row, 0.0f, 1.0f);
    const float* cdf = &m_conditional_cdf[size_t(y) * (m_width + 1)];
    const float target_x = u.x * row;
    int x = find_interval(cdf, m_width, target_x);
    while (x < m_width - 1 && cdf[x + 1] - cdf[x] <= 0.0f) ++x;
    const float cell = cdf[x + 1] - cdf[x];
    const float dx = cell > 0.0f ? std::clamp((target_x - cdf[x]) / cell, 0.0f, 1.0f) : 0.5f;
    pdf = cell / m_total * float(m_width) * float(m_height);
    return vec2((float(x) + dx) / float(m_width), (float(y) + dy) / float(m_height));
}

float Distribution2D::pdf(const vec2& uv) const {
    const int x = std::clamp(int(uv.x * float(m_width)), 0, m_width - 1);
    const int y = std::clamp(int(uv.y * float(m_height)), 0, m_height - 1);
    const float* cdf = &m_conditional_cdf[size_t(y) * (m_width + 1)];
    return (cdf[x + 1] - cdf[x]) / m_total * float(m_width) * float(m_height);
}

// --- LightSet ---

/// Sun disc: half-angle and radiance that give irradiance E at normal incidence
/// (E = L * pi * sin^2(half angle), the projected solid angle of the cone).
static void sun_cone(const Light& l, float& cos_max, Color& radiance) {
    const float half = 0.5f * l.angular_diameter;
    cos_max = std::cos(half);
    radiance = l.color * l.intensity / (kPi * sqr(std::sin(half)));
}

LightSet::LightSet(const Scene& scene)
    : m_lights(scene.lights),
      m_sample_all(scene.lights.size() <= kSampleAllLimit),
      m_envs(scene.lights.size()),
      m_prepared(scene.lights.size()),
      m_delta(scene.lights.size(), 0) {
    for (size_t i = 0; i < m_lights.size(); ++i) {
        const Light& l = m_lights[i];
        if (l.type == LightType::Rect) m_has_rect = true;
        if ((l.type == LightType::Directional && l.angular_diameter > 0.0f) ||
            (l.type == LightType::Environment && l.env_map != kNoTexture))
            m_escape_reads_direction = true;
        m_delta[i] = l.type == LightType::Point || l.type == LightType::Spot ||
                     (l.type == LightType::Directional && l.angular_diameter <= 0.0f);
        if (l.type == LightType::Directional) {
            Prepared& pr = m_prepared[i];
            pr.frame = Frame::from_z(-glm::normalize(l.direction));
            if (l.angular_diameter > 0.0f) sun_cone(l, pr.cos_max, pr.radiance);
        }
        if (l.type != LightType::Environment) continue;
        Env& env = m_envs[i];
        env.rotation = l.env_rotation;
        env.constant = l.color * l.intensity;
        if (l.env_map == kNoTexture) continue;
        scene.textures->read_rgb(l.env_map, env.width, env.height, env.rgb);
        // Radiance is finite and not negative; beyond 1e18 the map's sums overflow a float.
        for (size_t k = 0; k < env.rgb.size(); ++k)
            if (!(env.rgb[k] >= 0.0f && env.rgb[k] <= 1e18f)) {
                const size_t texel = k / 3;
                throw InputError(scene.textures->desc(l.env_map).path + ": environment texel (" +
                                 std::to_string(texel % size_t(env.width)) + ", " +
                                 std::to_string(texel / size_t(env.width)) + ") has " +
                                 std::to_string(env.rgb[k]) + " in channel " + "RGB"[k % 3] +
                                 "; radiance must be a finite number in [0, 1e18]");
            }
        for (float& v : env.rgb) v *= l.intensity;
        for (size_t k = 0; k < env.rgb.size(); ++k) env.rgb[k] *= l.color[int(k % 3)];
        // Weights: luminance times sin(theta), the lat-long area element.
        std::vector<float> w(size_t(env.width) * env.height);
        for (int y = 0; y < env.height; ++y) {
            const float s = std::sin(kPi * (float(y) + 0.5f) / float(env.height));
            for (int x = 0; x < env.width; ++x) {
                const float* c = &env.rgb[(size_t(y) * env.width + x) * 3];
                w[size_t(y) * env.width + x] = luminance(Color(c[0], c[1], c[2])) * s;
            }
        }
        env.distribution.build(w, env.width, env.height);
    }
    // Without environment maps and sun discs an escaped ray sees the same along every
    // direction: computed once, by the general sum.
    if (!m_escape_reads_direction)
        m_escape_radiance = escaped_along(vec3(0.0f, 0.0f, 1.0f), m_escape_pdf);
    for (size_t k = 0; k < m_lights.size(); ++k) m_uniform.push_back(make_uniform_light(k));
}

Color LightSet::env_radiance(const Env& env, const vec3& dir) const {
    if (env.width == 0) return env.constant;
    const vec2 uv = direction_to_latlong(env.rotation * dir);
    const int x = std::clamp(int(uv.x * float(env.width)), 0, env.width - 1);
    const int y = std::clamp(int(uv.y * float(env.height)), 0, env.height - 1);
    const float* c = &env.rgb[(size_t(y) * env.width + x) * 3];
    return Color(c[0], c[1], c[2]);
}

float LightSet::env_pdf(const Env& env, const vec3& dir) const {
    if (env.width == 0) return kInv4Pi;
    const vec3 d = env.rotation * dir;
    const float sin_theta = safe_sqrt(1.0f - d.y * d.y);
    if (sin_theta <= 0.0f) return 0.0f;
    return env.distribution.pdf(direction_to_latlong(d)) / (2.0f * kPi * kPi * sin_theta);
}

namespace {

/// sample_uniform's values for every lane of u (kLanes of them), light kind K, into arrays of
/// one component each: a fixed-width loop without a branch, which vectorizes.
template <int K>
void uniform_lanes(const LightSet::UniformLight& l, const vec2* u, float (*wi)[LightSet::kLanes]) {
    using Kind = LightSet::UniformLight::Kind;
    for (int i = 0; i < LightSet::kLanes; ++i) {
        vec3 w;
        if constexpr (K == int(Kind::Direction))
            w = l.frame.z;
        else if constexpr (K == int(Kind::Cone))
            w = l.frame.to_world(sample_uniform_cone(u[i], l.cos_max));
        else
            w = sample_uniform_sphere(u[i]);
        for (int c = 0; c < 3; ++c) wi[c][i] = w[c];
    }
}

}  // namespace

void LightSet::sample_lanes(size_t k, const vec3* p, const float* u_pick, const vec2* u, int n,
                            LightSample* out, bool* ok) const {
    using Kind = UniformLight::Kind;
    if (k < m_uniform.size() && m_uniform[k].kind != Kind::None) {
        const UniformLight& l = m_uniform[k];
        vec2 lanes[kLanes];
        for (int i = 0; i < kLanes; ++i) lanes[i] = i < n ? u[i] : vec2(0.0f);
        float wi[3][kLanes];
        if (l.kind == Kind::Direction)
            uniform_lanes<int(Kind::Direction)>(l, lanes, wi);
        else if (l.kind == Kind::Cone)
            uniform_lanes<int(Kind::Cone)>(l, lanes, wi);
        else
            uniform_lanes<int(Kind::Sphere)>(l, lanes, wi);
        for (int i = 0; i < n && i < kLanes; ++i) {
            // sample_uniform's other fields.
            LightSample& s = out[i];
            s.wi = vec3(wi[0][i], wi[1][i], wi[2][i]);
            s.li = l.li;
            s.pdf = l.pdf;
            s.delta = l.kind == Kind::Direction;
            s.distance = kInfinity;
            ok[i] = true;
        }
        return;
    }
    for (int i = 0; i < n; ++i) ok[i] = sample_any(k, p[i], u_pick[i], u[i], out[i]);
}

bool LightSet::sample_any(size_t k, const vec3& p, float u_pick, const vec2& u,
                          LightSample& out) const {
    if (m_lights.empty()) return false;
    const size_t count = m_lights.size();
    const size_t index = m_sample_all ? k : std::min(size_t(u_pick * float(count)), count - 1);
    const float pick_pdf = this->pick_pdf();
    const Light& l = m_lights[index];
    out = LightSample{};
    switch (l.type) {
        case LightType::Directional: {
            const Prepared& pr = m_prepared[index];
            if (l.angular_diameter <= 0.0f) {
                out.wi = pr.frame.z;
                out.li = l.color * l.intensity;
                out.pdf = pick_pdf;
                out.delta = true;
            } else {
                out.li = pr.radiance;
                out.wi = pr.frame.to_world(sample_uniform_cone(u, pr.cos_max));
                out.pdf = pick_pdf * uniform_cone_pdf(pr.cos_max);
            }
            out.distance = kInfinity;
            return true;
        }
        case LightType::Point:
        case LightType::Spot: {
            const vec3 d = l.position - p;
            const float dist2 = glm::dot(d, d);
            if (!(dist2 > 0.0f)) return false;
            const float dist = std::sqrt(dist2);
            out.wi = d / dist;
            out.distance = dist;
            float falloff = 1.0f / dist2;
            if (l.range > 0.0f)  // KHR_lights_punctual recommended smooth window
                falloff *= sqr(std::clamp(1.0f - sqr(sqr(dist / l.range)), 0.0f, 1.0f));
            if (l.type == LightType::Spot) {
                const float cos_angle = glm::dot(glm::normalize(l.direction), -out.wi);
                const float cos_outer = std::cos(l.outer_cone), cos_inner = std::cos(l.inner_cone);
                const float t = std::clamp(
                    (cos_angle - cos_outer) / std::max(cos_inner - cos_outer, 1e-4f), 0.0f, 1.0f);
                falloff *= t * t;
            }
            out.li = l.color * l.intensity * falloff;
            out.pdf = pick_pdf;
            out.delta = true;
            return !is_black(out.li);
        }
        case LightType::Rect: {
            const vec3 q = l.position + (u.x - 0.5f) * l.edge_u + (u.y - 0.5f) * l.edge_v;
            const vec3 n_cross = glm::cross(l.edge_u, l.edge_v);
            const float area = glm::length(n_cross);
            if (!(area > 0.0f)) return false;
            const vec3 n = n_cross / area;
            const vec3 d = q - p;
            const float dist2 = glm::dot(d, d);
            if (!(dist2 > 0.0f)) return false;
            const float dist = std::sqrt(dist2);
            out.wi = d / dist;
            out.distance = dist;
            const float cos_light = -glm::dot(n, out.wi);
            if (cos_light <= 0.0f && !l.two_sided) return false;
            const float abs_cos = std::abs(cos_light);
            if (abs_cos < 1e-7f) return false;
            out.li = l.color * l.intensity;
            out.pdf = pick_pdf * dist2 / (area * abs_cos);
            return true;
        }
        case LightType::Environment: {
            const Env& env = m_envs[index];
            if (env.width == 0) {
                out.wi = sample_uniform_sphere(u);
                out.pdf = pick_pdf * kInv4Pi;
            } else {
                float pdf_uv;
                const vec2 uv = env.distribution.sample(u, pdf_uv);
                const vec3 d_map = latlong_to_direction(uv);
                const float sin_theta = safe_sqrt(1.0f - d_map.y * d_map.y);
                if (sin_theta <= 0.0f || pdf_uv <= 0.0f) return false;
                out.wi = glm::transpose(env.rotation) * d_map;
                out.pdf = pick_pdf * pdf_uv / (2.0f * kPi * kPi * sin_theta);
            }
            out.li = env_radiance(env, out.wi);
            out.distance = kInfinity;
            return out.pdf > 0.0f;
        }
    }
    return false;
}

LightSet::UniformLight LightSet::make_uniform_light(size_t k) const {
    UniformLight u;
    if (!m_sample_all || k >= m_lights.size()) return u;
    const Light& l = m_lights[k];
    const float pick_pdf = this->pick_pdf();
    if (l.type == LightType::Directional) {
        const Prepared& pr = m_prepared[k];
        u.frame = pr.frame;
        if (l.angular_diameter <= 0.0f) {
            u.kind = UniformLight::Kind::Direction;
            u.li = l.color * l.intensity;
            u.pdf = pick_pdf;
        } else {
            u.kind = UniformLight::Kind::Cone;
            u.cos_max = pr.cos_max;
            u.li = pr.radiance;
            u.pdf = pick_pdf * uniform_cone_pdf(pr.cos_max);
        }
    } else if (l.type == LightType::Environment && m_envs[k].width == 0) {
        u.kind = UniformLight::Kind::Sphere;
        u.li = m_envs[k].constant;
        u.pdf = pick_pdf * kInv4Pi;
    }
    return u;
}

Color LightSet::escaped_along(const vec3& dir, float& pdf_light) const {
    Color total(0.0f);
    pdf_light = 0.0f;
    if (m_lights.empty()) return total;
    const float pick_pdf = this->pick_pdf();
    for (size_t i = 0; i < m_lights.size(); ++i) {
        const Light& l = m_lights[i];
        if (l.type == LightType::Environment) {
            total += env_radiance(m_envs[i], dir);
            pdf_light += pick_pdf * env_pdf(m_envs[i], dir);
        } else if (l.type == LightType::Directional && l.angular_diameter > 0.0f) {
            const Prepared& pr = m_prepared[i];
            if (glm::dot(dir, pr.frame.z) >= pr.cos_max) {
                total += pr.radiance;
                pdf_light += pick_pdf * uniform_cone_pdf(pr.cos_max);
            }
        }
    }
    return total;
}

Color LightSet::rect_emission(const vec3& origin, const vec3& dir, float t_max, bool specular,
                              float bsdf_pdf) const {
    Color total(0.0f);
    const float pick_pdf = m_lights.empty() ? 0.0f : this->pick_pdf();
    for (const Light& l : m_lights) {
        if (l.type != LightType::Rect) continue;
        const vec3 n_cross = glm::cross(l.edge_u, l.edge_v);
        const float area = glm::length(n_cross);
        if (!(area > 0.0f)) continue;
        const vec3 n = n_cross / area;
        const float den = glm::dot(n, dir);
        if (std::abs(den) < 1e-12f) continue;
        const float th = glm::dot(n, l.position - origin) / den;
        if (!(th > 0.0f) || th >= t_max) continue;
        const vec3 q = origin + th * dir - l.position;
        const float a = glm::dot(q, l.edge_u) / glm::dot(l.edge_u, l.edge_u);
        const float b = glm::dot(q, l.edge_v) / glm::dot(l.edge_v, l.edge_v);
        if (std::abs(a) > 0.5f || std::abs(b) > 0.5f) continue;
        const float dir_len = glm::length(dir);
        const float cos_light = -den / dir_len;
        if (cos_light <= 0.0f && !l.two_sided) continue;  // its back: nothing to add
        const Color le = l.color * l.intensity;
        if (specular) {
            total += le;
            continue;
        }
        const float dist = th * dir_len;
        const float pdf_light = pick_pdf * dist * dist / (area * std::abs(cos_light));
        total += le * power_heuristic(bsdf_pdf, pdf_light);
    }
    return total;
}

}  // namespace relief
