// tests/render/normal_policy_test.cpp: the geometric-normal consistency policy, measured.
//
// A white Lambertian plane under a uniform white environment reflects radiance exactly 1 in
// every direction, whatever relief it has (an energy-conserving surface in a furnace). A
// normal-mapped plane is not a real surface: where the shading normal faces away from the
// viewer the path turns black ("leave"), and elsewhere light under the shading hemisphere is
// lost. The policy that keeps the plane's mean radiance closest to 1 at grazing views is the
// default; this test measures all three and requires the default to be the best one.
#include <iostream>

#include "renderer/integrators/surface.h"
#include "tests/render/render_fixture.h"

namespace relief::test {
namespace {

struct PolicyError {
    double energy_error = 0.0;   ///< |mean L - 1| over the plane's pixels (noise averages out)
    double dark_fraction = 0.0;  ///< pixels below 0.5 ("black fringes")
};

PolicyError furnace(NormalPolicy policy, float elevation_degrees) {
    Scene scene = empty_scene();
    const int material = add_material(scene, "diffuse", {{"reflectance", {1.0, 1.0, 1.0}}});
    add_detail(scene, material, "normal_map",
               {{"pattern", "bricks"},
                {"pattern_depth", 0.04},
                {"pattern_extent", {1.0, 1.0, 1.0}},
                {"pattern_resolution", 512}});
    Mesh plane = make_plane(40.0f, 1);
    for (vec2& uv : plane.uvs[0]) uv *= 40.0f;  // 1 m bricks tiles
    plane.material = material;
    scene.meshes.push_back(plane);
    Light env;
    env.type = LightType::Environment;
    env.intensity = 1.0f;
    scene.lights.push_back(env);
    const float e = glm::radians(elevation_degrees);
    const vec3 target(0.0f);
    scene.cameras.push_back(
        look_at(target + 3.0f * vec3(0.0f, std::sin(e), std::cos(e)), target, 20.0f));
    scene.settings.width = scene.settings.height = 64;
    scene.settings.spp = 32;
    scene.settings.max_depth = 8;
    scene.settings.normal_policy = policy;
    const Film film = render_scene(scene);
    PolicyError r;
    int n = 0;
    for (int y = 0; y < film.height(); ++y)
        for (int x = 0; x < film.width(); ++x) {
            if (film.at(x, y, film_channel("A")) != 1.0f) continue;
            const double l = film.at(x, y, film_channel("G"));
            r.energy_error += l;
            r.dark_fraction += l < 0.5;
            ++n;
        }
    EXPECT_GT(n, 1000);
    r.energy_error = std::abs(r.energy_error / n - 1.0);
    r.dark_fraction /= n;
    return r;
}

TEST(NormalPolicy, DefaultIsTheMostEnergyConservingInAFurnace) {
    const NormalPolicy policies[] = {NormalPolicy::Leave, NormalPolicy::Flip, NormalPolicy::Bend};
    double best_error = 1e9;
    NormalPolicy best = NormalPolicy::Leave;
    for (NormalPolicy p : policies) {
        double total = 0.0;
        for (float elevation : {10.0f, 30.0f}) {
            const PolicyError r = furnace(p, elevation);
            std::cout << normal_policy_name(p) << " at " << elevation
                      << " degrees: |mean L - 1| = " << r.energy_error
                      << ", dark pixels = " << 100.0 * r.dark_fraction << "%\n";
            total += r.energy_error;
        }
        if (total < best_error) best_error = total, best = p;
    }
    EXPECT_EQ(normal_policy_name(RenderSettings().normal_policy),
              std::string(normal_policy_name(best)))
        << "the measured best policy is not the default";
}

TEST(NormalPolicy, EveryPolicyLeavesWoAboveTheShadingHorizon) {
    // A shading normal tilted 80 degrees away from a viewer at 30 degrees elevation.
    for (NormalPolicy p : {NormalPolicy::Flip, NormalPolicy::Bend}) {
        ShadingPoint sp;
        sp.n_geometric = sp.n_smooth = vec3(0, 1, 0);
        sp.wo = glm::normalize(vec3(0.0f, 0.5f, 0.866f));
        const float tilt = glm::radians(80.0f);
        sp.n_shading = vec3(0.0f, std::cos(tilt), -std::sin(tilt));
        apply_normal_policy(p, sp);
        EXPECT_GT(glm::dot(sp.wo, sp.n_shading), 0.0f) << normal_policy_name(p);
        EXPECT_NEAR(glm::length(sp.n_shading), 1.0f, 1e-5f);
        if (p == NormalPolicy::Bend) {
            // The mirror direction of wo is just above the geometric surface (Cycles' rule).
            const vec3 r = 2.0f * glm::dot(sp.wo, sp.n_shading) * sp.n_shading - sp.wo;
            EXPECT_NEAR(glm::dot(r, sp.n_geometric), 0.01f, 1e-4f);
        }
    }
    // Leave keeps it.
    ShadingPoint sp;
    sp.n_geometric = sp.n_smooth = vec3(0, 1, 0);
    sp.wo = vec3(0, 1, 0);
    sp.n_shading = glm::normalize(vec3(0.2f, 0.9f, 0.1f));
    const vec3 before = sp.n_shading;
    for (NormalPolicy p : {NormalPolicy::Leave, NormalPolicy::Flip, NormalPolicy::Bend}) {
        apply_normal_policy(p, sp);
        EXPECT_EQ(sp.n_shading, before) << "a valid normal is never changed";
    }
}

}  // namespace
}  // namespace relief::test
