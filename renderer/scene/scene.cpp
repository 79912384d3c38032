// renderer/scene/scene.cpp
#include "renderer/scene/scene.h"

#include <glm/gtc/matrix_transform.hpp>

namespace relief {

const char* normal_policy_name(NormalPolicy policy) {
    switch (policy) {
        case NormalPolicy::Leave:
            return "leave";
        case NormalPolicy::Flip:
            return "flip";
        case NormalPolicy::Bend:
            return "bend";
    }
    return "?";
}

bool parse_normal_policy(const std::string& name, NormalPolicy& policy) {
    for (NormalPolicy p : {NormalPolicy::Leave, NormalPolicy::Flip, NormalPolicy::Bend})
        if (name == normal_policy_name(p)) {
            policy = p;
            return true;
        }
    return false;
}

void Scene::bounds(vec3& lo, vec3& hi) const {
    lo = vec3(kInfinity);
    hi = vec3(-kInfinity);
    for (const Mesh& m : meshes)
        for (const vec3& p : m.positions) {
            lo = glm::min(lo, p);
            hi = glm::max(hi, p);
        }
    if (lo.x > hi.x) lo = hi = vec3(0.0f);
}

size_t Scene::triangle_count() const {
    size_t n = 0;
    for (const Mesh& m : meshes) n += m.triangle_count();
    return n;
}

Camera make_framing_camera(const Scene& scene, float aspect_ratio) {
    vec3 lo, hi;
    scene.bounds(lo, hi);
    const vec3 centre = 0.5f * (lo + hi);
    const float radius = std::max(0.5f * glm::length(hi - lo), 1e-3f);
    Camera cam;
    cam.name = "framing";
    cam.yfov = glm::radians(40.0f);
    const float fov = aspect_ratio > 0.0f && aspect_ratio < 1.0f
                          ? 2.0f * std::atan(std::tan(0.5f * cam.yfov) * aspect_ratio)
                          : cam.yfov;
    // Far enough that the bounding sphere fits the narrower field of view, seen from the
    // front (+Z, glTF's forward-facing convention) and slightly above.
    const float distance = radius / std::sin(0.5f * fov) * 1.05f;
    const vec3 dir = glm::normalize(vec3(0.0f, 0.35f, 1.0f));
    const vec3 eye = centre + dir * distance;
    cam.camera_to_world = glm::inverse(glm::lookAt(eye, centre, vec3(0, 1, 0)));
    cam.znear = std::max(1e-4f, distance - radius) * 0.01f;
    return cam;
}

}  // namespace relief
