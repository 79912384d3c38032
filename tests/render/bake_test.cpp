// tests/render/bake_test.cpp: `relief bake` (renderer/bake/bake.h) on cases with known maps.
//
// Identity: HIGH is a plane displaced by a known height with Relief's own tessellation, LOW the
// plane. The baked distance must be the height's offset (h - midlevel) D, and the baked
// tangent-space normals those that height2normal computes from the same height, read back by
// normal_map exactly: the bake and the render share one frame.
#include "renderer/bake/bake.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>

#include "renderer/film/film.h"
#include "renderer/film/height_maps.h"
#include "renderer/integrators/surface.h"
#include "renderer/scene/displace.h"
#include "renderer/scene/load.h"
#include "tests/common/run_command.h"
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

    // Two copies of the plane share one uv square: half the samples are claimed twice.
    Scene twice = flat_plane();
    twice.meshes.push_back(twice.meshes[0]);
    const BakeResult overlapped = bake_maps(high, twice, o, "twice.glb");
    EXPECT_NEAR(overlapped.overlap_fraction, 0.5, 1e-6);
}

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
    const fs::path dir =
        fs::temp_directory_path() / ("relief-bake-test-" + std::to_string(getpid())) / name;
    fs::create_directories(dir);
    return dir;
}

/// A built-in sphere (radius 1, `resolution` segments) displaced by the `bumps` pattern at a
/// uniform level, and the same sphere undisplaced: a curved HIGH and its LOW.
void bumpy_sphere(int resolution, int level, Scene& high, Scene& low) {
    for (Scene* s : {&high, &low}) {
        *s = empty_scene();
        const int material = add_material(*s, "diffuse", {{"reflectance", 0.5}});
        if (s == &high)
            add_detail(*s, material, "displacement",
                       {{"pattern", "bumps"},
                        {"pattern_repeat", {16, 8, 0}},
                        {"scale", 0.04},
                        {"midlevel", 0.0},
                        {"tessellation", "uniform"},
                        {"level", level}});
        Mesh sphere = make_uv_sphere(1.0f, resolution);
        sphere.material = material;
        s->meshes.push_back(sphere);
    }
    displace_scene(high, look_at(vec3(0, 0, 4), vec3(0.0f), 40.0f), 256, 256);
}

/// Angles (degrees, sorted) between what the renderer shades on LOW with the baked map (the
/// `normal` layer's n_detail, a point lookup) and HIGH's normal where the bake's ray meets it,
/// at `count` random points of LOW at least `margin` texels (of a `size`-texel map) from any of
/// LOW's edges in uv.
std::vector<double> rendered_against_high(const Scene& high, const Scene& low_plain,
                                          const std::string& map, const std::string& y, int count,
                                          int size, float margin) {
    Scene low = low_plain;
    low.materials[0].detail = {
        make_detail(low, "normal_map", {{"texture", {{"texture", map}}}, {"y", y}})};
    Accel low_accel(low), high_accel(high);
    const Mesh& m = low.meshes[0];
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u01(0.0f, 1.0f);
    std::vector<double> angles;
    while (int(angles.size()) < count) {
        const glm::uvec3 c = m.triangle(size_t(u01(rng) * float(m.triangle_count() - 1)));
        float b1 = u01(rng), b2 = u01(rng);
        if (b1 + b2 > 1.0f) b1 = 1.0f - b1, b2 = 1.0f - b2;
        // Distance to each edge in texels: b_k times the triangle's height over edge k.
        const vec2 t0 = m.uvs[0][c[0]] * float(size), t1 = m.uvs[0][c[1]] * float(size),
                   t2 = m.uvs[0][c[2]] * float(size);
        const float twice_area =
            std::abs((t1.x - t0.x) * (t2.y - t0.y) - (t1.y - t0.y) * (t2.x - t0.x));
        const float b[3] = {1.0f - b1 - b2, b1, b2};
        const float edge[3] = {glm::length(t2 - t1), glm::length(t0 - t2), glm::length(t1 - t0)};
        bool near_edge = false;
        for (int k = 0; k < 3; ++k) near_edge |= b[k] * twice_area / edge[k] < margin;
        if (near_edge) continue;
        const vec3 p =
            (1.0f - b1 - b2) * m.positions[c[0]] + b1 * m.positions[c[1]] + b2 * m.positions[c[2]];
        const vec3 n = glm::normalize(p);  // the sphere's averaged normal
        Ray ray;
        ray.origin = p + 0.1f * n;
        ray.dir = -n;
        Hit hit;
        if (!low_accel.intersect(ray, hit)) continue;
        ShadingPoint sp;
        make_shading_point(low, ray, nullptr, hit, NormalPolicy::Leave, sp);
        Hit on_high;
        if (!high_accel.intersect(ray, on_high)) continue;
        const Mesh& h = high.meshes[on_high.mesh];
        const glm::uvec3 hc = h.triangle(on_high.prim);
        const float hb1 = on_high.barycentric.x, hb2 = on_high.barycentric.y;
        const vec3 n_high = glm::normalize((1.0f - hb1 - hb2) * h.normals[hc[0]] +
                                           hb1 * h.normals[hc[1]] + hb2 * h.normals[hc[2]]);
        // Pole triangles' uv fans are degenerate for any map: keep to |y| < 0.9.
        if (std::abs(p.y) > 0.9f) continue;
        angles.push_back(
            glm::degrees(std::acos(std::clamp(double(glm::dot(sp.n_detail, n_high)), -1.0, 1.0))));
    }
    std::sort(angles.begin(), angles.end());
    return angles;
}

// The synced basis: LOW rendered with Relief's bake shows HIGH's normals, to a median under 0.5
// degrees and a p99 under 3 (bilinear lookups of a 1024^2 map between texel centres; measured
// 0 and 0.35). Points within 2 texels of LOW's edges are left out: HIGH's shading normals
// (Relief's displacement) jump across base edges, because dP/du changes from one base triangle
// to the next, and no map holds a jump (there the p99 is 5.6 degrees). Decoded with the other
// green convention the same map is far off, so the test sees the frame.
TEST(Bake, LowWithTheBakedMapShadesHighsNormals) {
    Scene high, low;
    bumpy_sphere(24, 48, high, low);
    BakeOptions o;
    o.size = 1024;
    o.samples = 2;
    o.front = o.back = 0.1f;
    const BakeResult r = bake_maps(high, low, o, "sphere");
    EXPECT_LT(double(r.misses), 1e-3 * double(r.rays));
    std::vector<float> encoded(r.normal_tangent.size());
    for (size_t i = 0; i < encoded.size(); ++i) encoded[i] = 0.5f * r.normal_tangent[i] + 0.5f;
    const std::string map = (scratch("synced") / "normal.exr").string();
    write_float_image(map, r.size, r.size, {"R", "G", "B"}, encoded.data());
    const std::vector<double> gl = rendered_against_high(high, low, map, "gl", 4000, r.size, 2.0f);
    const double median = gl[gl.size() / 2], p99 = gl[gl.size() * 99 / 100];
    std::cout << "rendered vs high: median " << median << ", p99 " << p99 << " degrees\n";
    EXPECT_LT(median, 0.5);
    EXPECT_LT(p99, 3.0);
    const std::vector<double> dx = rendered_against_high(high, low, map, "dx", 1000, r.size, 2.0f);
    std::cout << "decoded as dx: median " << dx[dx.size() / 2] << " degrees\n";
    EXPECT_GT(dx[dx.size() / 2], 5.0 * median + 1.0);
}

// A cage of LOW's topology (here LOW scaled by 1.1: on a sphere the rays then run along the
// same radial directions as the averaged normals) bakes what the constant-offset cage bakes, to
// within a small fraction of the relief; a cage of other topology is refused.
TEST(Bake, CageMeshOfLowsTopology) {
    Scene high, low;
    bumpy_sphere(16, 24, high, low);
    BakeOptions o;
    o.size = 256;
    o.samples = 2;
    o.front = o.back = 0.1f;
    const BakeResult plain = bake_maps(high, low, o, "sphere");
    Scene cage = low;
    for (vec3& p : cage.meshes[0].positions) p *= 1.1f;
    o.cage = &cage;
    const BakeResult caged = bake_maps(high, low, o, "sphere");
    EXPECT_EQ(caged.misses, plain.misses);
    double sum_sq = 0.0;
    size_t n = 0;
    std::vector<double> angles;
    for (size_t i = 0; i < plain.distance.size(); ++i) {
        if (!(plain.coverage[i] == 1.0f && plain.hit[i] == 1.0f)) continue;
        const double d = caged.distance[i] - plain.distance[i];
        sum_sq += d * d;
        ++n;
        const vec3 a(plain.normal_tangent[3 * i], plain.normal_tangent[3 * i + 1],
                     plain.normal_tangent[3 * i + 2]);
        const vec3 b(caged.normal_tangent[3 * i], caged.normal_tangent[3 * i + 1],
                     caged.normal_tangent[3 * i + 2]);
        angles.push_back(glm::degrees(std::acos(std::clamp(double(glm::dot(a, b)), -1.0, 1.0))));
    }
    std::sort(angles.begin(), angles.end());
    const double rmse = std::sqrt(sum_sq / double(n)) / 0.04;
    std::cout << "cage against offset: height RMSE " << 100.0 * rmse << " % of D, normals median "
              << angles[angles.size() / 2] << " degrees\n";
    EXPECT_LT(rmse, 0.01);
    EXPECT_LT(angles[angles.size() / 2], 0.5);

    Scene other = empty_scene();
    other.meshes.push_back(make_uv_sphere(1.1f, 20));
    o.cage = &other;
    try {
        bake_maps(high, low, o, "sphere.glb");
        FAIL() << "a cage of another topology must be refused";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("a cage must have LOW's topology"), std::string::npos)
            << e.what();
    }
}

// The command line end to end: `relief export` writes HIGH (a displaced plane) and LOW as glTF,
// `relief bake` bakes them into maps and a scene, and `relief compare` measures the modes of
// that scene against HIGH itself ("mesh").
TEST(BakeCli, ExportBakeAndCompareAgainstTheMesh) {
    const fs::path dir = scratch("cli");
    {
        std::ofstream scene(dir / "plane.json");
        scene << R"({"version": 1, "render": {"width": 64, "height": 64},
          "cameras": [{"position": [0, 1.2, 1.2], "look_at": [0, 0, 0], "fov": 45}],
          "materials": {"m": {"bsdf": {"type": "diffuse", "reflectance": 0.7},
            "detail": [{"type": "displacement", "pattern": "bumps", "scale": 0.05,
                        "midlevel": 0, "tessellation": "uniform", "level": 128}]}},
          "objects": [{"shape": "plane", "size": 1, "material": "m"}]})";
    }
    const std::string relief = RELIEF_BINARY;
    const auto in = [&](const char* name) { return "'" + (dir / name).string() + "'"; };
    RunResult r = run_command(relief + " export " + in("plane.json") + " -o " + in("high.gltf") +
                              " --detail displacement");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    r = run_command(relief + " export " + in("plane.json") + " -o " + in("low.gltf") +
                    " --detail none");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    r = run_command(relief + " bake " + in("high.gltf") + " " + in("low.gltf") + " -o " +
                    in("baked") + " --size 128 --samples 2 --write-gltf --exr");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("0 misses"), std::string::npos) << r.output;
    for (const char* f :
         {"normal.png", "normal_object.png", "height.exr", "height.png", "mask.png", "bake.json",
          "scene.json", "low_baked.gltf", "low_baked.bin", "normal.exr", "normal_object.exr"})
        EXPECT_TRUE(fs::is_regular_file(dir / "baked" / f)) << f;
    const nlohmann::json info = nlohmann::json::parse(std::ifstream(dir / "baked" / "bake.json"));
    EXPECT_NEAR(info["height"]["scale"].get<double>(), 0.05, 0.005) << info.dump();
    const Scene baked = load_scene((dir / "baked" / "scene.json").string());
    ASSERT_EQ(baked.mesh_references.size(), 1u);
    EXPECT_EQ(baked.mesh_references[0].replaces.size(), baked.meshes.size());
    EXPECT_EQ(load_scene((dir / "baked" / "low_baked.gltf").string()).meshes.size(), 1u);

    r = run_command(relief + " compare " + in("baked/scene.json") + " -o " + in("cmp") +
                    " --size 48x48 --spp 2 --modes none,normal,displacement --elevations 45");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const nlohmann::json metrics =
        nlohmann::json::parse(std::ifstream(dir / "cmp" / "metrics.json"));
    EXPECT_EQ(metrics["reference"], "mesh");
    EXPECT_EQ(metrics["modes"], nlohmann::json({"none", "normal", "displacement"}));
    EXPECT_EQ(metrics["reference_meshes"].size(), 1u);

    // `relief diff --normal-map`: a map against itself is 0 degrees (to rounding) wherever the mask
    // keeps; against the object-space map of the same bake (a plane: y and z swap roles) not.
    const std::string normal = in("baked/normal.png"), mask = in("baked/mask.png");
    r = run_command(relief + " diff " + normal + " " + normal + " --normal-map --mask " + mask +
                    " --erode 2 --json");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const nlohmann::json same = nlohmann::json::parse(r.output);
    EXPECT_LT(same["max"].get<double>(), 1e-4);  // double rounding of acos near 1
    EXPECT_EQ(same["pixels"].get<int>(), 124 * 124);
    r = run_command(relief + " diff " + normal + " " + in("baked/normal_object.png") +
                    " --normal-map --fail-above 1");
    EXPECT_EQ(r.exit_code, 1) << r.output;

    // Bad input: exit 2 and the file named.
    r = run_command(relief + " bake " + in("missing.gltf") + " " + in("low.gltf") + " -o " +
                    in("x"));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("missing.gltf: file not found"), std::string::npos) << r.output;
    r = run_command(relief + " bake " + in("high.gltf") + " " + in("plane.json") + " -o " +
                    in("x"));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("must be a .gltf or .glb"), std::string::npos) << r.output;
    r = run_command(relief + " bake " + in("high.gltf") + " " + in("low.gltf") + " -o " + in("y") +
                    " --uv 1");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("has no uv set 1"), std::string::npos) << r.output;
    fs::remove_all(dir.parent_path());
}

// `relief bake --tile I/N` in separate processes, out of order, then `--merge-tiles N`: the
// maps are byte for byte those of one bake (each texel row is traced on its own; the dilation
// waits for every band). Missing bands and bands of another bake are refused.
TEST(BakeCli, BandsMergeToTheMapsOfOneBake) {
    const fs::path dir = scratch("tiles");
    {
        std::ofstream scene(dir / "plane.json");
        scene << R"({"version": 1,
          "materials": {"m": {"bsdf": {"type": "diffuse", "reflectance": 0.7},
            "detail": [{"type": "displacement", "pattern": "bumps", "scale": 0.05,
                        "midlevel": 0, "tessellation": "uniform", "level": 64}]}},
          "objects": [{"shape": "plane", "size": 1, "material": "m"}]})";
    }
    const std::string relief = RELIEF_BINARY;
    const auto in = [&](const std::string& name) { return " '" + (dir / name).string() + "'"; };
    ASSERT_EQ(run_command(relief + " export" + in("plane.json") + " -o" + in("high.gltf") +
                          " --detail displacement")
                  .exit_code,
              0);
    ASSERT_EQ(run_command(relief + " export" + in("plane.json") + " -o" + in("low.gltf") +
                          " --detail none")
                  .exit_code,
              0);
    const std::string bake =
        relief + " bake" + in("high.gltf") + in("low.gltf") + " --size 96 --samples 2 -q -o";
    RunResult r = run_command(bake + in("one"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    for (int i : {2, 0, 1}) {
        r = run_command(bake + in("tiled") + " --tile " + std::to_string(i) + "/3");
        ASSERT_EQ(r.exit_code, 0) << r.output;
        EXPECT_TRUE(
            fs::is_regular_file(dir / "tiled" / ("bake-part-" + std::to_string(i) + "-of-3.exr")));
    }
    EXPECT_FALSE(fs::exists(dir / "tiled" / "normal.png")) << "a band writes no maps";
    r = run_command(bake + in("tiled") + " --merge-tiles 3");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const auto slurp = [](const fs::path& p) {
        std::ifstream f(p, std::ios::binary);
        return std::string(std::istreambuf_iterator<char>(f), {});
    };
    for (const char* map : {"normal.png", "normal_object.png", "height.png", "mask.png"}) {
        const std::string a = slurp(dir / "one" / map), b = slurp(dir / "tiled" / map);
        EXPECT_FALSE(a.empty()) << map;
        EXPECT_TRUE(a == b) << map << " differs from the one-process bake";
    }
    const auto info = [&](const char* folder) {
        return nlohmann::json::parse(std::ifstream(dir / folder / "bake.json"));
    };
    EXPECT_EQ(info("one")["height"], info("tiled")["height"]);
    EXPECT_EQ(info("one")["rays"], info("tiled")["rays"]);
    EXPECT_EQ(info("one")["texels_covered"], info("tiled")["texels_covered"]);

    // A band missing; a band of another bake (another --samples); bad --tile values.
    fs::remove(dir / "tiled" / "bake-part-1-of-3.exr");
    r = run_command(bake + in("tiled") + " --merge-tiles 3");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("bake bands missing: 1/3"), std::string::npos) << r.output;
    r = run_command(relief + " bake" + in("high.gltf") + in("low.gltf") +
                    " --size 96 --samples 1 -q -o" + in("tiled") + " --tile 1/3");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    r = run_command(bake + in("tiled") + " --merge-tiles 3");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("bake-part-1-of-3.exr: a band of another bake"), std::string::npos)
        << r.output;
    for (const char* bad :
         {"--tile 3/3", "--tile 1", "--tile 0/200", "--tile 0/2 --merge-tiles 2"}) {
        r = run_command(bake + in("bad") + " " + bad);
        EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.output;
        EXPECT_NE(r.output.find("--tile"), std::string::npos) << r.output;
    }
    fs::remove_all(dir.parent_path());
}

}  // namespace
}  // namespace relief::test
