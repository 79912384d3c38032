// renderer/integrators/camera_ray.h: pinhole camera rays with ray differentials.
#pragma once

#include "renderer/accel/accel.h"

namespace relief {

/// A primary ray plus the directions of the rays one pixel to the right and one pixel down
/// (Igehy 1999), all from the same origin. The offset directions are not normalised: only
/// their intersections with the tangent plane are used.
struct CameraRay {
    Ray ray;
    vec3 dir_dx{0.0f}, dir_dy{0.0f};
};

/// Precomputed pinhole projection for an image of the given size.
class PinholeCamera {
  public:
    PinholeCamera(const Camera& camera, int width, int height) {
        const float aspect = float(width) / float(height);
        const float tan_half = std::tan(0.5f * camera.yfov);
        m_origin = vec3(camera.camera_to_world[3]);
        const mat3 rot(camera.camera_to_world);
        const vec3 right = glm::normalize(rot[0]), up = glm::normalize(rot[1]);
        const vec3 forward = -glm::normalize(rot[2]);
        m_dx = right * (2.0f * tan_half * aspect / float(width));
        m_dy = -up * (2.0f * tan_half / float(height));
        m_corner = forward - right * (tan_half * aspect) + up * tan_half;
        m_forward = forward;
        m_znear = camera.znear;
    }
    /// Ray through film position (x, y) in pixels, (0,0) being the top-left image corner.
    CameraRay generate(float x, float y) const {
        CameraRay r;
        const vec3 d = m_corner + m_dx * x + m_dy * y;
        r.ray.origin = m_origin;
        r.ray.dir = glm::normalize(d);
        // tmin so that the near plane (along the view axis) clips the scene.
        r.ray.tmin = m_znear / std::max(glm::dot(r.ray.dir, m_forward), 1e-6f);
        r.dir_dx = d + m_dx;
        r.dir_dy = d + m_dy;
        return r;
    }
    const vec3& origin() const { return m_origin; }
    const vec3& forward() const { return m_forward; }

  private:
    vec3 m_origin, m_corner, m_dx, m_dy, m_forward;
    float m_znear;
};

}  // namespace relief
