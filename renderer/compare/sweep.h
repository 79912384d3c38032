// renderer/compare/sweep.h: the cameras of a comparison sweep, orbiting what a scene camera
// looks at, and the units of work (mode x camera) that a comparison is split into.
#pragma once

#include <string>
#include <vector>

#include "renderer/scene/scene.h"

namespace relief {

/// The point a sweep orbits and how far from it the cameras stay.
struct Orbit {
    vec3 target{0.0f};
    float distance = 1.0f;
    float azimuth = 0.0f;  ///< degrees, of the base camera (0 = on +Z of the target, 90 = +X)
    float yfov = 0.8f;
    float znear = 1e-3f;
};

/// The orbit of `base`: its focus point (focus_distance along its view axis; when unknown,
/// the point of the axis nearest to the scene's bounding-box centre) and its azimuth.
Orbit orbit_of(const Camera& base, const Scene& scene);

/// One camera of a sweep.
struct SweepCamera {
    std::string name;        ///< "e30_a0": elevation and azimuth offset in degrees
    float elevation = 0.0f;  ///< degrees above the target's horizontal plane (90 = top view)
    float azimuth = 0.0f;    ///< degrees, offset from the base camera's azimuth
    Camera camera;
};

/// The cameras for every elevation x azimuth offset, elevations outermost. The image's up is
/// world +Y, except looking straight down, where it is the horizontal direction away from
/// the viewer. Throws InputError for elevations outside [-90, 90].
std::vector<SweepCamera> make_sweep(const Orbit& orbit, const std::vector<float>& elevations,
                                    const std::vector<float>& azimuths);

/// The name of a camera at this elevation and azimuth offset ("e5_a-30", "e12.5_a0").
std::string sweep_camera_name(float elevation, float azimuth);

}  // namespace relief
