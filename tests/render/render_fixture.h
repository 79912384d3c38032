// tests/render/render_fixture.h: building small analytic scenes in code and rendering them.
#pragma once

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "renderer/accel/accel.h"
#include "renderer/integrators/render.h"
#include "renderer/scene/shapes.h"
#include "renderer/shading/plugin.h"

namespace relief::test {

/// Adds a material with the given BSDF plugin and JSON parameters; returns its index.
inline int add_material(Scene& scene, const std::string& plugin, const nlohmann::json& params,
                        bool double_sided = false) {
    ProblemList problems;
    auto p = create_plugin(plugin, PluginKind::Bsdf, params, "test", "material", "",
                           *scene.textures, problems);
    EXPECT_TRUE(problems.empty()) << (problems.empty() ? "" : problems.items().front());
    Material m;
    m.name = plugin;
    m.bsdf = std::dynamic_pointer_cast<const BsdfPlugin>(p);
    m.double_sided = double_sided;
    scene.materials.push_back(m);
    return int(scene.materials.size() - 1);
}

/// Creates a detail plugin; the test fails (and nullptr is returned) when the parameters are
/// refused.
inline std::shared_ptr<const DetailPlugin> make_detail(Scene& scene, const std::string& plugin,
                                                       const nlohmann::json& params) {
    ProblemList problems;
    auto p = create_plugin(plugin, PluginKind::Detail, params, "test", "detail", "",
                           *scene.textures, problems);
    EXPECT_TRUE(problems.empty()) << (problems.empty() ? "" : problems.items().front());
    return std::dynamic_pointer_cast<const DetailPlugin>(p);
}

/// Appends a detail plugin to a material's stack.
inline void add_detail(Scene& scene, int material, const std::string& plugin,
                       const nlohmann::json& params) {
    scene.materials[size_t(material)].detail.push_back(make_detail(scene, plugin, params));
}

inline Scene empty_scene() {
    Scene scene;
    scene.source = "test scene";
    scene.textures = std::make_shared<TextureStore>();
    return scene;
}

/// Camera at `eye` looking at `target`.
inline Camera look_at(const vec3& eye, const vec3& target, float yfov_degrees,
                      const vec3& up = vec3(0, 1, 0)) {
    Camera c;
    c.name = "test";
    const vec3 f = glm::normalize(target - eye);
    const vec3 r = glm::normalize(glm::cross(f, up));
    const vec3 u = glm::cross(r, f);
    c.camera_to_world = mat4(vec4(r, 0), vec4(u, 0), vec4(-f, 0), vec4(eye, 1));
    c.yfov = glm::radians(yfov_degrees);
    return c;
}

inline Film render_scene(const Scene& scene, int threads = 0) {
    Accel accel(scene);
    RenderOptions options;
    options.threads = threads;
    RenderStats stats;
    return render(scene, accel, scene.settings, options, stats);
}

/// Adds a sun (directional light of irradiance `sun` travelling along `direction`) and a
/// uniform environment of radiance `sky`.
inline void add_sun_and_sky(Scene& scene, const vec3& direction, float sun, float sky) {
    Light s;
    s.type = LightType::Directional;
    s.direction = glm::normalize(direction);
    s.intensity = sun;
    Light env;
    env.type = LightType::Environment;
    env.intensity = sky;
    scene.lights.push_back(s);
    scene.lights.push_back(env);
}

/// Channel index of a named film channel ("R", "position.X", ...).
inline int film_channel(const std::string& name) {
    int c = 0;
    for (const Layer& l : Film::layers())
        for (const std::string& ch : l.channels) {
            if ((l.name.empty() ? ch : l.name + "." + ch) == name) return c;
            ++c;
        }
    ADD_FAILURE() << "no film channel " << name;
    return 0;
}

/// Mean of a channel over the fully covered pixels (coverage 1); their count in `count`.
inline double mean_over_covered(const Film& film, const std::string& channel, int& count) {
    const int c = film_channel(channel), a = film_channel("A");
    double sum = 0.0;
    count = 0;
    for (int y = 0; y < film.height(); ++y)
        for (int x = 0; x < film.width(); ++x)
            if (film.at(x, y, a) == 1.0f) {
                sum += film.at(x, y, c);
                ++count;
            }
    return count > 0 ? sum / count : 0.0;
}

/// Renders the scene with packet queries (the default) and one ray at a time, and expects the
/// same image and ray counts. Embree's packet and single-ray triangle tests may round
/// differently for a ray that grazes an edge, so up to 1 % of the values may differ; a mistake
/// in the packet path (a sample's dimensions, keys, light order) changes nearly all of them.
/// Returns how many values differ.
/// `width` narrows the packets (Accel::limit_packet_width) to test the 8-wide queries too.
/// A grazing ray that turns from a hit into a miss also changes the path's ray count: those may
/// differ by 0.1 %.
inline size_t expect_packets_match(const Scene& scene, int width = Accel::kPacketSize) {
    Accel accel(scene);
    accel.limit_packet_width(width);
    RenderOptions options;
    RenderStats with_stats, without_stats;
    options.packets = true;
    const Film with = render(scene, accel, scene.settings, options, with_stats);
    options.packets = false;
    const Film without = render(scene, accel, scene.settings, options, without_stats);
    EXPECT_NEAR(double(with_stats.rays), double(without_stats.rays), 1e-3 * without_stats.rays);
    EXPECT_NEAR(double(with_stats.shadow_rays), double(without_stats.shadow_rays),
                1e-3 * without_stats.shadow_rays);
    EXPECT_EQ(with.pixels().size(), without.pixels().size());
    if (with.pixels().size() != without.pixels().size()) return with.pixels().size();
    size_t differ = 0;
    float worst = 0.0f;
    for (size_t i = 0; i < with.pixels().size(); ++i) {
        const float a = with.pixels()[i], b = without.pixels()[i];
        if (a != b) ++differ;
        worst = std::max(worst, std::abs(a - b) / std::max(1.0f, std::abs(b)));
    }
    std::printf("packets against single rays: %zu of %zu values differ, worst %.3g\n", differ,
                with.pixels().size(), double(worst));
    EXPECT_LE(differ, with.pixels().size() / 100);
    return differ;
}

}  // namespace relief::test
