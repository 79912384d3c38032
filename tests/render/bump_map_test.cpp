// tests/render/bump_map_test.cpp: the bump_map plugin against exact answers.
//
//  - Identity: a constant height (and scale 0) renders bit-identically to no bump.
//  - Analytic: on a plane with a procedural height, the `normal` layer equals the displaced
//    surface's true normal N' = normalize(N - D grad h) (for a plane this is exact), computed
//    here from the height's gradient in world space alone, within 0.05 degree, also with skewed
//    (non-orthogonal) uvs.
//  - The same height as a 512 x 512 image: within 0.2 degree with footprint-sized central
//    differences, 0.1 degree with the B-spline's own derivatives.
//  - Reconstruction: the B-spline's derivatives are continuous across texel borders, the
//    bilinear ones jump (the per-texel stair steps the B-spline avoids).
#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <iostream>

#include "renderer/film/height_maps.h"
#include "renderer/scene/detail_mode.h"
#include "renderer/shading/height_source.h"
#include "tests/render/render_fixture.h"

namespace relief::test {
namespace {

namespace fs = std::filesystem;

Scene plane_scene(bool bump, const nlohmann::json& params, const glm::mat2& uv_linear,
                  IntegratorKind integrator) {
    Scene scene = empty_scene();
    const int material = add_material(scene, "diffuse", {});
    if (bump) add_detail(scene, material, "bump_map", params);
    Mesh plane = make_plane(2.0f, 1);
    for (vec2& uv : plane.uvs[0]) uv = uv_linear * (uv - vec2(0.5f)) + vec2(0.5f);
    plane.material = material;
    scene.meshes.push_back(plane);
    add_sun_and_sky(scene, vec3(-0.3f, -1.0f, -0.4f), 2.0f, 0.4f);
    scene.cameras.push_back(look_at(vec3(0.02f, 2.5f, 0.04f), vec3(0.0f), 40.0f, vec3(0, 0, -1)));
    scene.settings.width = scene.settings.height = 64;
    scene.settings.spp = integrator == IntegratorKind::Path ? 4 : 1;
    scene.settings.integrator = integrator;
    scene.settings.filter = FilterKind::Box;
    return scene;
}

TEST(BumpMap, ConstantHeightIsBitIdenticalToNoBump) {
    const glm::mat2 id(1.0f);
    const Film plain = render_scene(plane_scene(false, {}, id, IntegratorKind::Path));
    for (const nlohmann::json& p :
         {nlohmann::json{{"height", 0.3}}, nlohmann::json{{"pattern", "sine"}, {"scale", 0.0}}}) {
        const Film bumped = render_scene(plane_scene(true, p, id, IntegratorKind::Path));
        size_t differ = 0;
        for (size_t i = 0; i < plain.pixels().size(); ++i)
            differ += std::memcmp(&plain.pixels()[i], &bumped.pixels()[i], sizeof(float)) != 0;
        EXPECT_EQ(differ, 0u) << p.dump();
    }
}

/// Worst angle (degrees) between the normal layer and the relief's true normal.
double worst_normal_error(const nlohmann::json& params, const glm::mat2& uv_linear,
                          double* mean = nullptr) {
    const Film film = render_scene(plane_scene(true, params, uv_linear, IntegratorKind::Aov));
    // The true normal: the plane is y = 0 with P = (2 (u0 - 0.5), 0, 2 (v0 - 0.5)) for the
    // plane's own uv0; the texture uv is L (uv0 - 0.5) + 0.5, so grad_world(uv) = L^T-rows / 2.
    const float depth = params.value("scale", 0.02f);
    const glm::mat2 inv_t = glm::transpose(uv_linear);  // d(uv)/d(x, z) = L / 2 (columns)
    (void)inv_t;
    double worst = 0.0, sum = 0.0;
    int n = 0;
    for (int y = 0; y < film.height(); ++y)
        for (int x = 0; x < film.width(); ++x) {
            if (film.at(x, y, film_channel("A")) != 1.0f) continue;
            const vec3 p(film.at(x, y, film_channel("position.X")), 0.0f,
                         film.at(x, y, film_channel("position.Z")));
            const vec2 uv0 = vec2(p.x, p.z) / 2.0f + vec2(0.5f);
            if (std::min({uv0.x, uv0.y, 1.0f - uv0.x, 1.0f - uv0.y}) < 0.05f) continue;
            const vec2 uv = uv_linear * (uv0 - vec2(0.5f)) + vec2(0.5f);
            // h at uv by the pattern's closed form (sine, 3 x 2 periods).
            const float a = 2.0f * kPi * 3.0f, b = 2.0f * kPi * 2.0f;
            const vec2 dh_duv(0.5f * a * std::cos(a * uv.x) * std::sin(b * uv.y),
                              0.5f * b * std::sin(a * uv.x) * std::cos(b * uv.y));
            // Chain rule to world x, z: d uv / d x = L[0] / 2, d uv / d z = L[1] / 2.
            const float dh_dx = glm::dot(dh_duv, uv_linear[0]) / 2.0f;
            const float dh_dz = glm::dot(dh_duv, uv_linear[1]) / 2.0f;
            const vec3 want = glm::normalize(vec3(-depth * dh_dx, 1.0f, -depth * dh_dz));
            const vec3 got = glm::normalize(vec3(film.at(x, y, film_channel("normal.X")),
                                                 film.at(x, y, film_channel("normal.Y")),
                                                 film.at(x, y, film_channel("normal.Z"))));
            const double e =
                glm::degrees(std::acos(std::clamp(double(glm::dot(got, want)), -1.0, 1.0)));
            worst = std::max(worst, e);
            sum += e;
            ++n;
        }
    EXPECT_GT(n, 2000);
    if (mean) *mean = sum / n;
    return worst;
}

TEST(BumpMap, ProceduralHeightGivesTheDisplacedSurfacesTrueNormal) {
    const nlohmann::json p = {{"pattern", "sine"}, {"pattern_repeat", {3, 2, 0}}, {"scale", 0.05}};
    EXPECT_LT(worst_normal_error(p, glm::mat2(1.0f)), 0.05);
    // Skewed uvs: u' = u + 0.4 v, v' = 0.8 v (columns of the 2x2 matrix).
    EXPECT_LT(worst_normal_error(p, glm::mat2(1.0f, 0.0f, 0.4f, 0.8f)), 0.05) << "skewed";
    // Mirrored uvs.
    EXPECT_LT(worst_normal_error(p, glm::mat2(-1.0f, 0.0f, 0.0f, 1.0f)), 0.05) << "mirrored";
}

std::string write_sine_height(int res) {
    std::vector<float> h(size_t(res) * res);
    for (int y = 0; y < res; ++y)
        for (int x = 0; x < res; ++x) {
            const float u = (float(x) + 0.5f) / res, v = (float(y) + 0.5f) / res;
            h[size_t(y) * res + x] =
                0.5f + 0.5f * std::sin(2.0f * kPi * 3.0f * u) * std::sin(2.0f * kPi * 2.0f * v);
        }
    const fs::path dir = fs::temp_directory_path() / ("relief-bump-" + std::to_string(getpid()));
    fs::create_directories(dir);
    // One file per resolution: OpenImageIO's cache, shared by the tests of one process, would
    // serve a rewritten file's old header with its new pixels.
    const std::string path = (dir / ("sine-" + std::to_string(res) + ".exr")).string();
    auto out = OIIO::ImageOutput::create(path);
    EXPECT_TRUE(out && out->open(path, OIIO::ImageSpec(res, res, 1, OIIO::TypeDesc::FLOAT)));
    EXPECT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, h.data()));
    out->close();
    return path;
}

TEST(BumpMap, HeightImageMatchesTheSameProceduralHeight) {
    const std::string file = write_sine_height(512);
    double mean = 0.0;
    const double worst = worst_normal_error({{"height", {{"texture", file}}}, {"scale", 0.05}},
                                            glm::mat2(1.0f), &mean);
    std::cout << "image height, footprint differences: worst " << worst << ", mean " << mean
              << " degrees\n";
    EXPECT_LT(worst, 0.2);  // measured 0.05
    // The B-spline's own derivatives (no footprint smoothing): close to exact.
    const double analytic =
        worst_normal_error({{"height", {{"texture", file}}}, {"scale", 0.05}, {"step", "analytic"}},
                           glm::mat2(1.0f), &mean);
    std::cout << "image height, B-spline derivatives: worst " << analytic << ", mean " << mean
              << " degrees\n";
    EXPECT_LT(analytic, 0.1);  // measured 0.03
}

// `step: cycles` (Blender 3.4's Bump node, for comparisons with Cycles): forward differences over
// one pixel's width w at the hit, along Cycles' axes a = (1, 0, 1) / sqrt 2 and b = (1, 0, -1) /
// sqrt 2 on this plane (Blender's make_orthonormals of its +Z). A forward difference along a is
// the derivative along a half a step on: the normals must be those of the sine relief's gradient
// taken so, far closer to them than to the true normals at p (measured: 0.024 against 1.17
// degrees mean; w is 0.028 m at the centre, 4 % of the shorter period). Against Cycles' own
// Bump node: scripts/peers/compare_detail.sh.
TEST(BumpMap, CyclesStepIsAForwardDifferenceOverAPixel) {
    const nlohmann::json p = {
        {"pattern", "sine"}, {"pattern_repeat", {3, 2, 0}}, {"scale", 0.05}, {"step", "cycles"}};
    const Scene scene = plane_scene(true, p, glm::mat2(1.0f), IntegratorKind::Aov);
    const Film film = render_scene(scene);
    const vec3 eye(0.02f, 2.5f, 0.04f);
    const float pixel_angle = 2.0f * std::tan(glm::radians(20.0f)) / 64.0f;
    const mat3 axes(scene.cameras[0].camera_to_world);
    const vec3 right = glm::normalize(axes[0]), up = glm::normalize(axes[1]);
    const vec3 forward = -glm::normalize(axes[2]);
    const vec3 step_a = glm::normalize(vec3(1, 0, 1)), step_b = glm::normalize(vec3(1, 0, -1));
    // The world gradient (d/dx, d/dz) of the height D h on the plane, and the normal of a gradient.
    const auto gradient = [&](const vec3& q) {
        const vec2 uv = vec2(q.x, q.z) / 2.0f + vec2(0.5f);
        const float a = 2.0f * kPi * 3.0f, b = 2.0f * kPi * 2.0f;
        return 0.05f * vec3(0.5f * a * std::cos(a * uv.x) * std::sin(b * uv.y) / 2.0f, 0.0f,
                            0.5f * b * std::sin(a * uv.x) * std::cos(b * uv.y) / 2.0f);
    };
    const auto normal_of = [](const vec3& g) { return glm::normalize(vec3(-g.x, 1.0f, -g.z)); };
    const auto angle = [](const vec3& u, const vec3& v) {
        return glm::degrees(std::acos(std::clamp(double(glm::dot(u, v)), -1.0, 1.0)));
    };
    double at_p = 0.0, forward_differences = 0.0;
    int n = 0;
    for (int y = 8; y < 56; ++y)
        for (int x = 8; x < 56; ++x) {
            const vec3 q(film.at(x, y, film_channel("position.X")), 0.0f,
                         film.at(x, y, film_channel("position.Z")));
            const vec3 got = glm::normalize(vec3(film.at(x, y, film_channel("normal.X")),
                                                 film.at(x, y, film_channel("normal.Y")),
                                                 film.at(x, y, film_channel("normal.Z"))));
            // The pixel's width across the ray: the distance times the angle by which a pixel
            // step turns the unit ray direction, (step - (step . dir) dir) / |d| for a pinhole
            // whose image plane is at distance 1 (|d| = 1 / cos of the angle to the axis).
            const vec3 to = q - eye;
            const vec3 dir = glm::normalize(to);
            const float c = glm::dot(dir, forward);
            const float across_x = std::sqrt(1.0f - sqr(glm::dot(dir, right)));
            const float across_y = std::sqrt(1.0f - sqr(glm::dot(dir, up)));
            const float w = glm::length(to) * pixel_angle * c * 0.5f * (across_x + across_y);
            // A forward difference along a is the derivative along a half a step on (up to
            // O(w^2)), and likewise along b.
            const vec3 g = glm::dot(gradient(q + 0.5f * w * step_a), step_a) * step_a +
                           glm::dot(gradient(q + 0.5f * w * step_b), step_b) * step_b;
            at_p += angle(got, normal_of(gradient(q)));
            forward_differences += angle(got, normal_of(g));
            ++n;
        }
    at_p /= n;
    forward_differences /= n;
    std::cout << "Cycles' step: mean " << at_p << " degrees from the true normal at p, "
              << forward_differences << " from pixel-wide forward differences along a and b\n";
    EXPECT_GT(at_p, 0.5) << "a pixel-wide forward difference is visibly off at p";
    EXPECT_LT(forward_differences, 0.1 * at_p);
}

// Bump mapping a height image and normal mapping the map height2normal makes of it (same
// depth and extent) describe the same relief: their normal layers agree.
TEST(BumpMap, AgreesWithTheNormalMapHeight2normalMakes) {
    const int res = 256;
    const std::string file = write_sine_height(res);
    std::vector<float> heights(size_t(res) * res);
    {
        auto in = OIIO::ImageInput::open(file);
        ASSERT_TRUE(in);
        ASSERT_TRUE(in->read_image(0, 0, 0, 1, OIIO::TypeDesc::FLOAT, heights.data()));
    }
    HeightToNormalParams hp;
    hp.scale = HeightScale::from_units(0.05, 2.0, 2.0, res, res);  // the plane is 2 x 2
    const std::vector<float> n = height_to_normal(heights.data(), res, res, hp);
    std::vector<float> rgb(n.size());
    for (size_t i = 0; i < n.size(); ++i) rgb[i] = 0.5f * n[i] + 0.5f;
    const fs::path dir = fs::path(file).parent_path();
    const std::string map = (dir / "sine_normal.exr").string();
    {
        auto out = OIIO::ImageOutput::create(map);
        ASSERT_TRUE(out && out->open(map, OIIO::ImageSpec(res, res, 3, OIIO::TypeDesc::FLOAT)));
        ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, rgb.data()));
    }
    const glm::mat2 id(1.0f);
    const Film bump = render_scene(plane_scene(
        true, {{"height", {{"texture", file}}}, {"scale", 0.05}}, id, IntegratorKind::Aov));
    Scene mapped_scene = plane_scene(false, {}, id, IntegratorKind::Aov);
    add_detail(mapped_scene, 0, "normal_map", {{"texture", {{"texture", map}}}});
    const Film mapped = render_scene(mapped_scene);
    double worst = 0.0, sum = 0.0;
    int count = 0;
    for (int y = 0; y < bump.height(); ++y)
        for (int x = 0; x < bump.width(); ++x) {
            if (bump.at(x, y, film_channel("A")) != 1.0f) continue;
            const vec2 uv(bump.at(x, y, film_channel("uv.U")), bump.at(x, y, film_channel("uv.V")));
            if (std::min({uv.x, uv.y, 1.0f - uv.x, 1.0f - uv.y}) < 0.03f) continue;
            const auto normal = [&](const Film& f) {
                return glm::normalize(vec3(f.at(x, y, film_channel("normal.X")),
                                           f.at(x, y, film_channel("normal.Y")),
                                           f.at(x, y, film_channel("normal.Z"))));
            };
            const double e = glm::degrees(
                std::acos(std::clamp(double(glm::dot(normal(bump), normal(mapped))), -1.0, 1.0)));
            worst = std::max(worst, e);
            sum += e;
            ++count;
        }
    ASSERT_GT(count, 2000);
    std::cout << "bump vs normal_map(height2normal): worst " << worst << ", mean " << sum / count
              << " degrees\n";
    EXPECT_LT(worst, 0.5);
}

// A bump stacks on a normal map: with a constant tilted normal map first, the bump tilts the
// mapped normal (dP/du and dP/dv taken in its tangent plane), not the geometric one.
TEST(BumpMap, StacksOnTopOfANormalMap) {
    const glm::mat2 id(1.0f);
    const float tilt = glm::radians(25.0f);
    const vec3 c(std::sin(tilt), 0.0f, std::cos(tilt));  // tangent space: towards +u
    Scene scene = plane_scene(false, {}, id, IntegratorKind::Aov);
    for (const auto& [plugin, params] : std::vector<std::pair<std::string, nlohmann::json>>{
             {"normal_map", {{"texture", {0.5 * c.x + 0.5, 0.5 * c.y + 0.5, 0.5 * c.z + 0.5}}}},
             {"bump_map", {{"pattern", "sine"}, {"pattern_repeat", {3, 2, 0}}, {"scale", 0.05}}}})
        add_detail(scene, 0, plugin, params);
    const Film film = render_scene(scene);
    // The plane: dP/du = (2, 0, 0), dP/dv = (0, 0, 2), tangent-space +y = -z, normal +y.
    const vec3 n_map = glm::normalize(vec3(c.x, c.z, -c.y));
    double worst = 0.0;
    int count = 0;
    for (int y = 0; y < film.height(); ++y)
        for (int x = 0; x < film.width(); ++x) {
            if (film.at(x, y, film_channel("A")) != 1.0f) continue;
            const vec2 uv(film.at(x, y, film_channel("uv.U")), film.at(x, y, film_channel("uv.V")));
            const float a = 2.0f * kPi * 3.0f, b = 2.0f * kPi * 2.0f;
            const float dd_du = 0.05f * 0.5f * a * std::cos(a * uv.x) * std::sin(b * uv.y);
            const float dd_dv = 0.05f * 0.5f * b * std::sin(a * uv.x) * std::cos(b * uv.y);
            const vec3 dpdu(2, 0, 0), dpdv(0, 0, 2);
            const vec3 tu = dpdu - glm::dot(dpdu, n_map) * n_map;
            const vec3 tv = dpdv - glm::dot(dpdv, n_map) * n_map;
            vec3 want = glm::cross(tu + dd_du * n_map, tv + dd_dv * n_map);
            if (glm::dot(want, n_map) < 0.0f) want = -want;
            want = glm::normalize(want);
            const vec3 got = glm::normalize(vec3(film.at(x, y, film_channel("normal.X")),
                                                 film.at(x, y, film_channel("normal.Y")),
                                                 film.at(x, y, film_channel("normal.Z"))));
            worst = std::max(
                worst, glm::degrees(std::acos(std::clamp(double(glm::dot(got, want)), -1.0, 1.0))));
            ++count;
        }
    ASSERT_GT(count, 2000);
    EXPECT_LT(worst, 0.05);
    // And the result is really tilted by the map (not the bump about the geometric normal).
    EXPECT_GT(glm::degrees(std::acos(double(n_map.y))), 20.0);
}

// `--detail normal` on a material that carries only a height: the height becomes the normal
// map height2normal would bake for this surface, which on a plane with orthogonal uvs is the
// bump's (and the relief's) normal.
TEST(BumpMap, HeightOnlyMaterialRendersInNormalMode) {
    const nlohmann::json p = {{"pattern", "sine"}, {"pattern_repeat", {3, 2, 0}}, {"scale", 0.05}};
    const glm::mat2 id(1.0f);
    const Film bump = render_scene(plane_scene(true, p, id, IntegratorKind::Aov));
    Scene scene = plane_scene(true, p, id, IntegratorKind::Aov);
    apply_detail_mode(scene, "normal");
    ASSERT_EQ(scene.materials[0].detail.size(), 1u);
    EXPECT_STREQ(scene.materials[0].detail[0]->mode(), "normal");
    const Film normal = render_scene(scene);
    double worst = 0.0;
    for (int y = 0; y < bump.height(); ++y)
        for (int x = 0; x < bump.width(); ++x) {
            if (bump.at(x, y, film_channel("A")) != 1.0f) continue;
            const auto n = [&](const Film& f) {
                return glm::normalize(vec3(f.at(x, y, film_channel("normal.X")),
                                           f.at(x, y, film_channel("normal.Y")),
                                           f.at(x, y, film_channel("normal.Z"))));
            };
            worst = std::max(worst, glm::degrees(std::acos(std::clamp(
                                        double(glm::dot(n(bump), n(normal))), -1.0, 1.0))));
        }
    EXPECT_LT(worst, 0.05);
}

// The march skips the lookups of samples above HeightImage::bounds, so the bounds must hold
// the B-spline height everywhere a march reads it: inside the image and far outside it, for
// every wrap mode (a mirrored image is not bounded outside [0, 1), and must say so), on a
// rough random image and a constant one. A bound that cuts the surface would change what a
// march finds. And they must be tight enough to skip: on this image the window of 4 x 4 texels
// spans much less than the whole range at most points.
TEST(HeightImage, BoundsHoldTheBsplineHeightEverywhere) {
    const int w = 37, h = 23;
    std::vector<float> texels(size_t(w) * h);
    uint32_t state = 7;
    for (float& t : texels) t = float((state = state * 1664525u + 1013904223u) >> 8) * 0x1p-24f;
    for (int k = 0; k < w * h; k += 5) texels[size_t(k)] = 0.0f;  // deep pits among them
    int checked = 0, unbounded = 0, tight = 0;
    for (Wrap wrap : {Wrap::Repeat, Wrap::Clamp, Wrap::Mirror, Wrap::Black}) {
        const HeightImage image(w, h, texels, wrap, wrap);
        for (int i = 0; i < 20000; ++i) {
            const float u = float((state = state * 1664525u + 1013904223u) >> 8) * 0x1p-24f;
            const float v = float((state = state * 1664525u + 1013904223u) >> 8) * 0x1p-24f;
            // Mostly inside, a fifth up to three periods outside.
            const vec2 uv = i % 5 == 0 ? vec2(6.0f * u - 3.0f, 6.0f * v - 3.0f) : vec2(u, v);
            float lo, hi;
            image.bounds(uv, lo, hi);
            if (hi >= kInfinity) {
                ++unbounded;
                EXPECT_EQ(wrap, Wrap::Mirror) << "only a mirrored image is unbounded";
                continue;
            }
            const float value = image.bspline_value(uv);
            ASSERT_LE(value, hi) << "at " << uv.x << ", " << uv.y;
            ASSERT_GE(value, lo) << "at " << uv.x << ", " << uv.y;
            tight += hi - lo < 0.999f ? 1 : 0;
            ++checked;
        }
    }
    EXPECT_GT(unbounded, 0);
    EXPECT_GT(checked, 70000);
    EXPECT_GT(tight, checked / 20) << "the windows' bounds are tighter than the whole range";
    const HeightImage flat(4, 4, std::vector<float>(16, 0.3f), Wrap::Repeat, Wrap::Repeat);
    float lo, hi;
    flat.bounds(vec2(0.4f, 0.7f), lo, hi);
    EXPECT_LE(lo, 0.3f);
    EXPECT_GE(hi, 0.3f);
    EXPECT_LT(hi - lo, 1e-4f);
}

TEST(HeightImage, BsplineDerivativesAreContinuousAndBilinearOnesJump) {
    // A smooth field sampled on 32 x 32 texels; probe dh/du just left and right of every
    // texel centre line crossing (where the bilinear slope changes).
    const int res = 32;
    std::vector<float> texels(size_t(res) * res);
    for (int y = 0; y < res; ++y)
        for (int x = 0; x < res; ++x)
            texels[size_t(y) * res + x] = std::sin(2.0f * kPi * (float(x) + 0.5f) / res);
    const HeightImage image(res, res, texels, Wrap::Repeat, Wrap::Repeat);
    double jump_bspline = 0.0, jump_bilinear = 0.0, slope = 0.0;
    for (int x = 0; x < res; ++x) {
        const float u = (float(x) + 0.5f) / res;  // a texel centre: the bilinear slope changes
        const vec2 left(u - 1e-4f, 0.5f), right(u + 1e-4f, 0.5f);
        jump_bspline = std::max(
            jump_bspline, double(std::abs(image.bspline(right).dh_du - image.bspline(left).dh_du)));
        jump_bilinear =
            std::max(jump_bilinear,
                     double(std::abs(image.bilinear(right).dh_du - image.bilinear(left).dh_du)));
        slope = std::max(slope, double(std::abs(image.bspline(vec2(u, 0.5f)).dh_du)));
    }
    std::cout << "largest dh/du jump at texel centres: B-spline " << jump_bspline << ", bilinear "
              << jump_bilinear << " (largest slope " << slope << ")\n";
    EXPECT_LT(jump_bspline, 0.01 * slope);
    EXPECT_GT(jump_bilinear, 0.1 * slope);
    // A constant image has exactly zero derivatives and its exact value.
    const HeightImage flat(4, 4, std::vector<float>(16, 0.3f), Wrap::Repeat, Wrap::Repeat);
    const HeightSample s = flat.bspline(vec2(0.37f, 0.81f));
    EXPECT_EQ(s.h, 0.3f);
    EXPECT_EQ(s.dh_du, 0.0f);
    EXPECT_EQ(s.dh_dv, 0.0f);
}

}  // namespace
}  // namespace relief::test
