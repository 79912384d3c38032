// tests/render/analytic_test.cpp: renders whose correct answer is known in closed form.
#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <glm/gtc/matrix_transform.hpp>

#include "renderer/integrators/lights.h"
#include "tests/render/render_fixture.h"

namespace relief::test {
namespace {

/// A 4 x 4 m Lambert plane facing +Y, seen from straight above through a narrow camera so that
/// every pixel sees the plane.
Scene lambert_plane_scene(float albedo) {
    Scene scene = empty_scene();
    Mesh plane = make_plane(4.0f, 1);
    plane.material = add_material(scene, "diffuse", {{"reflectance", {albedo, albedo, albedo}}});
    scene.meshes.push_back(plane);
    scene.cameras.push_back(look_at(vec3(0, 3, 0), vec3(0, 0, 0), 30.0f, vec3(0, 0, -1)));
    scene.settings.width = 32;
    scene.settings.height = 32;
    scene.settings.spp = 4;
    scene.settings.filter = FilterKind::Box;
    scene.settings.max_depth = 4;
    return scene;
}

/// The Lambert plane with a sphere of the same material standing on it, under a uniform sky,
/// 40 x 24 pixels through a Gaussian filter.
Scene sphere_on_plane_scene() {
    Scene scene = lambert_plane_scene(0.7f);
    Mesh sphere = make_uv_sphere(0.5f, 24);
    sphere.material = scene.meshes[0].material;
    transform_mesh(sphere, glm::translate(mat4(1.0f), vec3(0, 0.5f, 0)));
    scene.meshes.push_back(sphere);
    Light env;
    env.type = LightType::Environment;
    env.intensity = 0.5f;
    scene.lights.push_back(env);
    scene.settings.width = 40;
    scene.settings.height = 24;
    scene.settings.filter = FilterKind::Gaussian;
    return scene;
}

/// Compares each pixel's radiance with expected(position) (relative error bound `tolerance`).
template <class Expected>
void expect_radiance(const Film& film, Expected expected, float tolerance) {
    const int r = film_channel("R"), px = film_channel("position.X");
    int checked = 0;
    float worst = 0.0f;
    for (int y = 0; y < film.height(); ++y)
        for (int x = 0; x < film.width(); ++x) {
            if (film.at(x, y, film_channel("A")) < 1.0f) continue;
            const vec3 p(film.at(x, y, px), film.at(x, y, px + 1), film.at(x, y, px + 2));
            const float want = expected(p);
            const float got = film.at(x, y, r);
            worst = std::max(worst, std::abs(got - want) / want);
            ++checked;
        }
    EXPECT_GT(checked, film.width() * film.height() / 2);
    EXPECT_LT(worst, tolerance) << "worst relative radiance error over " << checked << " pixels";
}

// L = albedo * E * cos(theta) / pi for a delta sun of irradiance E at elevation 60 degrees.
// The sun is a delta light and nothing else is in the scene, so there is no noise: the bound
// only covers float rounding and the non-linearity of the position average within a pixel.
TEST(Analytic, LambertPlaneUnderDeltaSun) {
    Scene scene = lambert_plane_scene(0.5f);
    Light sun;
    sun.type = LightType::Directional;
    sun.intensity = 3.0f;
    const float elevation = glm::radians(60.0f);
    sun.direction = -vec3(std::cos(elevation), std::sin(elevation), 0.0f);
    scene.lights.push_back(sun);
    const Film film = render_scene(scene);
    const float want = 0.5f * 3.0f * std::sin(elevation) / kPi;
    expect_radiance(
        film, [&](const vec3&) { return want; }, 1e-4f);
}

// A sun disc of 0.53 degrees sampled by cone sampling: the radiance is chosen so that E holds at
// normal incidence; at 60 degrees elevation the disc integrates to E cos(theta) up to the
// variation of cos over the disc (< 1e-4) plus Monte Carlo noise of the cone samples (which is
// small because the integrand hardly varies over 0.27 degrees): bound 5e-3.
/// The Lambert plane (albedo 0.8) under a sun disc of irradiance 2 at 60 degrees elevation;
/// `want` is the radiance that gives: albedo E cos(theta) / pi.
Scene plane_under_sun_disc(float diameter_degrees, float& want) {
    Scene scene = lambert_plane_scene(0.8f);
    Light sun;
    sun.type = LightType::Directional;
    sun.intensity = 2.0f;
    sun.angular_diameter = glm::radians(diameter_degrees);
    const float elevation = glm::radians(60.0f);
    sun.direction = -vec3(0.0f, std::sin(elevation), std::cos(elevation));
    scene.lights.push_back(sun);
    want = 0.8f * 2.0f * std::sin(elevation) / kPi;
    return scene;
}

TEST(Analytic, LambertPlaneUnderSunDisc) {
    float want = 0.0f;
    const Film film = render_scene(plane_under_sun_disc(0.53f, want));
    expect_radiance(
        film, [&](const vec3&) { return want; }, 5e-3f);
}

// A wide sun (20 degrees across) pins down what `irradiance` means. A disc of uniform radiance L
// and half-angle a, wholly above the horizon at angle theta from the normal, gives
// E = L pi sin^2(a) cos(theta) (the projected solid angle of a spherical cap), so with L chosen
// for E at normal incidence the plane sees E cos(theta) exactly. Normalising by the cap's solid
// angle 2 pi (1 - cos a) instead would be (1 + cos a) / 2 = 0.9924 of it, 0.76 % dark (Cycles'
// sun differs from Relief's by about that: docs/testing.md). The mean over 32 x 32 pixels x
// 64 spp has a relative standard error near 2e-4 (cos varies by +-10 % over the disc): bound 2e-3.
TEST(Analytic, WideSunDiscGivesItsIrradiance) {
    float want = 0.0f;
    Scene scene = plane_under_sun_disc(20.0f, want);
    scene.settings.spp = 64;
    const Film film = render_scene(scene);
    double sum = 0.0;
    int n = 0;
    for (int y = 0; y < film.height(); ++y)
        for (int x = 0; x < film.width(); ++x, ++n) sum += film.at(x, y, film_channel("R"));
    EXPECT_NEAR(sum / n / want, 1.0, 2e-3);
}

// Inverse-square law: a point light of intensity I (W/sr) at height h gives
// E(p) = I cos(theta) / d^2 = I h / d^3 on the plane, so L(p) = albedo E / pi.
TEST(Analytic, PointLightInverseSquare) {
    Scene scene = lambert_plane_scene(0.6f);
    Light point;
    point.type = LightType::Point;
    point.intensity = 5.0f;
    point.position = vec3(0.3f, 0.7f, -0.2f);
    scene.lights.push_back(point);
    const Film film = render_scene(scene);
    expect_radiance(
        film,
        [&](const vec3& p) {
            const float d = glm::length(point.position - p);
            return 0.6f * 5.0f * point.position.y / (d * d * d) / kPi;
        },
        2e-3f);
}

/// Irradiance at p (normal n) from a uniform rect light of radiance L, by Lambert's polygon
/// formula: E = L/2 * sum_i angle_i * (n . normalize(r_i x r_i+1)) with r_i = corner_i - p.
float rect_irradiance(const Light& l, const vec3& p, const vec3& n) {
    const vec3 c = l.position;
    const vec3 corners[4] = {
        c - 0.5f * l.edge_u - 0.5f * l.edge_v, c + 0.5f * l.edge_u - 0.5f * l.edge_v,
        c + 0.5f * l.edge_u + 0.5f * l.edge_v, c - 0.5f * l.edge_u + 0.5f * l.edge_v};
    float sum = 0.0f;
    for (int i = 0; i < 4; ++i) {
        const vec3 a = glm::normalize(corners[i] - p), b = glm::normalize(corners[(i + 1) % 4] - p);
        const float angle = std::acos(std::clamp(glm::dot(a, b), -1.0f, 1.0f));
        sum += angle * glm::dot(n, glm::normalize(glm::cross(a, b)));
    }
    return std::abs(0.5f * l.intensity * sum);
}

/// The mean and the worst over all pixels of the relative error of `channel` against
/// expected(position).
template <class Expected>
std::pair<double, double> relative_errors(const Film& film, const char* channel,
                                          Expected expected) {
    double sum = 0.0, worst = 0.0;
    const int px = film_channel("position.X"), c = film_channel(channel);
    for (int y = 0; y < film.height(); ++y)
        for (int x = 0; x < film.width(); ++x) {
            const vec3 p(film.at(x, y, px), film.at(x, y, px + 1), film.at(x, y, px + 2));
            const float want = expected(p);
            const double e = std::abs(film.at(x, y, c) - want) / want;
            sum += e;
            worst = std::max(worst, e);
        }
    return {sum / (film.width() * film.height()), worst};
}

/// The Lambert plane (albedo 0.5) under a rect light of radiance 4, 0.8 x 0.5 m, facing down
/// 1 m above it (scene.lights[0]), 16 x 16 pixels at 256 spp. The camera looks down from just
/// below the light's plane, so that it sees the plane and not the light.
Scene plane_under_rect_scene() {
    Scene scene = lambert_plane_scene(0.5f);
    scene.settings.spp = 256;
    scene.settings.width = scene.settings.height = 16;
    Light rect;
    rect.type = LightType::Rect;
    rect.position = vec3(0.2f, 1.0f, 0.0f);
    rect.edge_u = vec3(0.8f, 0.0f, 0.0f);
    rect.edge_v = vec3(0.0f, 0.0f, 0.5f);  // cross(+X, +Z) = -Y: emits downwards
    rect.intensity = 4.0f;
    scene.lights.push_back(rect);
    scene.cameras[0] = look_at(vec3(0, 0.9f, 0), vec3(0, 0, 0), 60.0f, vec3(0, 0, -1));
    return scene;
}

// A rect area light over a Lambert plane exercises light sampling, BSDF sampling and their MIS
// weights together. 256 spp: the per-pixel estimate's relative standard error is below 1%, so
// the mean over all pixels of the relative error must be within 1% and every pixel within 6%.
TEST(Analytic, RectLightMatchesLambertPolygonFormula) {
    const Scene scene = plane_under_rect_scene();
    const Light& rect = scene.lights[0];
    const auto [mean_error, worst] = relative_errors(render_scene(scene), "G", [&](const vec3& p) {
        return 0.5f * rect_irradiance(rect, p, vec3(0, 1, 0)) / kPi;
    });
    EXPECT_LT(mean_error, 0.01);
    EXPECT_LT(worst, 0.06);
}

// A rect light is an emitter without a surface: shadow rays pass through it, and so must
// every other ray, or light sampling and BSDF sampling see different skies. A Lambert plane
// under a uniform sky (radiance 0.5) and two rect lights: one facing down over it, one above
// that facing up (its back towards the plane, overlapping the first in part). The plane
// reflects albedo * (L_sky + E_rect / pi), E_rect that of the downward light alone; the upward
// one adds nothing and hides nothing. Direct light only (max depth 1), 256 spp: bounds as in
// RectLightMatchesLambertPolygonFormula. When a ray stopped at the first light it met, the
// lights hid part of the sky from BSDF-sampled rays: mean error 6.9 %, worst 8.8 %.
TEST(Analytic, RectLightsAreTransparentToEveryRay) {
    Scene scene = plane_under_rect_scene();
    scene.settings.max_depth = 1;
    const Light down = scene.lights[0];
    Light up = down;
    up.position = vec3(-0.2f, 1.3f, 0.2f);
    up.edge_u = vec3(0.0f, 0.0f, 0.7f);
    up.edge_v = vec3(0.7f, 0.0f, 0.0f);  // cross(+Z, +X) = +Y: emits upwards
    scene.lights.push_back(up);
    Light env;
    env.type = LightType::Environment;
    env.intensity = 0.5f;
    scene.lights.push_back(env);
    const auto [mean_error, worst] = relative_errors(render_scene(scene), "G", [&](const vec3& p) {
        return 0.5f * (0.5f + rect_irradiance(down, p, vec3(0, 1, 0)) / kPi);
    });
    RecordProperty("mean_error", std::to_string(mean_error));
    RecordProperty("worst_error", std::to_string(worst));
    EXPECT_LT(mean_error, 0.01);
    EXPECT_LT(worst, 0.06);
}

// White furnace: a closed albedo-1 Lambert sphere in a uniform environment of radiance 1 reflects
// exactly 1 everywhere (all energy is eventually returned). 64 spp and depth 64; the mean over
// the sphere's pixels must be within 1% (Russian roulette and path truncation at depth 64 cost
// less than 1e-3 for a convex object, which reflects at most once before escaping).
TEST(Analytic, WhiteFurnaceLambertSphere) {
    Scene scene = empty_scene();
    Mesh sphere = make_uv_sphere(1.0f, 64);
    sphere.material = add_material(scene, "diffuse", {{"reflectance", {1.0, 1.0, 1.0}}});
    scene.meshes.push_back(sphere);
    Light env;
    env.type = LightType::Environment;
    env.intensity = 1.0f;
    scene.lights.push_back(env);
    scene.cameras.push_back(look_at(vec3(0, 0, 4), vec3(0, 0, 0), 20.0f));
    scene.settings.width = scene.settings.height = 24;
    scene.settings.spp = 64;
    scene.settings.max_depth = 64;
    int n = 0;
    const double mean = mean_over_covered(render_scene(scene), "R", n);
    ASSERT_GT(n, 50);
    EXPECT_NEAR(mean, 1.0, 0.01);
}

// The seed article's shader, exactly: albedo * (max(N.L, 0) * 0.8 + 0.2), independent of the
// light's intensity and distance.
TEST(Analytic, RasterIntegratorIsTheArticleShader) {
    Scene scene = lambert_plane_scene(0.5f);
    scene.settings.integrator = IntegratorKind::Raster;
    Light sun;
    sun.type = LightType::Directional;
    sun.intensity = 123.0f;
    const float elevation = glm::radians(30.0f);
    sun.direction = -vec3(std::cos(elevation), std::sin(elevation), 0.0f);
    scene.lights.push_back(sun);
    const Film film = render_scene(scene);
    const float want = 0.5f * (std::sin(elevation) * 0.8f + 0.2f);
    expect_radiance(
        film, [&](const vec3&) { return want; }, 1e-5f);
}

// A material's baked ambient occlusion (glTF occlusionTexture, here a constant 0.25 at strength
// 0.8) dims the ambient term only, as in a game engine: 0.2 * (1 + 0.8 * (0.25 - 1)).
TEST(Analytic, RasterIntegratorDimsItsAmbientTermByBakedOcclusion) {
    Scene scene = lambert_plane_scene(0.5f);
    scene.meshes[0].material = add_material(scene, "gltf_pbr",
                                            {{"base_color", {0.5, 0.5, 0.5, 1.0}},
                                             {"metallic", 0.0},
                                             {"occlusion", 0.25},
                                             {"occlusion_strength", 0.8}});
    scene.settings.integrator = IntegratorKind::Raster;
    Light sun;
    sun.type = LightType::Directional;
    const float elevation = glm::radians(30.0f);
    sun.direction = -vec3(std::cos(elevation), std::sin(elevation), 0.0f);
    scene.lights.push_back(sun);
    const float ambient = 1.0f + 0.8f * (0.25f - 1.0f);
    const float want = 0.5f * (std::sin(elevation) * 0.8f + 0.2f * ambient);
    expect_radiance(
        render_scene(scene), [&](const vec3&) { return want; }, 1e-5f);
}

// Same seed, same image, whatever the thread count: bit-identical films.
TEST(Determinism, OneAndTwoThreadsGiveIdenticalImages) {
    Scene scene = sphere_on_plane_scene();
    const Film one = render_scene(scene, 1);
    const Film two = render_scene(scene, 2);
    ASSERT_EQ(one.pixels().size(), two.pixels().size());
    EXPECT_EQ(0, std::memcmp(one.pixels().data(), two.pixels().data(),
                             one.pixels().size() * sizeof(float)));
    scene.settings.seed = 7;
    const Film other_seed = render_scene(scene, 2);
    EXPECT_NE(0, std::memcmp(one.pixels().data(), other_seed.pixels().data(),
                             one.pixels().size() * sizeof(float)))
        << "a different seed must change the noise";
}

// Packet queries (the camera rays of a pixel, the first shadow rays to a sun, point and rect
// light) are an optimisation only: every sample must see what one-ray-at-a-time tracing sees
// (expect_packets_match: on the 2 M-triangle bench scene, 8 of 14 M rays round differently).
// The scene has all of it: a sun, a point light, a rect light and an environment, a culled
// single-sided back face in front of the camera (packets then continue ray by ray), and 24 spp
// so that a pixel is a full packet of 16 and a partial one of 8.
/// The sun and point light of the Determinism scenes below.
Light the_determinism_sun() {
    Light sun;
    sun.type = LightType::Directional;
    sun.direction = glm::normalize(vec3(-1, -2, -0.5f));
    sun.intensity = 2.0f;
    return sun;
}
Light the_determinism_point_light() {
    Light point;
    point.type = LightType::Point;
    point.position = vec3(1, 2, 1);
    point.intensity = 2.0f;
    return point;
}

TEST(Determinism, PacketQueriesTraceTheSameImage) {
    Scene scene = sphere_on_plane_scene();
    // A single-sided plane facing away from the camera (which looks straight down), above the
    // sphere across part of the view.
    Mesh culled = make_plane(0.6f, 1);
    culled.material = add_material(scene, "diffuse", {{"reflectance", {0.2, 0.9, 0.2}}});
    transform_mesh(culled, glm::translate(mat4(1.0f), vec3(0.2f, 1.2f, 0.2f)) *
                               glm::rotate(mat4(1.0f), kPi, vec3(1, 0, 0)));
    scene.meshes.push_back(culled);
    const Light sun = the_determinism_sun();
    scene.lights.push_back(sun);
    scene.lights.push_back(the_determinism_point_light());
    Light rect;
    rect.type = LightType::Rect;
    rect.position = vec3(-1, 1.5f, 0.5f);
    rect.edge_u = vec3(0.5f, 0, 0);
    rect.edge_v = vec3(0, 0, 0.5f);
    rect.intensity = 3.0f;
    scene.lights.push_back(rect);
    scene.settings.spp = 24;

    std::printf("native packet width here: %d\n", Accel(scene).packet_width());
    expect_packets_match(scene);
    expect_packets_match(scene, 8);  // the 8-wide queries of AVX machines
}

// A packet's paths draw their vertices' 2D values for all lanes at once (peek_2d_lanes) and
// take their light samples light by light over the lanes; each path must still get the values
// and the order of steps it gets alone. The scene has suns with and without a disc, a constant
// sky and a point light (a shadow packet for some lights, one by one for others), Russian
// roulette from the first bounce on (a 1D value between the predrawn 2D ones), textured
// reflectance and a glTF-BSDF sphere. A mistake in a lane's sampler dimensions changes most of
// the image's values (expect_packets_match allows 1 % for Embree's rounding of grazing rays;
// here none differ).
TEST(Determinism, PacketLanesDrawTheirOwnSamplerValues) {
    Scene scene = sphere_on_plane_scene();
    // The floor's reflectance from a 4 x 4 checker texture.
    const std::filesystem::path dir =
        std::filesystem::temp_directory_path() / ("relief-lanes-" + std::to_string(getpid()));
    std::filesystem::create_directories(dir);
    const std::string checker = (dir / "checker.exr").string();
    {
        float rgb[4 * 4 * 3];
        for (int i = 0; i < 16; ++i)
            for (int c = 0; c < 3; ++c) rgb[3 * i + c] = ((i + i / 4) % 2) ? 0.9f : 0.2f + 0.1f * c;
        auto out = OIIO::ImageOutput::create(checker);
        ASSERT_TRUE(out && out->open(checker, OIIO::ImageSpec(4, 4, 3, OIIO::TypeDesc::FLOAT)));
        ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, rgb));
    }
    scene.meshes[0].material =
        add_material(scene, "diffuse", {{"reflectance", {{"texture", checker}}}});
    Mesh shiny = make_uv_sphere(0.3f, 16);
    shiny.material = add_material(scene, "gltf_pbr", {{"metallic", 1.0}, {"roughness", 0.3}});
    transform_mesh(shiny, glm::translate(mat4(1.0f), vec3(0.9f, 0.3f, 0.2f)));
    scene.meshes.push_back(shiny);
    const Light sun = the_determinism_sun();
    scene.lights.push_back(sun);
    Light disc = sun;
    disc.direction = glm::normalize(vec3(1, -1.5f, 0.3f));
    disc.angular_diameter = 0.2f;
    scene.lights.push_back(disc);
    scene.lights.push_back(the_determinism_point_light());
    scene.settings.rr_depth = 1;
    scene.settings.spp = 24;

    EXPECT_EQ(expect_packets_match(scene), 0u);
    expect_packets_match(scene, 8);
    std::filesystem::remove_all(dir);
}

// Lat-long environment importance sampling: the irradiance on an upward plane from an
// environment map equals the sum over texels of L * cos(theta) * solid angle. The map has a
// small bright patch, so a wrong pdf would show as bias or as noise far above the bound.
TEST(Analytic, EnvironmentMapIrradianceMatchesQuadrature) {
    Scene scene = lambert_plane_scene(1.0f);
    scene.settings.spp = 256;
    scene.settings.width = scene.settings.height = 8;
    scene.settings.max_depth = 1;
    const int w = 64, h = 32;
    std::vector<float> rgb(size_t(w) * h * 3, 0.1f);
    for (int y = 6; y < 9; ++y)
        for (int x = 20; x < 24; ++x)
            for (int c = 0; c < 3; ++c) rgb[(size_t(y) * w + x) * 3 + c] = 50.0f;
    const std::string path = scene.textures->temp_dir() + "/env.exr";
    {
        OIIO_NAMESPACE::ImageSpec spec(w, h, 3, OIIO_NAMESPACE::TypeDesc::FLOAT);
        auto out = OIIO_NAMESPACE::ImageOutput::create(path);
        ASSERT_TRUE(out && out->open(path, spec));
        ASSERT_TRUE(out->write_image(OIIO_NAMESPACE::TypeDesc::FLOAT, rgb.data()));
        out->close();
    }
    Light env;
    env.type = LightType::Environment;
    env.env_map = scene.textures->add({path, Wrap::Repeat, Wrap::Clamp, false});
    scene.lights.push_back(env);
    double irradiance = 0.0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            // Integrate each texel's cos-weighted solid angle finely (texels are constant).
            for (int sy = 0; sy < 8; ++sy)
                for (int sx = 0; sx < 8; ++sx) {
                    const vec2 uv((x + (sx + 0.5f) / 8.0f) / w, (y + (sy + 0.5f) / 8.0f) / h);
                    const vec3 d = latlong_to_direction(uv);
                    const double d_omega =
                        (2.0 * kPi / w / 8) * (kPi / h / 8) * std::sin(uv.y * kPi);
                    irradiance += rgb[(size_t(y) * w + x) * 3] * std::max(d.y, 0.0f) * d_omega;
                }
        }
    const float want = float(irradiance / kPi);
    const Film film = render_scene(scene);
    double sum = 0.0;
    for (int y = 0; y < film.height(); ++y)
        for (int x = 0; x < film.width(); ++x) sum += film.at(x, y, film_channel("R"));
    // 64 pixels x 256 spp with importance sampling: standard error of the mean below 0.5%.
    EXPECT_NEAR(sum / (film.width() * film.height()) / want, 1.0, 0.02);
}

// A packet's light samples are taken all at once (LightSet::sample_lanes: suns and constant
// skies in a fixed-width loop of their warps, in vector code; other lights lane by lane); each
// lane must get what sample() gives it alone, bit for bit: a delta sun, a sun with a disc, a
// constant sky and a point light, for every count of lanes.
TEST(Determinism, APacketsLightSamplesAreEachLanesOwn) {
    Scene scene = lambert_plane_scene(1.0f);
    scene.lights.clear();
    const Light sun = the_determinism_sun();
    scene.lights.push_back(sun);
    Light disc = sun;
    disc.angular_diameter = 0.2f;
    scene.lights.push_back(disc);
    Light sky;
    sky.type = LightType::Environment;
    sky.intensity = 0.3f;
    scene.lights.push_back(sky);
    scene.lights.push_back(the_determinism_point_light());
    const LightSet lights(scene);
    ASSERT_EQ(lights.samples_per_point(), 4u);
    uint32_t state = 5;
    auto next = [&] { return float((state = state * 1664525u + 1013904223u) >> 8) * 0x1p-24f; };
    int compared = 0;
    for (size_t k = 0; k < lights.samples_per_point(); ++k)
        for (int n = 1; n <= LightSet::kLanes; ++n) {
            vec3 p[LightSet::kLanes];
            float u_pick[LightSet::kLanes];
            vec2 u[LightSet::kLanes];
            for (int i = 0; i < n; ++i) {
                p[i] = vec3(next() - 0.5f, 0.0f, next() - 0.5f);
                u_pick[i] = next();
                u[i] = vec2(next(), next());
            }
            LightSample lanes[LightSet::kLanes];
            bool ok[LightSet::kLanes];
            lights.sample_lanes(k, p, u_pick, u, n, lanes, ok);
            for (int i = 0; i < n; ++i) {
                LightSample alone;
                const bool alone_ok = lights.sample(k, p[i], u_pick[i], u[i], alone);
                SCOPED_TRACE("light " + std::to_string(k) + " lane " + std::to_string(i));
                ASSERT_EQ(alone_ok, ok[i]);
                if (!alone_ok) continue;
                EXPECT_EQ(std::memcmp(&alone.wi, &lanes[i].wi, sizeof(vec3)), 0);
                EXPECT_EQ(std::memcmp(&alone.li, &lanes[i].li, sizeof(Color)), 0);
                EXPECT_EQ(alone.pdf, lanes[i].pdf);
                EXPECT_EQ(alone.distance, lanes[i].distance);
                EXPECT_EQ(alone.delta, lanes[i].delta);
                ++compared;
            }
        }
    EXPECT_EQ(compared, 4 * LightSet::kLanes * (LightSet::kLanes + 1) / 2);
}

}  // namespace
}  // namespace relief::test
