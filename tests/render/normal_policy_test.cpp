// tests/render/normal_policy_test.cpp: the geometric-normal consistency policy, measured.
//
// A white Lambertian plane under a uniform white environment reflects radiance exactly 1 in
// every direction, whatever relief it has (an energy-conserving surface in a furnace). A
// normal-mapped plane is not a real surface: where the shading normal faces away from the
// viewer the path turns black ("leave"), and elsewhere light under the shading hemisphere is
// lost. This test measures every policy at grazing views and checks each one's construction.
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

// The furnace measures how much energy each policy loses or gains on a strong normal map (a
// white Lambertian plane under a white sky reflects radiance 1 everywhere). The default must be
// the best of them. (It is also Cycles' fix, so that normal-mapped renders compare with Cycles'
// like with like. The construction Relief used before, the half vector of wo and its lifted
// reflection, measured 4.9 % and 6.6 % here: worse than bend, so it was not kept.)
TEST(NormalPolicy, DefaultIsTheMostEnergyConservingInAFurnace) {
    double best_error = 1e9;
    NormalPolicy best = NormalPolicy::Leave;
    double dark[3] = {0, 0, 0};
    for (NormalPolicy p : {NormalPolicy::Leave, NormalPolicy::Flip, NormalPolicy::Bend}) {
        double total = 0.0;
        for (float elevation : {10.0f, 30.0f}) {
            const PolicyError r = furnace(p, elevation);
            std::cout << normal_policy_name(p) << " at " << elevation
                      << " degrees: |mean L - 1| = " << r.energy_error
                      << ", dark pixels = " << 100.0 * r.dark_fraction << "%\n";
            total += r.energy_error;
            dark[int(p)] += r.dark_fraction;
        }
        if (total < best_error) best_error = total, best = p;
    }
    EXPECT_GT(dark[int(NormalPolicy::Leave)], 0.01) << "leave shows black fringes";
    EXPECT_EQ(dark[int(NormalPolicy::Flip)], 0.0);
    EXPECT_EQ(dark[int(NormalPolicy::Bend)], 0.0);
    EXPECT_EQ(normal_policy_name(RenderSettings().normal_policy),
              std::string(normal_policy_name(best)))
        << "the measured best policy is not the default";
}

// `microfacet` is not a shading normal but a BSDF around the material's (Schüssler et al.
// 2017): energy conserving, so the furnace reflects 1 within 1 % at both views (the stat tests
// check the BSDF itself to 1 %), and never black. It is not the default: renders compare with
// Cycles' like with like under `bend`.
TEST(NormalPolicy, MicrofacetConservesEnergyInTheFurnace) {
    for (float elevation : {10.0f, 30.0f}) {
        const PolicyError r = furnace(NormalPolicy::Microfacet, elevation);
        std::cout << "microfacet at " << elevation << " degrees: |mean L - 1| = " << r.energy_error
                  << ", dark pixels = " << 100.0 * r.dark_fraction << "%\n";
        EXPECT_LT(r.energy_error, 0.01);
        EXPECT_EQ(r.dark_fraction, 0.0);
    }
}

/// The mirror reflection of wo about n, and its height above the surface of normal ng.
float reflection_height(const vec3& wo, const vec3& n, const vec3& ng) {
    return glm::dot(2.0f * glm::dot(wo, n) * n - wo, ng);
}

// Cycles' construction, checked on many random configurations: the new normal is a unit
// vector in the plane of n and ng, on the same side of ng as n's tilt, whose reflection lies at
// exactly q; and it is the smallest such turn (every normal of that plane between n and the new
// one reflects wo lower than q).
TEST(NormalPolicy, BendLiftsTheReflectionInThePlaneOfTheNormals) {
    uint32_t state = 12345;
    const auto next = [&] {
        state = state * 1664525u + 1013904223u;
        return float(state >> 8) / float(1 << 24);
    };
    const vec3 ng(0, 1, 0);
    int bent = 0;
    for (int i = 0; i < 20000; ++i) {
        const float phi_o = 6.2831853f * next(), cos_o = 0.02f + 0.98f * next();
        const float sin_o = std::sqrt(1.0f - cos_o * cos_o);
        const vec3 wo(sin_o * std::cos(phi_o), cos_o, sin_o * std::sin(phi_o));
        const float phi_n = 6.2831853f * next(), tilt = 1.5f * next();
        const vec3 n(std::sin(tilt) * std::cos(phi_n), std::cos(tilt),
                     std::sin(tilt) * std::sin(phi_n));
        const float q = std::min(0.9f * cos_o, 0.01f);
        const vec3 m = lift_reflection(ng, wo, n, q);
        ASSERT_NEAR(glm::length(m), 1.0f, 1e-4f);
        if (reflection_height(wo, n, ng) >= q) {
            EXPECT_EQ(m, n) << "a valid normal is never changed";
            continue;
        }
        ++bent;
        // In the plane of n and ng, tilted the same way, less than n.
        EXPECT_NEAR(glm::dot(m, glm::normalize(glm::cross(ng, n))), 0.0f, 1e-4f);
        EXPECT_GE(glm::dot(m - glm::dot(m, ng) * ng, n - glm::dot(n, ng) * ng), -1e-6f);
        EXPECT_GT(glm::dot(m, ng), glm::dot(n, ng) - 1e-5f);
        EXPECT_NEAR(reflection_height(wo, m, ng), q, 2e-3f)
            << "wo " << wo.x << " " << wo.y << " " << wo.z;
        // The smallest turn: halfway between n and m the reflection is still too low.
        const float tilt_m = std::acos(std::clamp(m.y, -1.0f, 1.0f));
        const vec3 x = glm::normalize(n - n.y * ng);
        const float mid = 0.5f * (tilt + tilt_m);
        if (tilt - tilt_m > 1e-3f) {
            EXPECT_LT(reflection_height(wo, std::sin(mid) * x + std::cos(mid) * ng, ng), q);
        }
    }
    EXPECT_GT(bent, 2000) << "the random cases must exercise the fix";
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
            // The mirror direction of wo is just above the geometric surface (Cycles' rule),
            // and the normal stays in the plane of the normals.
            EXPECT_NEAR(reflection_height(sp.wo, sp.n_shading, sp.n_geometric), 0.01f, 1e-4f);
            EXPECT_NEAR(sp.n_shading.x, 0.0f, 1e-6f) << "in plane";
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
