// renderer/compare/sweep.cpp
#include "renderer/compare/sweep.h"

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

#include "renderer/util/error.h"

namespace relief {

Orbit orbit_of(const Camera& base, const Scene& scene) {
    const vec3 eye(base.camera_to_world[3]);
    const vec3 forward = -glm::normalize(vec3(base.camera_to_world[2]));
    float distance = base.focus_distance;
    if (!(distance > 0.0f)) {
        vec3 lo, hi;
        scene.bounds(lo, hi);
        distance = std::max(glm::dot(0.5f * (lo + hi) - eye, forward), 1e-3f);
    }
    Orbit o;
    o.target = eye + forward * distance;
    o.distance = distance;
    const vec3 away = eye - o.target;  // from the target towards the camera
    o.azimuth = glm::degrees(std::atan2(away.x, away.z));
    o.yfov = base.yfov;
    o.znear = base.znear;
    return o;
}

std::string sweep_camera_name(float elevation, float azimuth) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "e%g_a%g", double(elevation), double(azimuth));
    return buf;
}

std::vector<SweepCamera> make_sweep(const Orbit& orbit, const std::vector<float>& elevations,
                                    const std::vector<float>& azimuths) {
    std::vector<SweepCamera> out;
    for (float e : elevations) {
        if (!(e >= -90.0f && e <= 90.0f))
            throw InputError("--elevations: " + std::to_string(e) +
                             " is outside [-90, 90] degrees");
        for (float a : azimuths) {
            if (!std::isfinite(a)) throw InputError("--azimuths: not a finite angle");
            const float el = glm::radians(e), az = glm::radians(orbit.azimuth + a);
            const vec3 horizontal(std::sin(az), 0.0f, std::cos(az));  // target -> camera
            const vec3 eye = orbit.target + orbit.distance * (std::cos(el) * horizontal +
                                                              vec3(0.0f, std::sin(el), 0.0f));
            // Near the poles world up is parallel to the view; use the direction of travel.
            const vec3 up =
                std::abs(e) > 89.0f ? -horizontal * (e > 0 ? 1.0f : -1.0f) : vec3(0.0f, 1.0f, 0.0f);
            SweepCamera c;
            c.name = sweep_camera_name(e, a);
            for (const SweepCamera& other : out)
                if (other.name == c.name)
                    throw InputError("--elevations / --azimuths: the camera " + c.name +
                                     " appears twice");
            c.elevation = e;
            c.azimuth = a;
            c.camera.name = c.name;
            c.camera.camera_to_world = glm::inverse(glm::lookAt(eye, orbit.target, up));
            c.camera.yfov = orbit.yfov;
            c.camera.znear = orbit.znear;
            c.camera.focus_distance = orbit.distance;
            out.push_back(c);
        }
    }
    return out;
}

}  // namespace relief
