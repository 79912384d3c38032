// renderer/scene/scene.cpp
#include "renderer/scene/scene.h"

#include <algorithm>
#include <glm/gtc/matrix_transform.hpp>

namespace relief {

glm::uvec3 Mesh::grid_triangle(size_t prim) const {
    // The last grid whose first triangle is at most prim.
    const auto it = std::upper_bound(grids.begin(), grids.end(), prim,
                                     [](size_t p, const Grid& g) { return p < g.first_triangle; });
    const Grid& g = *(it - 1);
    const size_t local = prim - g.first_triangle, cell = local / 2;
    const uint32_t w = g.width;
    const uint32_t i = uint32_t(cell % (w - 1)), j = uint32_t(cell / (w - 1));
    const auto at = [&](uint32_t x, uint32_t y) { return g.first_vertex + y * w + x; };
    if (local % 2 == 0) return glm::uvec3(at(i, j), at(i + 1, j), at(i, j + 1));
    return glm::uvec3(at(i + 1, j + 1), at(i, j + 1), at(i + 1, j));
}

namespace {

/// The enum value whose name (in the enum's order) is `name`; false for anything else.
template <class E>
bool parse_by_name(const std::vector<std::string>& names, const std::string& name, E& out) {
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end()) return false;
    out = E(it - names.begin());
    return true;
}

template <class E>
const char* name_of(const std::vector<std::string>& names, E value) {
    const size_t i = size_t(value);
    return i < names.size() ? names[i].c_str() : "?";
}

}  // namespace

const std::vector<std::string>& normal_policy_names() {
    static const std::vector<std::string> kNames = {"leave", "flip", "bend", "microfacet"};
    return kNames;
}

const char* normal_policy_name(NormalPolicy policy) {
    return name_of(normal_policy_names(), policy);
}

bool parse_normal_policy(const std::string& name, NormalPolicy& policy) {
    return parse_by_name(normal_policy_names(), name, policy);
}

const std::vector<std::string>& texture_filter_names() {
    static const std::vector<std::string> kNames = {"footprint", "point"};
    return kNames;
}

const char* texture_filter_name(TextureFilter filter) {
    return name_of(texture_filter_names(), filter);
}

bool parse_texture_filter(const std::string& name, TextureFilter& filter) {
    return parse_by_name(texture_filter_names(), name, filter);
}

const std::vector<std::string>& background_names() {
    static const std::vector<std::string> kNames = {"env", "black", "transparent"};
    return kNames;
}

const char* background_name(Background background) {
    return name_of(background_names(), background);
}

bool parse_background(const std::string& name, Background& background) {
    return parse_by_name(background_names(), name, background);
}

float footprint_scale(TextureFilter filter, int spp) {
    if (filter == TextureFilter::Point) return 0.0f;
    return std::max(0.125f, 1.0f / std::sqrt(float(std::max(spp, 1))));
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
    cam.framing = true;
    cam.yfov = glm::radians(40.0f);
    const float tan_v = std::tan(0.5f * cam.yfov);
    const float tan_h = tan_v * (aspect_ratio > 0.0f ? aspect_ratio : 1.0f);
    // Seen from the front (+Z, glTF's forward-facing convention) and slightly above, as close
    // as keeps the eight corners of the bounding box inside both fields of view: a corner at
    // (x, y) across and z towards the eye is inside when |x| <= (d - z) tan_h and
    // |y| <= (d - z) tan_v.
    const vec3 back = glm::normalize(vec3(0.0f, 0.35f, 1.0f));
    const vec3 right = glm::normalize(glm::cross(vec3(0, 1, 0), back));
    const vec3 up = glm::cross(back, right);
    float distance = 0.0f, nearest = 0.0f;
    for (int k = 0; k < 8; ++k) {
        const vec3 corner((k & 1) ? hi.x : lo.x, (k & 2) ? hi.y : lo.y, (k & 4) ? hi.z : lo.z);
        const vec3 r = corner - centre;
        const float x = glm::dot(r, right), y = glm::dot(r, up), z = glm::dot(r, back);
        distance = std::max({distance, z + std::abs(x) / tan_h, z + std::abs(y) / tan_v});
        nearest = std::max(nearest, z);
    }
    // A 5 % margin, and never inside the box (a flat box's corners allow d close to z).
    distance = std::max(distance * 1.05f, nearest + 0.1f * radius);
    const vec3 eye = centre + back * distance;
    cam.camera_to_world = glm::inverse(glm::lookAt(eye, centre, vec3(0, 1, 0)));
    cam.znear = std::max(1e-4f, distance - radius) * 0.01f;
    cam.focus_distance = distance;
    return cam;
}

}  // namespace relief
