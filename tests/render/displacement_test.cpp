// tests/render/displacement_test.cpp: true displacement (renderer/scene/displace.cpp and the
// `displacement` plugin) against exact answers.
//
//  - Identity: scale 0 keeps the base geometry, and the image is bit-identical to no detail.
//  - The micro-geometry: a uniform level L on the 2-triangle plane gives exactly 3 L^2
//    micro-triangles, every vertex at (h(uv) - m) D above the plane.
//  - Methods: `tessellate` and `embree_grid` build the same micro-triangles, so their position
//    layers agree to float precision and their images within noise.
//  - Watertight: closed displaced spheres and cubes (uv seams on every cube edge, hard normals,
//    the sphere's poles and seam), uniform and adaptive (levels that differ between neighbours),
//    both methods: rays from the inside never escape.
//  - Convergence: the error against a much finer level falls as the level rises.
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <random>

#include "renderer/film/film.h"
#include "renderer/scene/detail_mode.h"
#include "renderer/scene/displace.h"
#include "renderer/shading/height_pattern.h"
#include "tests/render/render_fixture.h"

namespace relief::test {
namespace {

namespace fs = std::filesystem;

Scene displaced_plane_scene(const nlohmann::json& params, int size = 64) {
    Scene scene = empty_scene();
    const int material = add_material(scene, "diffuse", {{"reflectance", 0.7}});
    if (!params.is_null()) add_detail(scene, material, "displacement", params);
    Mesh plane = make_plane(2.0f, 1);
    plane.material = material;
    scene.meshes.push_back(plane);
    add_sun_and_sky(scene, vec3(-0.5f, -0.4f, -0.6f), 3.0f, 0.3f);
    scene.cameras.push_back(look_at(vec3(0.4f, 1.2f, 1.6f), vec3(0.0f), 40.0f));
    scene.settings.width = size;
    scene.settings.height = size * 3 / 4;
    scene.settings.spp = 4;
    scene.settings.max_depth = 3;
    scene.settings.filter = FilterKind::Box;
    return scene;
}

DisplacementStats displace(Scene& scene) {
    return displace_scene(scene, scene.cameras.front(), scene.settings.width,
                          scene.settings.height);
}

nlohmann::json bricks(const std::string& method, int level, double scale = 0.05) {
    return {{"method", method}, {"pattern", "bricks"},       {"pattern_repeat", {8, 24, 0}},
            {"scale", scale},   {"tessellation", "uniform"}, {"level", level}};
}

TEST(Displacement, ScaleZeroKeepsTheBaseGeometryBitIdentically) {
    Scene plain = displaced_plane_scene(nullptr);
    const Film a = render_scene(plain);
    for (const char* method : {"tessellate", "embree_grid"}) {
        Scene scene = displaced_plane_scene(bricks(method, 16, 0.0));
        const DisplacementStats stats = displace(scene);
        EXPECT_EQ(stats.meshes, 0u);
        ASSERT_EQ(scene.meshes[0].triangle_count(), 2u);
        EXPECT_TRUE(scene.materials[0].detail.empty());
        const Film b = render_scene(scene);
        size_t differ = 0;
        for (size_t i = 0; i < a.pixels().size(); ++i)
            differ += std::memcmp(&a.pixels()[i], &b.pixels()[i], sizeof(float)) != 0;
        EXPECT_EQ(differ, 0u) << method;
    }
}

TEST(Displacement, UniformLevelBuildsTheExpectedMicroGeometry) {
    for (int level : {2, 8, 30}) {
        Scene scene = displaced_plane_scene(bricks("tessellate", level));
        const DisplacementStats stats = displace(scene);
        EXPECT_EQ(stats.micro_triangles, size_t(3 * level * level)) << level;
        EXPECT_EQ(stats.min_level, level);
        EXPECT_EQ(stats.max_level, level);
        const Mesh& mesh = scene.meshes[0];
        EXPECT_TRUE(mesh.grids.empty());
        BrickPattern pattern;
        pattern.columns = 8;
        pattern.rows = 24;
        float worst = 0.0f;
        for (size_t v = 0; v < mesh.positions.size(); ++v) {
            const vec3 p = mesh.positions[v];
            const vec2 uv(p.x / 2.0f + 0.5f, p.z / 2.0f + 0.5f);
            worst = std::max(worst, std::abs(p.y - (pattern.eval(uv).h - 0.5f) * 0.05f));
        }
        EXPECT_LT(worst, 2e-6f) << level;  // float rounding of h and of the position sum
    }
}

TEST(Displacement, TessellateAndGridAgree) {
    Scene tri = displaced_plane_scene(bricks("tessellate", 64), 96);
    Scene grid = displaced_plane_scene(bricks("embree_grid", 64), 96);
    displace(tri);
    displace(grid);
    ASSERT_FALSE(grid.meshes[0].grids.empty());
    // The same vertices (the grid mesh ends with one padding copy of its last vertex).
    ASSERT_TRUE(grid.meshes[0].padded);
    ASSERT_EQ(grid.meshes[0].positions.size(), tri.meshes[0].positions.size() + 1);
    EXPECT_TRUE(std::equal(tri.meshes[0].positions.begin(), tri.meshes[0].positions.end(),
                           grid.meshes[0].positions.begin()));
    for (IntegratorKind kind : {IntegratorKind::Aov, IntegratorKind::Path}) {
        tri.settings.integrator = grid.settings.integrator = kind;
        const Film a = render_scene(tri), b = render_scene(grid);
        int n = 0;
        double diff = 0.0, sum = 0.0, worst_pos = 0.0;
        for (int y = 0; y < a.height(); ++y)
            for (int x = 0; x < a.width(); ++x) {
                if (a.at(x, y, film_channel("A")) != 1.0f) continue;
                if (kind == IntegratorKind::Aov) {
                    for (const char* c : {"position.X", "position.Y", "position.Z"})
                        worst_pos =
                            std::max(worst_pos, double(std::abs(a.at(x, y, film_channel(c)) -
                                                                b.at(x, y, film_channel(c)))));
                } else {
                    diff += std::abs(a.at(x, y, film_channel("R")) - b.at(x, y, film_channel("R")));
                    sum += a.at(x, y, film_channel("R"));
                }
                ++n;
            }
        ASSERT_GT(n, 1000);
        // The same triangles: positions agree to float precision (Embree's two intersectors
        // round differently; 1e-4 m is 0.2% of D); the beauty within 2% (the only difference
        // is which of two nearly coincident hits a sample takes at silhouettes).
        if (kind == IntegratorKind::Aov) {
            EXPECT_LT(worst_pos, 1e-4);
        } else {
            EXPECT_LT(diff / sum, 0.02);
        }
    }
}

/// Mean distance (in D) between the visible points of two displaced planes (position layer).
double visible_point_distance(const nlohmann::json& a_params, const nlohmann::json& b_params) {
    Scene a = displaced_plane_scene(a_params, 96), b = displaced_plane_scene(b_params, 96);
    for (Scene* s : {&a, &b}) {
        s->settings.integrator = IntegratorKind::Aov;
        s->settings.spp = 1;
        displace(*s);
    }
    const Film fa = render_scene(a), fb = render_scene(b);
    int n = 0;
    double pos = 0.0;
    for (int y = 0; y < fa.height(); ++y)
        for (int x = 0; x < fa.width(); ++x) {
            if (fa.at(x, y, film_channel("A")) != 1.0f || fb.at(x, y, film_channel("A")) != 1.0f)
                continue;
            vec3 d(0.0f);
            for (int k = 0; k < 3; ++k) {
                const std::string c = std::string("position.") + "XYZ"[k];
                d[k] = fa.at(x, y, film_channel(c)) - fb.at(x, y, film_channel(c));
            }
            pos += glm::length(d) / 0.05;
            ++n;
        }
    return n > 0 ? pos / n : 1e30;
}

// Embree's subdivision surface with the same edge levels: Embree places its micro-vertices
// itself, so it agrees with Relief's tessellation as two tessellations of one height field do:
// ever closer as the level rises.
// Packet queries on displaced geometry (a robust scene): hits on Embree grids are turned into
// triangles the same way for packets as for single rays, so the image is the same
// (expect_packets_match; on the grid 20 of 17664 values differ by 2e-7, Embree's rounding),
// 20 spp = a full and a partial packet per pixel. Displaced subdivision surfaces are traced one
// ray at a time (Accel::packet_width): Embree's packet hits on them differed from its
// single-ray hits in 21 % of the values, by up to 3e-4.
TEST(Displacement, PacketQueriesTraceTheSameImage) {
    for (const char* method : {"tessellate", "embree_grid", "embree_subdiv"}) {
        SCOPED_TRACE(method);
        Scene scene = displaced_plane_scene(bricks(method, 32), 32);
        displace(scene);
        scene.settings.spp = 20;
        expect_packets_match(scene);
        if (std::string(method) == "embree_subdiv") {
            EXPECT_EQ(Accel(scene).packet_width(), 1);
        }
    }
}

TEST(Displacement, EmbreeSubdivisionConvergesToTheSameSurface) {
    Scene probe = displaced_plane_scene(bricks("embree_subdiv", 16));
    const DisplacementStats stats = displace(probe);
    EXPECT_EQ(stats.method, "embree_subdiv");
    ASSERT_TRUE(probe.meshes[0].subdiv);
    double previous = 1e30;
    for (int level : {32, 128, 512}) {
        const double d =
            visible_point_distance(bricks("tessellate", level), bricks("embree_subdiv", level));
        std::cout << "level " << level << ": tessellate vs embree_subdiv " << d << " D\n";
        EXPECT_LT(d, previous) << level;
        previous = d;
    }
}

/// Rays from `centre` in `count` random directions that escape the scene.
int leaks(const Scene& scene, const vec3& centre, int count) {
    Accel accel(scene);
    std::mt19937 rng(17);
    std::normal_distribution<float> g;
    int escaped = 0;
    for (int i = 0; i < count; ++i) {
        Ray ray;
        ray.origin = centre;
        ray.dir = glm::normalize(vec3(g(rng), g(rng), g(rng)));
        Hit hit;
        escaped += !accel.intersect(ray, hit);
    }
    return escaped;
}

// Closed meshes, displaced by 8% of their size with relief that does not match across seams
// (bricks and cobbles on the cube's six separate uv squares, bumps across the sphere's pole
// triangles): 200 000 rays from the centre, zero escape. Adaptive levels from a camera close to
// one side make neighbouring edges differ (2 on the far side, hundreds near the camera).
// The cube at resolution 3 has face corners at -0.5 + 1/3 on one face and 0.5 - 2/3 on the
// next, which differ in the last bit: only a weld with a tolerance joins its creases. The
// cobbles push them outwards, where an unwelded crease opens (52 rays escaped before the weld
// had a tolerance; the bricks' mortar pulls the creases inwards, where the two faces overlap
// and hide it). Embree's subdivision surfaces on the spheres too: their callback sees one side
// of a seam at a time, and SubdivDisplacement::height_at gives base edges and corners one
// shared height (without it 22 rays leave the first sphere, near its poles). Not on the cubes:
// there 18 to 26 rays leave Embree's subdivision surface at levels 6 to 48 (80 with cobbles),
// within 1 % of a crease, with and without the seam welding alike, and none with a constant
// relief (which moves the creases as well) or without relief. It is Embree's tessellation of
// relief varying across its creases, not a seam: `tessellate` and `embree_grid` leak nothing.
TEST(Displacement, ClosedMeshesStayWatertight) {
    struct Case {
        const char* name;
        Mesh mesh;
        nlohmann::json pattern;
    };
    std::vector<Case> cases;
    cases.push_back({"cube",  // not embree_subdiv: see above
                     make_cube(1.0f, 3),
                     {{"pattern", "bricks"}, {"pattern_repeat", {3, 9, 0}}, {"scale", 0.08}}});
    cases.push_back({"cube with cobbles",  // relief up to +4 % on the creases
                     make_cube(1.0f, 3),
                     {{"pattern", "cobbles"}, {"scale", 0.08}}});
    // The pole vertex has one uv per pole triangle: bumps across the pole triangles differ on
    // their shared edges.
    cases.push_back({"sphere",
                     make_uv_sphere(0.5f, 24),
                     {{"pattern", "bumps"}, {"pattern_repeat", {7, 5, 0}}, {"scale", 0.08}}});
    // One row of bumps clear of the pole triangles (v < 1/24, where bumps are 0), periodic
    // across the u seam.
    cases.push_back({"seamless sphere",
                     make_uv_sphere(0.5f, 48),
                     {{"pattern", "bumps"}, {"pattern_repeat", {7, 1, 0}}, {"scale", 0.08}}});
    for (const Case& c : cases) {
        for (const char* method : {"tessellate", "embree_grid", "embree_subdiv"}) {
            if (std::string(method) == "embree_subdiv" && std::string(c.name).rfind("cube", 0) == 0)
                continue;
            for (const char* tessellation : {"uniform", "adaptive"}) {
                Scene scene = empty_scene();
                const int material = add_material(scene, "diffuse", {});
                nlohmann::json params = c.pattern;
                params["method"] = method;
                params["tessellation"] = tessellation;
                params["level"] = 12;
                params["edge_length"] = 2.0;
                add_detail(scene, material, "displacement", params);
                Mesh mesh = c.mesh;
                mesh.material = material;
                scene.meshes.push_back(mesh);
                scene.cameras.push_back(look_at(vec3(0.2f, 0.3f, 1.1f), vec3(0.0f), 60.0f));
                scene.settings.width = 320;
                scene.settings.height = 240;
                const DisplacementStats stats = displace(scene);
                ASSERT_EQ(stats.meshes, 1u);
                if (std::string(tessellation) == "adaptive") {
                    EXPECT_GT(stats.max_level, stats.min_level);
                }
                EXPECT_EQ(leaks(scene, vec3(0.01f, -0.02f, 0.015f), 200000), 0)
                    << c.name << " " << method << " " << tessellation << ": levels "
                    << stats.min_level << "-" << stats.max_level;
            }
        }
    }
}

// Convergence on the brick plane: the mean distance between the visible points of level L and of
// level 512 (position layer, one sample at each pixel centre) falls every time L doubles from 8
// to 128, and by at least 4 times over the range (measured 0.78, 0.49, 0.36, 0.20, 0.074 D: about
// first order, because pixels that straddle a brick's edge see another face until the 1.25 cm
// bevels are resolved, at level ~160 on this 2 m plane).
TEST(Displacement, ConvergesAsTheLevelRises) {
    const auto positions = [](int level) {
        Scene scene = displaced_plane_scene(bricks("embree_grid", level), 80);
        scene.settings.integrator = IntegratorKind::Aov;
        scene.settings.spp = 1;
        displace(scene);
        return render_scene(scene);
    };
    const Film reference = positions(512);
    double previous = 1e30, first = 0.0;
    for (int level : {8, 16, 32, 64, 128}) {
        const Film f = positions(level);
        double sum = 0.0;
        int n = 0;
        for (int y = 0; y < f.height(); ++y)
            for (int x = 0; x < f.width(); ++x) {
                if (f.at(x, y, film_channel("A")) != 1.0f ||
                    reference.at(x, y, film_channel("A")) != 1.0f)
                    continue;
                vec3 d(0.0f);
                for (int k = 0; k < 3; ++k) {
                    const std::string c = std::string("position.") + "XYZ"[k];
                    d[k] = f.at(x, y, film_channel(c)) - reference.at(x, y, film_channel(c));
                }
                sum += glm::length(d) / 0.05;
                ++n;
            }
        const double error = sum / n;
        std::cout << "level " << level << ": mean visible-point error " << error << " D\n";
        EXPECT_LT(error, previous) << level;
        if (level == 8) first = error;
        previous = error;
    }
    EXPECT_LT(previous, first / 4.0);
}

/// A res x res float height image of sines, in a fresh temporary folder.
std::string write_height_image(int res) {
    std::vector<float> h(size_t(res) * res);
    for (int y = 0; y < res; ++y)
        for (int x = 0; x < res; ++x)
            h[size_t(y) * res + x] =
                0.5f + 0.4f * std::sin(0.37f * float(x)) * std::cos(0.23f * float(y));
    const fs::path dir =
        fs::temp_directory_path() / ("relief-displacement-" + std::to_string(getpid()));
    fs::create_directories(dir);
    const std::string path = (dir / ("height" + std::to_string(res) + ".exr")).string();
    write_float_image(path, res, res, {"Y"}, h.data());
    return path;
}

// The convergence rule (docs/displacement.md) for image heights: at least one micro-triangle per
// height texel over the visible area. On this 64 x 48 image of the 2 m plane a 256^2 height has
// several texels per pixel, so the 1 px default dices coarser than the texels and must say so; the
// comparison reference's texel density 1 dices every texel and is converged. A 4^2 height is
// magnified: 1 px micro-edges are far under a texel, and the texel cap keeps it converged.
TEST(Displacement, ConvergenceCountsHeightTexels) {
    const nlohmann::json fine = {{"height", {{"texture", write_height_image(256)}}},
                                 {"scale", 0.05}};
    Scene scene = displaced_plane_scene(fine);
    const DisplacementStats coarse = displace(scene);
    EXPECT_GT(coarse.unconverged_edges, 0u);
    EXPECT_GT(coarse.max_micro_edge_texels, 1.5f);
    EXPECT_LE(coarse.max_micro_edge_pixels, 1.0f);
    EXPECT_NE(coarse.summary().find("NOT converged"), std::string::npos) << coarse.summary();

    Scene reference = displaced_plane_scene(fine);
    const DisplacementStats resolved =
        displace_scene(reference, reference.cameras.front(), reference.settings.width,
                       reference.settings.height, 1.0f);
    EXPECT_EQ(resolved.unconverged_edges, 0u) << resolved.summary();
    EXPECT_LE(resolved.max_micro_edge_texels, 1.0f);
    EXPECT_GE(resolved.max_level, 256);  // the plane's sides span the whole image: 256 texels
    EXPECT_GT(resolved.micro_triangles, 3 * coarse.micro_triangles);

    const nlohmann::json magnified = {{"height", {{"texture", write_height_image(4)}}},
                                      {"scale", 0.05}};
    Scene big = displaced_plane_scene(magnified);
    const DisplacementStats m = displace(big);
    EXPECT_EQ(m.unconverged_edges, 0u) << m.summary();
    EXPECT_LE(m.max_micro_edge_texels, 1.0f);
}

TEST(Displacement, ConvertsFromAndToTheOtherHeightModes) {
    for (const char* mode : {"normal", "bump", "parallax", "pom"}) {
        Scene scene = displaced_plane_scene(bricks("tessellate", 8));
        apply_detail_mode(scene, mode);
        ASSERT_EQ(scene.materials[0].detail.size(), 1u);
        EXPECT_STREQ(scene.materials[0].detail[0]->mode(), mode);
    }
    Scene scene = empty_scene();
    const int material = add_material(scene, "diffuse", {});
    add_detail(scene, material, "parallax", {{"pattern", "sine"}});
    apply_detail_mode(scene, "displacement");
    ASSERT_EQ(scene.materials[0].detail.size(), 1u);
    EXPECT_NE(scene.materials[0].detail[0]->displacement(), nullptr);
}

TEST(Displacement, MeshWithoutUvsIsAClearError) {
    Scene scene = displaced_plane_scene(bricks("tessellate", 8));
    scene.meshes[0].uvs.clear();
    try {
        displace(scene);
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("texture coordinates"), std::string::npos) << e.what();
    }
}

// More than 200 M micro-triangles on one mesh are refused before anything is built, by every
// method: `embree_subdiv` once skipped the bound (a uniform level 16384 plane, 805 M
// micro-triangles, spent 52 s in Embree's build; a cube more than a minute).
TEST(Displacement, TooManyMicroTrianglesAreRefusedByEveryMethod) {
    for (const char* method : {"tessellate", "embree_grid", "embree_subdiv"}) {
        Scene scene = displaced_plane_scene(bricks(method, 16384));
        try {
            displace(scene);
            FAIL() << method << ": no error";
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find("805306368 micro-triangles (more than 200000000)"),
                      std::string::npos)
                << method << ": " << e.what();
        }
    }
}

}  // namespace
}  // namespace relief::test
