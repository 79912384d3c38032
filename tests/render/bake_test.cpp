// tests/render/bake_test.cpp: `relief bake` (renderer/bake/bake.h) on cases with known maps.
//
// Identity: HIGH is a plane displaced by a known height with Relief's own tessellation, LOW the
// plane. The baked distance must be the height's offset (h - midlevel) D, and the baked
// tangent-space normals those that height2normal computes from the same height, read back by
// normal_map exactly: the bake and the render share one frame.
#include "renderer/bake/bake.h"

#include <algorithm>
#include <cmath>
#include <iostream>

#include "renderer/film/height_maps.h"
#include "renderer/scene/displace.h"
#include "tests/render/render_fixture.h"

namespace relief::test {
namespace {

constexpr float kDepth = 0.05f;  // D, world units, on a 1 m plane
constexpr float kTwoPi = 6.2831853f;

/// The test's height: 0.5 + 0.5 sin(2 pi 3 u) sin(2 pi 2 v), slopes up to 0.47 at D = 0.05.
float known_height(vec2 uv) {
    return 0.5f + 0.5f * std::sin(kTwoPi * 3.0f * uv.x) * std::sin(kTwoPi * 2.0f * uv.y);
}

/// A 1 m plane whose material displaces it by known_height (midlevel 0.5), tessellated
/// uniformly at `level` micro-edges per base edge; returns the displaced scene (HIGH).
Scene displaced_plane(int level) {
    Scene scene = empty_scene();
    const int material = add_material(scene, "diffuse", {{"reflectance", 0.5}});
    // The pattern `sine` is 0.5 + 0.5 sin(2 pi a u) sin(2 pi b v) with a x b periods.
    add_detail(scene, material, "displacement",
               {{"pattern", "sine"},
                {"pattern_repeat", {3, 2, 0}},
                {"scale", kDepth},
                {"midlevel", 0.5},
                {"tessellation", "uniform"},
                {"level", level}});
    Mesh plane = make_plane(1.0f, 1);
    plane.material = material;
    scene.meshes.push_back(plane);
    displace_scene(scene, look_at(vec3(0, 2, 0.01f), vec3(0.0f), 40.0f), 256, 256);
    return scene;
}

Scene flat_plane() {
    Scene scene = empty_scene();
    const int material = add_material(scene, "diffuse", {{"reflectance", 0.5}});
    Mesh plane = make_plane(1.0f, 1);
    plane.material = material;
    scene.meshes.push_back(plane);
    return scene;
}

// The baked height equals the known one to RMSE < 1 % of D (measured: see the output; the
// tessellation's chords between micro-vertices are the only difference), and the baked normals
// equal height2normal's of the known height to a median under 0.5 degrees.
TEST(Bake, DisplacedPlaneGivesBackItsHeightAndNormals) {
    const Scene high = displaced_plane(512);
    const Scene low = flat_plane();
    BakeOptions o;
    o.size = 256;
    o.samples = 2;
    o.front = o.back = 2.0f * kDepth;
    const BakeResult r = bake_maps(high, low, o, "plane");
    ASSERT_EQ(r.size, 256);
    EXPECT_EQ(r.misses, 0u);
    EXPECT_EQ(r.texels_covered, size_t(256 * 256));
    EXPECT_LT(r.overlap_fraction, 1e-9) << "the plane's two triangles share their diagonal";

    // Heights at the texel centres, as the bake samples them (its 2 x 2 samples average).
    const int n = r.size;
    std::vector<float> heights(size_t(n) * n);
    double sum_sq = 0.0;
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            double mean = 0.0;
            for (int j = 0; j < 2; ++j)
                for (int i = 0; i < 2; ++i)
                    mean += known_height(vec2((float(x) + (float(i) + 0.5f) / 2.0f) / float(n),
                                              (float(y) + (float(j) + 0.5f) / 2.0f) / float(n)));
            mean /= 4.0;
            heights[size_t(y) * n + x] = float(mean);
            const double d = r.distance[size_t(y) * n + x] - (mean - 0.5) * kDepth;
            sum_sq += d * d;
        }
    const double rmse = std::sqrt(sum_sq / double(n * n)) / kDepth;
    std::cout << "height RMSE " << 100.0 * rmse << " % of D\n";
    EXPECT_LT(rmse, 0.01);
    float scale = 0.0f, midlevel = 0.0f;
    height_scale(r, scale, midlevel);
    EXPECT_NEAR(scale, kDepth, 0.02f * kDepth) << "the distances span the relief";
    EXPECT_NEAR(midlevel, 0.5f, 0.02f);

    HeightToNormalParams p;
    p.scale = HeightScale::from_units(kDepth, 1.0, 1.0, n, n);
    const std::vector<float> expected = height_to_normal(heights.data(), n, n, p);
    std::vector<double> angles;
    for (size_t i = 0; i < size_t(n) * n; ++i) {
        const vec3 a(r.normal_tangent[3 * i], r.normal_tangent[3 * i + 1],
                     r.normal_tangent[3 * i + 2]);
        const vec3 b(expected[3 * i], expected[3 * i + 1], expected[3 * i + 2]);
        angles.push_back(glm::degrees(std::acos(std::clamp(double(glm::dot(a, b)), -1.0, 1.0))));
    }
    std::sort(angles.begin(), angles.end());
    const double median = angles[angles.size() / 2], p99 = angles[angles.size() * 99 / 100];
    std::cout << "normals against height2normal: median " << median << ", p99 " << p99
              << " degrees\n";
    EXPECT_LT(median, 0.5);
}

// Texels outside LOW's uv islands are filled from their neighbours (padding), and stay marked
// as uncovered; a LOW without the uv set, or without area, is refused by name.
TEST(Bake, PaddingFillsOutsideTheIslandsAndBadLowMeshesAreRefused) {
    const Scene high = displaced_plane(64);
    Scene low = flat_plane();
    for (vec2& uv : low.meshes[0].uvs[0]) uv = 0.25f + 0.5f * uv;  // the centre quarter only
    BakeOptions o;
    o.size = 64;
    o.samples = 1;
    o.padding = 4;
    o.front = o.back = 2.0f * kDepth;
    const BakeResult r = bake_maps(high, low, o, "quarter");
    EXPECT_EQ(r.texels_covered, size_t(32 * 32));
    // A texel 2 outside the island is padded (not the flat default), one 10 outside is not.
    const auto texel = [&](int x, int y) { return size_t(y) * 64 + size_t(x); };
    EXPECT_EQ(r.coverage[texel(14, 30)], 0.0f);
    EXPECT_NE(r.normal_tangent[3 * texel(14, 30)], 0.0f);
    EXPECT_EQ(r.normal_tangent[3 * texel(4, 30)], 0.0f);
    EXPECT_EQ(r.normal_tangent[3 * texel(4, 30) + 2], 1.0f);

    Scene no_uvs = flat_plane();
    no_uvs.meshes[0].uvs.clear();
    try {
        bake_maps(high, no_uvs, o, "low.glb");
        FAIL() << "a LOW without uvs must be refused";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("low.glb: mesh \"plane\" has no uv set 0"),
                  std::string::npos)
            << e.what();
    }
    Scene flat = flat_plane();
    for (vec3& p : flat.meshes[0].positions) p.x = 0.0f;
    EXPECT_THROW(bake_maps(high, flat, o, "flat.glb"), InputError);
}

}  // namespace
}  // namespace relief::test
