// renderer/integrators/camera_ray.h: pinhole camera rays with ray differentials, the pixel
// filter, and the start of a pixel's samples (one at a time, or a packet's worth at once).
#pragma once

#include "renderer/accel/accel.h"
#include "renderer/math/sampler.h"

namespace relief {

/// A primary ray plus the directions of the rays one footprint to the right and one footprint
/// down (Igehy 1999), all from the same origin: a footprint is footprint_scale() of a pixel
/// (0: the offset rays are the ray itself, and lookups are point-sampled). The offset
/// directions are not normalised: only their intersections with the tangent plane are used.
struct CameraRay {
    Ray ray;
    vec3 dir_dx{0.0f}, dir_dy{0.0f};
    /// How fast the unit ray direction turns per pixel step, the mean over x and y (radians per
    /// pixel, of a whole pixel whatever the footprint): Cycles' compact ray differential, which
    /// times the hit distance is the width of a pixel at the hit (ShadingPoint::pixel_width).
    float spread = 0.0f;
    /// False for a zero footprint (TextureFilter::Point): dir_dx and dir_dy are the ray itself,
    /// and the shading point gets no uv derivatives (their rounding residue would otherwise
    /// reach the texture lookups as a tiny footprint, which OIIO magnifies bicubically).
    bool footprint = true;
};

/// Precomputed pinhole projection for an image of the given size.
class PinholeCamera {
  public:
    /// `footprint` is the width of a sample's ray differentials in pixels (footprint_scale()).
    PinholeCamera(const Camera& camera, int width, int height, float footprint = 1.0f) {
        const float aspect = float(width) / float(height);
        const float tan_half = std::tan(0.5f * camera.yfov);
        m_origin = vec3(camera.camera_to_world[3]);
        const mat3 rot(camera.camera_to_world);
        const vec3 right = glm::normalize(rot[0]), up = glm::normalize(rot[1]);
        const vec3 forward = -glm::normalize(rot[2]);
        m_dx = right * (2.0f * tan_half * aspect / float(width));
        m_dy = -up * (2.0f * tan_half / float(height));
        m_corner = forward - right * (tan_half * aspect) + up * tan_half;
        m_footprint_dx = m_dx * footprint;
        m_footprint_dy = m_dy * footprint;
        m_has_footprint = footprint > 0.0f;
        m_dx_len = glm::length(m_dx);
        m_dy_len = glm::length(m_dy);
        m_dx_unit = m_dx / m_dx_len;
        m_dy_unit = m_dy / m_dy_len;
        m_forward = forward;
        m_znear = camera.znear;
    }
    /// Ray through film position (x, y) in pixels, (0,0) being the top-left image corner.
    CameraRay generate(float x, float y) const {
        CameraRay r;
        const vec3 d = m_corner + m_dx * x + m_dy * y;
        r.ray.origin = m_origin;
        const float inv_len = 1.0f / glm::length(d);
        r.ray.dir = d * inv_len;
        // d(dir)/dx = (m_dx - (m_dx . dir) dir) / |d|: the part of the step across the ray.
        const float cx = glm::dot(m_dx_unit, r.ray.dir), cy = glm::dot(m_dy_unit, r.ray.dir);
        r.spread = 0.5f * inv_len *
                   (m_dx_len * std::sqrt(std::max(0.0f, 1.0f - cx * cx)) +
                    m_dy_len * std::sqrt(std::max(0.0f, 1.0f - cy * cy)));
        // tmin so that the near plane (along the view axis) clips the scene.
        r.ray.tmin = m_znear / std::max(glm::dot(r.ray.dir, m_forward), 1e-6f);
        r.dir_dx = d + m_footprint_dx;
        r.dir_dy = d + m_footprint_dy;
        r.footprint = m_has_footprint;
        return r;
    }
    /// generate() for film positions (x[i], y[i]) at once, lane by lane in loops of a fixed
    /// width that the compiler turns into vector code (with AVX-512, one vector square root and
    /// two vector divisions for a packet's 16 rays instead of 16 chains of them): the rays
    /// themselves are generate()'s. x and y hold PixelSampler::kBatch values, all of them read;
    /// out[i] is written for i < count (0 <= count <= kBatch).
    void generate_batch(const float* x, const float* y, int count, CameraRay* out) const {
        constexpr int W = PixelSampler::kBatch;
        // Lane by lane into arrays of one component each, which vectorizes; then into the rays.
        float dir[3][W], dir_dx[3][W], dir_dy[3][W], tmin[W], spread[W];
        for (int i = 0; i < W; ++i) {
            const CameraRay r = generate(x[i], y[i]);
            for (int c = 0; c < 3; ++c) {
                dir[c][i] = r.ray.dir[c];
                dir_dx[c][i] = r.dir_dx[c];
                dir_dy[c][i] = r.dir_dy[c];
            }
            tmin[i] = r.ray.tmin;
            spread[i] = r.spread;
        }
        for (int i = 0; i < count && i < W; ++i) {
            CameraRay& r = out[i];
            r.ray.origin = m_origin;
            r.ray.dir = vec3(dir[0][i], dir[1][i], dir[2][i]);
            r.ray.tmin = tmin[i];
            r.ray.tmax = kInfinity;
            r.dir_dx = vec3(dir_dx[0][i], dir_dx[1][i], dir_dx[2][i]);
            r.dir_dy = vec3(dir_dy[0][i], dir_dy[1][i], dir_dy[2][i]);
            r.spread = spread[i];
            r.footprint = m_has_footprint;
        }
    }
    const vec3& origin() const { return m_origin; }
    const vec3& forward() const { return m_forward; }

  private:
    vec3 m_origin, m_corner, m_dx, m_dy, m_forward;
    vec3 m_footprint_dx, m_footprint_dy;  ///< m_dx, m_dy times the footprint
    vec3 m_dx_unit, m_dy_unit;            ///< their directions
    bool m_has_footprint = true;
    float m_dx_len, m_dy_len;  ///< and lengths
    float m_znear;
};

/// Offset of a sample within its pixel, importance-sampled from the pixel filter so that every
/// sample has weight 1 (pbrt-v4 "filter importance sampling"). Box: uniform in the pixel.
/// Gaussian: radially truncated at `radius` pixels, sigma = radius / 3.
class PixelFilter {
  public:
    PixelFilter(FilterKind kind, float radius)
        : m_box(kind == FilterKind::Box),
          m_two_sigma2(2.0f * sqr(radius / 3.0f)),
          m_truncation(1.0f - std::exp(-radius * radius / m_two_sigma2)) {}
    vec2 offset(const vec2& u) const { return m_box ? u : gaussian_offset(u); }
    /// Film positions (px, py) + offset(u[i]) for all i < PixelSampler::kBatch (u, x and y hold
    /// that many values), lane by lane in a loop the compiler vectorizes (log_positive,
    /// sincos_turns: no calls).
    void positions_batch(float px, float py, const vec2* u, float* x, float* y) const {
        constexpr int W = PixelSampler::kBatch;
        if (m_box) {
            for (int i = 0; i < W; ++i) x[i] = px + u[i].x, y[i] = py + u[i].y;
            return;
        }
        for (int i = 0; i < W; ++i) {
            const vec2 offset = gaussian_offset(u[i]);
            x[i] = px + offset.x;
            y[i] = py + offset.y;
        }
    }

  private:
    vec2 gaussian_offset(const vec2& u) const {
        // 1 - u.x m_truncation >= 1 - m_truncation = exp(-4.5): positive and normal.
        const float rho = std::sqrt(-m_two_sigma2 * log_positive(1.0f - u.x * m_truncation));
        float s, c;
        sincos_turns(u.y, s, c);
        return vec2(0.5f) + rho * vec2(c, s);
    }

    bool m_box;
    float m_two_sigma2;  ///< 2 sigma^2
    float m_truncation;  ///< the Gaussian's mass within the radius
};

/// Sample `index` of `spp` of pixel (x, y), whose PixelSampler::pixel_key is `pixel_key`:
/// its sampler, and the camera ray through the filter's offset.
inline CameraRay start_camera_sample(const PinholeCamera& camera, const PixelFilter& filter,
                                     SamplerKind kind, uint32_t pixel_key, int x, int y,
                                     uint32_t index, uint32_t spp, PixelSampler& sampler) {
    sampler = PixelSampler(kind, pixel_key, index, spp);
    const vec2 offset = filter.offset(sampler.get_2d());
    return camera.generate(float(x) + offset.x, float(y) + offset.y);
}

/// start_camera_sample for samples first, ..., first + count - 1 (count is clamped to
/// [0, PixelSampler::kBatch]): the same samplers and rays, bit for bit, a packet's worth at
/// once. Writes samplers[0, count) and rays[0, count).
inline void start_camera_samples(const PinholeCamera& camera, const PixelFilter& filter,
                                 SamplerKind kind, uint32_t pixel_key, int x, int y, uint32_t first,
                                 int count, uint32_t spp, PixelSampler* samplers, CameraRay* rays) {
    constexpr int W = PixelSampler::kBatch;
    count = std::clamp(count, 0, W);
    vec2 u[W];
    for (int i = count; i < W; ++i) u[i] = vec2(0.5f);  // lanes past count: computed, unused
    PixelSampler::start_batch(kind, pixel_key, first, count, spp, samplers, u);
    float fx[W], fy[W];
    filter.positions_batch(float(x), float(y), u, fx, fy);
    camera.generate_batch(fx, fy, count, rays);
}

}  // namespace relief
