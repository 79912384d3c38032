// tests/render/alpha_test.cpp: glTF alphaMode coverage (MASK cutoff, stochastic BLEND) and
// back-face culling of single-sided materials.
#include <glm/gtc/matrix_transform.hpp>

#include "tests/render/render_fixture.h"

namespace relief::test {
namespace {

/// A unit-radiance sky seen through a horizontal plane of the given material from above:
/// coverage A is the fraction of camera samples the plane stopped.
Film render_plane(float alpha, AlphaMode mode, float cutoff, bool double_sided, bool from_below) {
    Scene scene = empty_scene();
    Mesh plane = make_plane(4.0f, 1);
    plane.material =
        add_material(scene, "gltf_pbr", {{"base_color", {0.5, 0.5, 0.5, alpha}}, {"metallic", 0.0}},
                     double_sided);
    scene.materials.back().alpha_mode = mode;
    scene.materials.back().alpha_cutoff = cutoff;
    scene.meshes.push_back(plane);
    const float y = from_below ? -3.0f : 3.0f;
    scene.cameras.push_back(look_at(vec3(0, y, 0), vec3(0, 0, 0), 30.0f, vec3(0, 0, -1)));
    scene.settings.width = scene.settings.height = 16;
    scene.settings.spp = 64;
    scene.settings.integrator = IntegratorKind::Aov;
    return render_scene(scene);
}

double mean_coverage(const Film& film) {
    double sum = 0.0;
    for (int y = 0; y < film.height(); ++y)
        for (int x = 0; x < film.width(); ++x) sum += film.at(x, y, film_channel("A"));
    return sum / (film.width() * film.height());
}

// With alpha-tested geometry the Accel takes a packet's rays one by one (one ray key per query
// for the stochastic test); the path integrator's packet path must still give the same image.
TEST(Alpha, PacketQueriesTraceTheSameImage) {
    Scene scene = empty_scene();
    Mesh floor = make_plane(4.0f, 1);
    floor.material = add_material(scene, "diffuse", {{"reflectance", {0.7, 0.7, 0.7}}});
    scene.meshes.push_back(floor);
    Mesh leaf = make_plane(2.0f, 1);
    leaf.material = add_material(scene, "gltf_pbr",
                                 {{"base_color", {0.2, 0.8, 0.2, 0.5}}, {"metallic", 0.0}}, true);
    scene.materials.back().alpha_mode = AlphaMode::Blend;
    transform_mesh(leaf, glm::translate(mat4(1.0f), vec3(0.0f, 1.0f, 0.0f)));
    scene.meshes.push_back(leaf);
    scene.cameras.push_back(look_at(vec3(0, 3, 0), vec3(0, 0, 0), 30.0f, vec3(0, 0, -1)));
    add_sun_and_sky(scene, vec3(-0.3f, -1.0f, -0.2f), 2.0f, 0.5f);
    scene.settings.width = scene.settings.height = 16;
    scene.settings.spp = 20;
    expect_packets_match(scene);
}

// MASK: alpha below the cutoff is fully transparent, at or above it fully opaque.
TEST(Alpha, MaskUsesTheCutoff) {
    EXPECT_EQ(mean_coverage(render_plane(0.4f, AlphaMode::Mask, 0.5f, false, false)), 0.0);
    EXPECT_EQ(mean_coverage(render_plane(0.6f, AlphaMode::Mask, 0.5f, false, false)), 1.0);
}

// BLEND is stochastic: each hit is kept with probability alpha. Over 16 x 16 x 64 = 16384
// independent decisions the coverage has a standard deviation of sqrt(0.3 * 0.7 / 16384) =
// 0.0036; the bound 0.02 is more than 5 of them.
TEST(Alpha, BlendIsStochasticCoverage) {
    EXPECT_NEAR(mean_coverage(render_plane(0.3f, AlphaMode::Blend, 0.5f, false, false)), 0.3, 0.02);
    EXPECT_EQ(mean_coverage(render_plane(0.3f, AlphaMode::Opaque, 0.5f, false, false)), 1.0);
}

// glTF: doubleSided false means back-face culling, so a single-sided plane seen from below is
// invisible; a double-sided one is seen, with its normal reversed towards the viewer.
TEST(Alpha, SingleSidedBackFacesAreCulled) {
    EXPECT_EQ(mean_coverage(render_plane(1.0f, AlphaMode::Opaque, 0.5f, false, true)), 0.0);
    const Film film = render_plane(1.0f, AlphaMode::Opaque, 0.5f, true, true);
    EXPECT_EQ(mean_coverage(film), 1.0);
    EXPECT_FLOAT_EQ(film.at(8, 8, film_channel("normal.Y")), -1.0f);
    EXPECT_FLOAT_EQ(film.at(8, 8, film_channel("geonormal.Y")), -1.0f);
}

}  // namespace
}  // namespace relief::test
