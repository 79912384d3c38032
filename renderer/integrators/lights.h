// renderer/integrators/lights.h: sampling and evaluating the scene's lights for next-event
// estimation and multiple importance sampling.
#pragma once

#include <vector>

#include "renderer/math/sampling.h"
#include "renderer/scene/scene.h"

namespace relief {

/// A light sample as seen from a shading point.
struct LightSample {
    vec3 wi{0.0f};               ///< unit direction from the point to the light
    float distance = kInfinity;  ///< to the sampled point (infinite for distant lights)
    Color li{0.0f};              ///< incident radiance (area/env/sun) or irradiance-like (delta)
    float pdf = 0.0f;            ///< solid-angle pdf including the light choice; 1 for delta lights
    bool delta = false;
};

/// Piecewise-constant 2D distribution over an image (for lat-long environment sampling).
class Distribution2D {
  public:
    void build(const std::vector<float>& weights, int width, int height);
    /// Samples a continuous (u, v) in [0,1)^2; pdf with respect to (u, v).
    vec2 sample(const vec2& u, float& pdf) const;
    float pdf(const vec2& uv) const;
    bool empty() const { return m_width == 0; }

  private:
    int m_width = 0, m_height = 0;
    std::vector<float> m_conditional_cdf;  ///< height rows of width + 1
    std::vector<float> m_conditional_sum;  ///< per row
    std::vector<float> m_marginal_cdf;     ///< height + 1
    float m_total = 0.0f;
};

/// All lights of a scene, prepared for sampling (environment distributions built once).
class LightSet {
  public:
    explicit LightSet(const Scene& scene);

    bool empty() const { return m_lights.empty(); }
    size_t size() const { return m_lights.size(); }

    /// Light samples next-event estimation takes per shading point: one per light when there
    /// are at most kSampleAllLimit lights (no light-selection noise), else one light picked
    /// uniformly.
    static constexpr size_t kSampleAllLimit = 8;
    size_t samples_per_point() const { return m_sample_all ? m_lights.size() : 1; }

    /// Samples the k-th light (sample-all mode) or a light picked with u_pick, from point p.
    /// The pdf includes the probability of the pick.
    /// Inline for the lights that need nothing of p (uniform_light): their expressions there.
    bool sample(size_t k, const vec3& p, float u_pick, const vec2& u, LightSample& out) const {
        if (k < m_uniform.size() && m_uniform[k].kind != UniformLight::Kind::None) {
            sample_uniform(m_uniform[k], u, out);
            return true;
        }
        return sample_any(k, p, u_pick, u, out);
    }

    /// sample() at n <= kLanes points at once: the same values, bit for bit (ok[i]: sample's
    /// result). A light that needs nothing of the point is sampled for all lanes in a loop of
    /// fixed width that the compiler turns into vector code (the camera_ray.h pattern); the
    /// others go lane by lane.
    static constexpr int kLanes = 16;
    void sample_lanes(size_t k, const vec3* p, const float* u_pick, const vec2* u, int n,
                      LightSample* out, bool* ok) const;

    /// Whether sample(k, ...) reads u_pick (a light is picked per sample) and u (it is not a
    /// delta light): the integrator skips the sampler dimensions it would not read.
    bool reads_pick(size_t) const { return !m_sample_all; }
    bool reads_position(size_t k) const { return !m_sample_all || !m_delta[k]; }
    /// Whether the k-th light's shadow rays from nearby points travel together (one direction
    /// or one target: sun, point, spot, rect), so that a packet query pays; false for
    /// environments (directions all over the sphere) and when a light is picked per sample.
    bool coherent_shadows(size_t k) const {
        return m_sample_all && m_lights[k].type != LightType::Environment;
    }
    /// A light whose samples need nothing of the shading point but the 2D value: a sun (a
    /// direction, or a cone around it) or a constant environment (the sphere); `kind` None for
    /// every other light, and when a light is picked per sample.
    struct UniformLight {
        enum class Kind { None, Direction, Cone, Sphere } kind = Kind::None;
        Frame frame;           ///< Direction, Cone: z towards the light
        float cos_max = 1.0f;  ///< Cone: cosine of its half angle
        Color li{0.0f};        ///< sample()'s LightSample::li
        float pdf = 0.0f;      ///< sample()'s LightSample::pdf
    };

    /// Radiance arriving along an escaped ray (environment + sun discs), and the MIS pdf of
    /// light sampling having produced that direction (including the light choice).
    Color escaped(const vec3& dir, float& pdf_light) const {
        if (m_escape_reads_direction) return escaped_along(dir, pdf_light);
        pdf_light = m_escape_pdf;  // constant skies only: the same along every direction
        return m_escape_radiance;
    }
    /// Whether escaped() reads its direction (an environment map or a sun disc); when not, it
    /// need not be a unit vector.
    bool escaped_reads_direction() const { return m_escape_reads_direction; }

    /// What the ray sees of the rect lights it crosses before t_max. A rect light is an emitter
    /// without a surface: every ray passes through it (shadow rays too, they do not see it), so
    /// the ray adds the radiance of each one it crosses from the front (or of a two-sided one)
    /// and goes on. Each light's radiance is weighted against light sampling with the power
    /// heuristic and bsdf_pdf, the solid-angle pdf of the BSDF sample that made the ray, unless
    /// `specular` (a camera ray or a delta lobe: no light sample could have made it).
    /// (Inline, so that a scene without rect lights pays no call per ray.)
    Color area_emission(const vec3& origin, const vec3& dir, float t_max, bool specular,
                        float bsdf_pdf) const {
        return m_has_rect ? rect_emission(origin, dir, t_max, specular, bsdf_pdf) : Color(0.0f);
    }

    /// The punctual/directional lights, for the raster integrator: direction towards each.
    const std::vector<Light>& lights() const { return m_lights; }

  private:
    /// uniform_light(k), worked out once per light when the set is made.
    UniformLight make_uniform_light(size_t k) const;
    /// sample() by its definition, for every kind of light.
    bool sample_any(size_t k, const vec3& p, float u_pick, const vec2& u, LightSample& out) const;
    /// sample_any's values for a light that needs nothing of the point.
    static void sample_uniform(const UniformLight& l, const vec2& u, LightSample& out) {
        out = LightSample{};
        using Kind = UniformLight::Kind;
        if (l.kind == Kind::Direction)
            out.wi = l.frame.z;
        else if (l.kind == Kind::Cone)
            out.wi = l.frame.to_world(sample_uniform_cone(u, l.cos_max));
        else
            out.wi = sample_uniform_sphere(u);
        out.li = l.li;
        out.pdf = l.pdf;
        out.delta = l.kind == Kind::Direction;
        out.distance = kInfinity;
    }
    /// escaped() by its definition: the sum over the environments and sun discs.
    Color escaped_along(const vec3& dir, float& pdf_light) const;
    /// area_emission when the scene has rect lights.
    Color rect_emission(const vec3& origin, const vec3& dir, float t_max, bool specular,
                        float bsdf_pdf) const;
    /// Per-light constants computed once (sun disc cone and frame).
    struct Prepared {
        Frame frame;           ///< z towards the light (directional)
        float cos_max = 1.0f;  ///< sun disc half-angle cosine
        Color radiance{0.0f};  ///< sun disc radiance
    };
    struct Env {
        Color constant{0.0f};
        int width = 0, height = 0;
        std::vector<float> rgb;
        Distribution2D distribution;
        mat3 rotation{1.0f};
    };
    Color env_radiance(const Env& env, const vec3& dir) const;
    float env_pdf(const Env& env, const vec3& dir) const;

    /// Probability that light sampling chose a given light.
    float pick_pdf() const { return m_sample_all ? 1.0f : 1.0f / float(m_lights.size()); }

    std::vector<Light> m_lights;
    bool m_sample_all = true;
    bool m_has_rect = false;  ///< any rectangular area light (area_emission has work)
    bool m_escape_reads_direction = false;
    Color m_escape_radiance{0.0f};  ///< escaped() when it does not read its direction
    float m_escape_pdf = 0.0f;
    std::vector<UniformLight> m_uniform;  ///< uniform_light(k) per light, for sample()
    std::vector<Env> m_envs;              ///< one per light (empty for non-environment lights)
    std::vector<Prepared> m_prepared;     ///< one per light
    std::vector<char> m_delta;            ///< one per light: a point, spot or zero-diameter sun
};

/// Lat-long mapping: direction (world, +Y up) <-> (u, v) with v = 0 at +Y and u = 0.5
/// looking along -Z (docs/conventions.md).
vec2 direction_to_latlong(const vec3& dir);
vec3 latlong_to_direction(const vec2& uv);

}  // namespace relief
