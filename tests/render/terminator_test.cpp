// tests/render/terminator_test.cpp: the `terminator` shadowing terms of `diffuse` and
// `gltf_pbr` (renderer/shading/terminator.h), rendered and checked against closed forms.
//
// The scene: a flat plane (smooth normal N = +y) whose constant normal map tilts the shading
// normal Ns by 40 degrees, seen from straight above, lit by a sun (direct light only). Its
// radiance is exactly reflectance / pi * E * cos(Ns, wi) * G(N, Ns, wi), with G the term's
// shadowing of the light direction wi; the test renders it for light from both sides of the
// tilt and from grazing to steep, and compares with the closed form per term. Ns is read from
// the render's own `normal` layer, so that the test does not depend on how the plane's tangent
// frame is laid out. A second test puts the plane under a uniform sky, where the BSDF-sampled
// and light-sampled estimates (combined by MIS) must both carry the term: the mean radiance
// must equal reflectance / pi * (the integral of G cos over the directions above both horizons),
// computed here by quadrature.
#include "renderer/shading/terminator.h"

#include <cstring>
#include <iostream>

#include "renderer/scene/detail_mode.h"
#include "renderer/util/error.h"
#include "tests/render/render_fixture.h"

namespace relief::test {
namespace {

constexpr float kTilt = 0.6981317f;  // 40 degrees
constexpr float kReflectance = 0.8f;

/// The plane with a normal map tilted by kTilt along its tangent, `bsdf` with `terminator`.
Scene tilted_plane(const std::string& bsdf, const std::string& terminator) {
    Scene scene = empty_scene();
    nlohmann::json params = {{"terminator", terminator}};
    if (bsdf == "diffuse") {
        params["reflectance"] = {kReflectance, kReflectance, kReflectance};
    } else {
        params["base_color"] = {kReflectance, kReflectance, kReflectance, 1.0};
        params["metallic"] = 0.0;
        params["roughness"] = 1.0;
        params["ior"] = 1.0;  // F0 = 0: the GGX layer reflects nothing, the base is Lambert
    }
    const int material = add_material(scene, bsdf, params);
    const vec3 c(std::sin(kTilt), 0.0f, std::cos(kTilt));
    add_detail(scene, material, "normal_map",
               {{"texture", {0.5 * c.x + 0.5, 0.5 * c.y + 0.5, 0.5 * c.z + 0.5}}});
    Mesh plane = make_plane(20.0f, 1);
    plane.material = material;
    scene.meshes.push_back(plane);
    scene.cameras.push_back(look_at(vec3(0.0f, 5.0f, 0.0f), vec3(0.0f), 2.0f, vec3(0, 0, -1)));
    scene.settings.width = scene.settings.height = 8;
    scene.settings.spp = 4;
    scene.settings.max_depth = 1;
    scene.settings.normal_policy = NormalPolicy::Leave;  // wo = N: no policy would act anyway
    return scene;
}

struct Measured {
    double beauty = 0.0;  // mean green over the image
    vec3 ns{0.0f};        // mean `normal` layer
};

Measured measure(const Film& film) {
    Measured m;
    const int g = film_channel("G"), nx = film_channel("normal.X");
    for (int y = 0; y < film.height(); ++y)
        for (int x = 0; x < film.width(); ++x) {
            m.beauty += film.at(x, y, g);
            m.ns += vec3(film.at(x, y, nx), film.at(x, y, nx + 1), film.at(x, y, nx + 2));
        }
    m.beauty /= double(film.width() * film.height());
    m.ns = glm::normalize(m.ns);
    return m;
}

/// G in world space, through terminator.h's local-frame form.
float shadowing(Terminator kind, const vec3& n, const vec3& ns, const vec3& wi) {
    const Frame f = Frame::from_z(ns);
    return terminator_shadowing(kind, f.to_local(n), f.to_local(wi));
}

TEST(Terminator, SunlitTiltedNormalMatchesTheClosedForm) {
    const vec3 n(0, 1, 0);
    for (const char* bsdf : {"diffuse", "gltf_pbr"})
        for (auto [name, kind] :
             {std::pair{"none", Terminator::None}, std::pair{"chiang", Terminator::Chiang},
              std::pair{"conty", Terminator::Conty}}) {
            bool shadowed = false;
            for (float degrees : {-60.0f, -20.0f, 0.0f, 30.0f, 55.0f, 70.0f, 80.0f, 86.0f}) {
                Scene scene = tilted_plane(bsdf, name);
                const Measured flat = measure(render_scene(scene));  // no light: Ns only
                const float phi = glm::radians(degrees);
                // wi in the plane of N and Ns, on Ns's side for positive angles.
                const vec3 side = glm::normalize(flat.ns - glm::dot(flat.ns, n) * n);
                const vec3 wi = std::sin(phi) * side + std::cos(phi) * n;
                const float irradiance = 3.0f;
                add_sun_and_sky(scene, -wi, irradiance, 0.0f);
                const Measured lit = measure(render_scene(scene));
                const float g = shadowing(kind, n, lit.ns, wi);
                const double expected =
                    kReflectance / kPi * irradiance * std::max(0.0f, glm::dot(lit.ns, wi)) * g;
                EXPECT_NEAR(lit.beauty, expected, 2e-3 * irradiance + 1e-3 * expected)
                    << bsdf << " terminator " << name << ", light at " << degrees << " degrees";
                shadowed |= g < 0.9f;
                if (kind == Terminator::None) {
                    EXPECT_EQ(g, 1.0f);
                }
                EXPECT_GE(g, 0.0f);
                EXPECT_LE(g, 1.0f);
            }
            if (kind != Terminator::None) {
                EXPECT_TRUE(shadowed) << name << " must shadow grazing light on the tilt's side";
            }
        }
}

TEST(Terminator, ChiangIsSmoothAndShadowsOnlyWhereTheTiltFacesTheLight) {
    const vec3 n(0, 1, 0);
    const vec3 ns(std::sin(kTilt), std::cos(kTilt), 0.0f);
    float last = 1.0f;
    for (int k = 0; k <= 89; ++k) {
        const float phi = glm::radians(float(k));
        // Light leaning the other way than Ns: never shadowed.
        EXPECT_EQ(shadowing(Terminator::Chiang, n, ns, vec3(-std::sin(phi), std::cos(phi), 0)),
                  1.0f);
        // Light on the tilt's side: 1 while steep, then falling without a jump to 0 at the
        // horizon of N.
        const float g = shadowing(Terminator::Chiang, n, ns, vec3(std::sin(phi), std::cos(phi), 0));
        EXPECT_LE(g, last + 1e-6f);
        EXPECT_LT(last - g, 0.08f) << "a step of one degree changes G by less than 0.08";
        last = g;
    }
    EXPECT_LT(last, 0.05f);
}

TEST(Terminator, SkyLitPlaneCarriesTheTermThroughBothSamplingStrategies) {
    const vec3 n(0, 1, 0);
    for (auto [name, kind] :
         {std::pair{"none", Terminator::None}, std::pair{"chiang", Terminator::Chiang},
          std::pair{"conty", Terminator::Conty}}) {
        Scene scene = tilted_plane("diffuse", name);
        scene.settings.width = scene.settings.height = 16;
        scene.settings.spp = 256;
        add_sun_and_sky(scene, vec3(0, -1, 0), 0.0f, 1.0f);
        const Measured m = measure(render_scene(scene));
        // The integral of G cos(Ns, wi) over the directions above both the shading horizon and
        // the plane (the path tracer treats directions below the geometric surface as inside
        // the object), by a midpoint rule.
        const Frame f = Frame::from_z(m.ns);
        const vec3 n_local = f.to_local(n);
        double integral = 0.0;
        constexpr int kTheta = 400, kPhi = 800;
        for (int i = 0; i < kTheta; ++i)
            for (int j = 0; j < kPhi; ++j) {
                const double theta = (i + 0.5) * (kPi / 2) / kTheta,
                             phi = (j + 0.5) * 2 * kPi / kPhi;
                const vec3 wi(float(std::sin(theta) * std::cos(phi)),
                              float(std::sin(theta) * std::sin(phi)), float(std::cos(theta)));
                if (glm::dot(wi, n_local) <= 0.0f) continue;  // below the plane: inside
                integral += terminator_shadowing(kind, n_local, wi) * std::cos(theta) *
                            std::sin(theta) * (kPi / 2 / kTheta) * (2 * kPi / kPhi);
            }
        const double expected = kReflectance / kPi * integral;
        std::cout << name << ": sky-lit radiance " << m.beauty << ", expected " << expected << "\n";
        EXPECT_NEAR(m.beauty, expected, 0.01 * expected) << name;
    }
}

/// Pixels of a smooth-shaded 10-segment sphere under a sun from the side that the smooth
/// normals light (cos(N, l) > 0.15) but that render dark (below half the closed form
/// R / pi E cos(N, l)): the stair-stepped geometric terminator. Also the largest relative
/// error elsewhere on the lit side.
struct StairSteps {
    int dark = 0, lit = 0;
};

StairSteps stair_steps(bool offset) {
    Scene scene = empty_scene();
    const int material = add_material(scene, "diffuse",
                                      {{"reflectance", {kReflectance, kReflectance, kReflectance}},
                                       {"terminator_offset", offset}});
    Mesh sphere = make_uv_sphere(1.0f, 10);
    sphere.material = material;
    scene.meshes.push_back(sphere);
    const vec3 to_sun = glm::normalize(vec3(1.0f, 0.3f, -0.35f));
    add_sun_and_sky(scene, -to_sun, 3.0f, 0.0f);
    scene.cameras.push_back(look_at(vec3(0.0f, 0.0f, 6.0f), vec3(0.0f), 24.0f));
    scene.settings.width = scene.settings.height = 128;
    scene.settings.spp = 4;
    scene.settings.max_depth = 1;
    const Film film = render_scene(scene);
    StairSteps s;
    const int g = film_channel("G"), nx = film_channel("normal.X"), alpha = film_channel("A");
    for (int y = 0; y < film.height(); ++y)
        for (int x = 0; x < film.width(); ++x) {
            if (film.at(x, y, alpha) < 1.0f) continue;
            const vec3 n = glm::normalize(
                vec3(film.at(x, y, nx), film.at(x, y, nx + 1), film.at(x, y, nx + 2)));
            const float c = glm::dot(n, to_sun);
            if (c < 0.15f) continue;
            ++s.lit;
            const float expected = kReflectance / kPi * 3.0f * c;
            if (film.at(x, y, g) < 0.5f * expected) ++s.dark;
        }
    return s;
}

// Hanika's `terminator_offset`: shadow rays of a coarse smooth-shaded sphere leave from the
// surface its vertex normals describe, so the band where the smooth normals face the sun but
// the flat triangles do not is lit as the smooth shading says instead of stair-stepped black.
TEST(TerminatorOffset, CoarseSphereLosesItsStairSteppedTerminator) {
    const StairSteps without = stair_steps(false), with = stair_steps(true);
    std::cout << "dark pixels the smooth normals light: " << without.dark << " of " << without.lit
              << " without the offset, " << with.dark << " of " << with.lit << " with it\n";
    EXPECT_GT(without.dark, 100) << "the coarse sphere must show the artefact";
    EXPECT_LT(with.dark * 4, without.dark);
}

// `--detail MODE+OPTION...` (and `relief compare --modes`): the fixes of a variant reach the
// render. "normal+chiang" renders bit for bit what a scene with `terminator: chiang` on its
// BSDF renders; policies and texture filters go to the settings; unknown options are refused.
TEST(DetailVariants, ParseAndApplyTheirFixes) {
    const DetailVariant v = parse_detail_variant("bump+flip+conty+point");
    EXPECT_EQ(v.mode, "bump");
    EXPECT_EQ(v.policy, NormalPolicy::Flip);
    EXPECT_EQ(v.terminator, Terminator::Conty);
    EXPECT_EQ(v.texture_filter, TextureFilter::Point);
    const DetailVariant plain = parse_detail_variant("pom");
    EXPECT_EQ(plain.mode, "pom");
    EXPECT_FALSE(plain.policy || plain.terminator || plain.texture_filter);
    EXPECT_THROW(parse_detail_variant("normal+shiny"), InputError);

    Scene with_param = tilted_plane("diffuse", "chiang");
    Scene with_variant = tilted_plane("diffuse", "none");
    for (Scene* s : {&with_param, &with_variant}) {
        s->settings.spp = 16;
        add_sun_and_sky(*s, vec3(-0.9f, -0.3f, 0.1f), 3.0f, 0.5f);
    }
    EXPECT_TRUE(apply_detail_mode(with_variant, "normal+chiang+flip").empty());
    EXPECT_EQ(with_variant.settings.normal_policy, NormalPolicy::Flip);
    with_param.settings.normal_policy = NormalPolicy::Flip;
    const Film a = render_scene(with_param), b = render_scene(with_variant);
    size_t differ = 0;
    for (size_t i = 0; i < a.pixels().size(); ++i)
        differ += std::memcmp(&a.pixels()[i], &b.pixels()[i], sizeof(float)) != 0;
    EXPECT_EQ(differ, 0u);
}

}  // namespace
}  // namespace relief::test
