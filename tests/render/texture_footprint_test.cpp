// tests/render/texture_footprint_test.cpp: texture footprints that shrink with the sample count
// (RenderSettings::texture_filter, footprint_scale), measured against point-sampled truth.
//
// A camera sample's ray differentials set how wide a texture lookup filters. One pixel wide at
// every spp, the lookups blur the map by a pixel's footprint on top of the pixel filter, and the
// converged image is biased (measured before the change on the Khronos models below: mean 0.36
// and 0.52 degrees, p95 2.7 and 4.5 degrees, flat from 16 to 256 spp). With footprint_scale
// they shrink to 1/sqrt(spp) of a pixel (at least 1/8), so the image converges to what point
// lookups give.
//
// The truth is computed here, not by the renderer's sampler or film: per pixel a 4 x 4 grid of
// rays through the centres of the pixel's 16 sub-squares, each intersected with Embree and
// shaded by make_shading_point with no ray differentials (a point lookup: bilinear on the
// finest MIP level, tangents by Relief's MikkTSpace), the 16 technique normals (n_detail,
// the `normal` layer) averaged.
#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <iostream>

#include "renderer/integrators/surface.h"
#include "renderer/scene/load.h"
#include "tests/render/render_fixture.h"

namespace relief::test {
namespace {

namespace fs = std::filesystem;

/// The mean of grid x grid point-sampled technique normals per pixel (zero where any ray
/// misses).
std::vector<vec3> point_sampled_normals(const Scene& scene, const Camera& camera, int width,
                                        int height, int grid = 4) {
    Accel accel(scene);
    const PinholeCamera pinhole(camera, width, height, 0.0f);
    std::vector<vec3> out(size_t(width) * height, vec3(0.0f));
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            vec3 sum(0.0f);
            bool all = true;
            for (int j = 0; j < grid && all; ++j)
                for (int i = 0; i < grid && all; ++i) {
                    const CameraRay cr =
                        pinhole.generate(float(x) + (float(i) + 0.5f) / float(grid),
                                         float(y) + (float(j) + 0.5f) / float(grid));
                    Hit hit;
                    if (!accel.intersect(cr.ray, hit)) {
                        all = false;
                        break;
                    }
                    ShadingPoint sp;
                    make_shading_point(scene, cr.ray, nullptr, hit, scene.settings.normal_policy,
                                       sp);
                    sum += sp.n_detail;
                }
            if (all) out[size_t(y) * width + x] = sum;
        }
    return out;
}

struct AngleStats {
    double mean = 0.0, p95 = 0.0;  // degrees
    size_t pixels = 0;
};

/// Angles between the film's `normal` layer and the truth, on pixels the film covers fully and
/// every truth ray hits.
AngleStats compare_normals(const Film& film, const std::vector<vec3>& truth) {
    const int nx = film_channel("normal.X"), ny = film_channel("normal.Y"),
              nz = film_channel("normal.Z"), alpha = film_channel("A");
    std::vector<double> angles;
    for (int y = 0; y < film.height(); ++y)
        for (int x = 0; x < film.width(); ++x) {
            const vec3 t = truth[size_t(y) * film.width() + x];
            if (film.at(x, y, alpha) < 1.0f || glm::length(t) == 0.0f) continue;
            const vec3 n(film.at(x, y, nx), film.at(x, y, ny), film.at(x, y, nz));
            const double c = glm::dot(glm::normalize(n), glm::normalize(t));
            angles.push_back(glm::degrees(std::acos(std::clamp(c, -1.0, 1.0))));
        }
    AngleStats s;
    s.pixels = angles.size();
    if (angles.empty()) return s;
    for (double a : angles) s.mean += a;
    s.mean /= double(angles.size());
    std::sort(angles.begin(), angles.end());
    s.p95 = angles[size_t(0.95 * double(angles.size() - 1))];
    return s;
}

/// The `normal` layer of `scene` from `camera` (AOV integrator, box filter).
Film render_normals(Scene scene, const Camera& camera, int size, int spp, TextureFilter filter) {
    scene.cameras = {camera};
    scene.settings.camera = "";
    scene.settings.width = scene.settings.height = size;
    scene.settings.spp = spp;
    scene.settings.integrator = IntegratorKind::Aov;
    scene.settings.filter = FilterKind::Box;
    scene.settings.texture_filter = filter;
    return render_scene(scene);
}

std::string khronos_model(const std::string& name) {
    return std::string(RELIEF_SHARED_DIR) + "/data/gltf/" + name + "/glTF/" + name + ".gltf";
}

/// A plane whose 1024 x 1024 tangent-space normal map holds the exact normals of the height
/// 0.002 sin(2 pi 24 u) sin(2 pi 18 v) on a 1 m plane (slopes up to 0.3), seen at 35 degrees
/// elevation: a period of the relief spans 5 to 7 pixels, so that a pixel-wide footprint blurs
/// it visibly (the texels are a fifth of a pixel wide or less: the MIP levels matter).
Scene sine_normal_map_plane() {
    Scene scene = empty_scene();
    const int material = add_material(scene, "diffuse", {{"reflectance", {0.8, 0.8, 0.8}}});
    constexpr int kTexels = 1024;
    std::vector<float> rgb(size_t(kTexels) * kTexels * 3);
    const float two_pi = 6.2831853f, depth = 0.002f;
    for (int y = 0; y < kTexels; ++y)
        for (int x = 0; x < kTexels; ++x) {
            const float u = (float(x) + 0.5f) / kTexels, v = (float(y) + 0.5f) / kTexels;
            const float dh_du = depth * two_pi * 24.0f * std::cos(two_pi * 24.0f * u) *
                                std::sin(two_pi * 18.0f * v);
            const float dh_dv = depth * two_pi * 18.0f * std::sin(two_pi * 24.0f * u) *
                                std::cos(two_pi * 18.0f * v);
            // Tangent-space normal of the height over a 1 m uv square; +y of the map is -v.
            const vec3 n = glm::normalize(vec3(-dh_du, dh_dv, 1.0f));
            for (int c = 0; c < 3; ++c) rgb[(size_t(y) * kTexels + x) * 3 + c] = 0.5f * n[c] + 0.5f;
        }
    const fs::path dir =
        fs::temp_directory_path() / ("relief-footprint-test-" + std::to_string(getpid()));
    fs::create_directories(dir);
    const std::string path = (dir / "sine-normals.exr").string();
    auto out = OIIO::ImageOutput::create(path);
    EXPECT_TRUE(out &&
                out->open(path, OIIO::ImageSpec(kTexels, kTexels, 3, OIIO::TypeDesc::FLOAT)));
    EXPECT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, rgb.data()));
    out->close();
    add_detail(scene, material, "normal_map", {{"texture", {{"texture", path}}}});
    Mesh plane = make_plane(1.0f, 1);
    plane.material = material;
    scene.meshes.push_back(plane);
    return scene;
}

// The `normal` layer converges to the point-sampled truth as spp grows: from 4 to 64 spp its
// mean angle to the truth (16 x 16 point samples per pixel) falls at least 4 times (measured:
// 0.55 to 0.033 degrees). With a pixel-wide footprint at every spp it barely falls (1.40 to
// 1.36 degrees): the blur's bias stays.
TEST(TextureFootprint, NormalLayerConvergesToPointSamplesAsSppGrows) {
    const Scene scene = sine_normal_map_plane();
    const float e = glm::radians(35.0f);
    const Camera camera = look_at(1.3f * vec3(0.0f, std::sin(e), std::cos(e)), vec3(0.0f), 40.0f);
    constexpr int kSize = 160;
    const std::vector<vec3> truth = point_sampled_normals(scene, camera, kSize, kSize, 16);
    double mean[2];
    const int spps[2] = {4, 64};
    for (int k = 0; k < 2; ++k) {
        const AngleStats s = compare_normals(
            render_normals(scene, camera, kSize, spps[k], TextureFilter::Footprint), truth);
        EXPECT_GT(s.pixels, 8000u);
        mean[k] = s.mean;
        std::cout << spps[k] << " spp: mean " << s.mean << ", p95 " << s.p95 << " degrees\n";
    }
    EXPECT_GT(mean[0], 4.0 * mean[1]) << "the error must fall at least 4x from 4 to 64 spp";
    // Point lookups at 64 spp are the truth up to sampling: closer still.
    const AngleStats point =
        compare_normals(render_normals(scene, camera, kSize, 64, TextureFilter::Point), truth);
    std::cout << "point lookups, 64 spp: mean " << point.mean << " degrees\n";
    EXPECT_LT(point.mean, mean[1] * 1.5);
}

class KhronosFootprints : public testing::TestWithParam<const char*> {};

// The render-fidelity view of the Khronos models (camera at (0, 0, 4.25) looking at the origin,
// 45 degree vertical field of view), 512 x 512, 64 spp, box filter: the `normal` layer within
// 0.05 degrees of the truth on average and 0.5 degrees at the 95th percentile. (The threshold is
// about twice what point lookups themselves reach against this truth, 0.02 degrees: the 64
// Sobol' samples and the 16 grid rays see the normals of a pixel at different places.)
TEST_P(KhronosFootprints, NormalLayerConvergesToPointSampledNormals) {
    const std::string path = khronos_model(GetParam());
    if (!fs::is_regular_file(path)) GTEST_SKIP() << "shared glTF sample model not found: " << path;
    const Scene scene = load_scene(path);
    const Camera camera = look_at(vec3(0.0f, 0.0f, 4.25f), vec3(0.0f), 45.0f);
    constexpr int kSize = 512;
    const std::vector<vec3> truth = point_sampled_normals(scene, camera, kSize, kSize);
    const AngleStats footprint =
        compare_normals(render_normals(scene, camera, kSize, 64, TextureFilter::Footprint), truth);
    std::cout << GetParam() << ", footprint at 64 spp: mean " << footprint.mean << ", p95 "
              << footprint.p95 << " degrees over " << footprint.pixels << " pixels\n";
    EXPECT_GT(footprint.pixels, 50000u);
    EXPECT_LT(footprint.mean, 0.05);
    EXPECT_LT(footprint.p95, 0.5);
}

INSTANTIATE_TEST_SUITE_P(Khronos, KhronosFootprints,
                         testing::Values("NormalTangentTest", "NormalTangentMirrorTest"));

}  // namespace
}  // namespace relief::test
