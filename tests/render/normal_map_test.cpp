// tests/render/normal_map_test.cpp: the normal_map plugin against exact answers.
//
//  - Identity: a constant (0.5, 0.5, 1) map, as a constant and as a float image, renders
//    bit-identically to no map (every channel of every layer), through mirrored, sheared and
//    double-sided geometry.
//  - Analytic: on a plane whose map encodes the exact normals of a known height field, the
//    `normal` layer equals the displaced surface's true normal, computed here from the height
//    gradient alone (no tangent-space code of Relief involved), within 0.5 degree on interior
//    pixels: tangent and object space, rotated and mirrored UVs, under a negative-scale node,
//    and the DirectX convention with `y: dx`.
#include <OpenImageIO/imageio.h>

#include <cstring>
#include <filesystem>
#include <glm/gtc/matrix_transform.hpp>
#include <iostream>

#include "renderer/shading/tangent_frame.h"
#include "renderer/shading/texture.h"
#include "tests/render/render_fixture.h"

namespace relief::test {
namespace {

namespace fs = std::filesystem;

fs::path scratch_dir() {
    const fs::path dir = fs::temp_directory_path() / ("relief-nm-test-" + std::to_string(getpid()));
    fs::create_directories(dir);
    return dir;
}

/// Writes an RGB image (rows from the top) in the format of the file name's extension, with
/// pixels stored as `type` (FLOAT for EXR, UINT8 or UINT16 for PNG).
std::string write_rgb_exr(const std::string& name, int w, int h, const std::vector<float>& rgb,
                          OIIO::TypeDesc type = OIIO::TypeDesc::FLOAT) {
    const std::string path = (scratch_dir() / name).string();
    auto out = OIIO::ImageOutput::create(path);
    EXPECT_TRUE(out && out->open(path, OIIO::ImageSpec(w, h, 3, type)));
    EXPECT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, rgb.data()));
    out->close();
    return path;
}

/// Sun, sky, a mirrored plane, a sheared sphere and a double-sided cube seen from behind.
Scene identity_scene(bool with_map, const nlohmann::json& map) {
    Scene scene = empty_scene();
    const int m_plain = add_material(scene, "gltf_pbr", {{"roughness", 0.4}, {"metallic", 0.0}});
    const int m_two = add_material(scene, "diffuse", {{"reflectance", {0.6, 0.5, 0.4}}}, true);
    if (with_map) {
        add_detail(scene, m_plain, "normal_map", map);
        add_detail(scene, m_two, "normal_map", map);
    }
    Mesh plane = make_plane(4.0f, 3);
    transform_mesh(plane, glm::scale(mat4(1.0f), vec3(-1.0f, 1.0f, 1.0f)));
    plane.material = m_plain;
    Mesh sphere = make_uv_sphere(0.6f, 24);
    transform_mesh(sphere, glm::translate(mat4(1.0f), vec3(-0.6f, 0.7f, 0.0f)) *
                               glm::scale(mat4(1.0f), vec3(1.0f, 0.6f, 1.4f)) *
                               glm::rotate(mat4(1.0f), 0.5f, vec3(1, 0, 1)));
    sphere.material = m_plain;
    Mesh cube = make_cube(0.7f, 2);
    // Inside-out: the camera sees the back faces of a double-sided material.
    transform_mesh(cube, glm::translate(mat4(1.0f), vec3(0.8f, 0.5f, 0.0f)) *
                             glm::scale(mat4(1.0f), vec3(-1.0f, -1.0f, -1.0f)));
    cube.material = m_two;
    scene.meshes = {plane, sphere, cube};
    add_sun_and_sky(scene, vec3(-0.3f, -1.0f, -0.5f), 2.0f, 0.5f);
    scene.cameras.push_back(look_at(vec3(0.5f, 2.0f, 3.0f), vec3(0.0f, 0.4f, 0.0f), 45.0f));
    scene.settings.width = 48;
    scene.settings.height = 36;
    scene.settings.spp = 4;
    scene.settings.max_depth = 3;
    return scene;
}

void expect_identical(const Film& a, const Film& b, const std::string& what) {
    ASSERT_EQ(a.pixels().size(), b.pixels().size());
    size_t differ = 0;
    for (size_t i = 0; i < a.pixels().size(); ++i)
        differ += std::memcmp(&a.pixels()[i], &b.pixels()[i], sizeof(float)) != 0;
    EXPECT_EQ(differ, 0u) << what << ": " << differ << " of " << a.pixels().size()
                          << " channel values differ";
}

TEST(NormalMap, ConstantFlatMapIsBitIdenticalToNoMap) {
    const Film plain = render_scene(identity_scene(false, {}));
    expect_identical(plain, render_scene(identity_scene(true, nlohmann::json::object())),
                     "constant [0.5, 0.5, 1]");
    std::vector<float> flat(16 * 16 * 3);
    for (size_t i = 0; i < flat.size(); i += 3) flat[i] = 0.5f, flat[i + 1] = 0.5f, flat[i + 2] = 1;
    const std::string file = write_rgb_exr("flat.exr", 16, 16, flat);
    expect_identical(plain, render_scene(identity_scene(true, {{"texture", {{"texture", file}}}})),
                     "flat float image");
    // Strength 0 also changes nothing.
    expect_identical(
        plain,
        render_scene(identity_scene(
            true, {{"texture", {{"texture", file}}}, {"strength", 0.0}, {"scale", 3.0}})),
        "strength 0");
}

// ---------------------------------------------------------------------------------------------
// Analytic normals.

/// The height field of the map, in texture coordinates (u', v'), and its gradient.
float height(vec2 t, vec2& grad) {
    const float k = 2.0f * kPi * 2.0f;  // two periods across the texture
    grad =
        vec2(k * std::cos(k * t.x) * std::sin(k * t.y), k * std::sin(k * t.x) * std::cos(k * t.y));
    return std::sin(k * t.x) * std::sin(k * t.y);
}

struct AnalyticCase {
    std::string name;
    glm::mat2 uv_linear{1.0f};  ///< texture uv = uv_linear * (plane uv - 0.5) + 0.5
    bool object_space = false;
    bool dx = false;  ///< store the map in DirectX convention and say y: dx
    mat4 node{1.0f};  ///< transform of the plane
    std::string extension = ".exr";
    OIIO::TypeDesc type = OIIO::TypeDesc::FLOAT;
    double threshold = 0.5;  ///< degrees
};

/// Renders the normal layer of a 2 x 2 plane (object space XZ, facing +Y) carrying a map of
/// the relief z = depth * h(u', v'), and compares it with the relief's true normal.
void check_analytic(const AnalyticCase& c) {
    SCOPED_TRACE(c.name);
    const float size = 2.0f, depth = 0.05f;
    Scene scene = empty_scene();
    const int material = add_material(scene, "diffuse", {});
    Mesh plane = make_plane(size, 1);
    // Plane uv (u along +X, v along +Z) -> texture uv. Object-space derivatives of the texture
    // coordinates: P = (size (u - 0.5), 0, size (v - 0.5)), t = L (uv - 0.5) + 0.5.
    for (vec2& uv : plane.uvs[0]) uv = c.uv_linear * (uv - vec2(0.5f)) + vec2(0.5f);
    const glm::mat2 inv = glm::inverse(c.uv_linear);
    // dP/du' and dP/dv' (object space): columns of d(x, z)/d(t) = size * inverse(L).
    const vec3 dpdu = size * vec3(inv[0][0], 0.0f, inv[0][1]);
    const vec3 dpdv = size * vec3(inv[1][0], 0.0f, inv[1][1]);
    const vec3 n_obj(0.0f, 1.0f, 0.0f);
    const vec3 t_obj = glm::normalize(dpdu);
    const float w = glm::dot(glm::cross(n_obj, t_obj), -dpdv) > 0.0f ? 1.0f : -1.0f;
    for (vec4& t : plane.tangents) t = vec4(t_obj, w);
    // World-space gradients of u' and v' in the plane (the dual basis of dpdu, dpdv).
    const float a = glm::dot(dpdu, dpdu), b = glm::dot(dpdu, dpdv), d = glm::dot(dpdv, dpdv);
    const float det = a * d - b * b;
    const vec3 grad_u = (d * dpdu - b * dpdv) / det, grad_v = (a * dpdv - b * dpdu) / det;
    // The true object-space normal of the relief at texture coordinate t.
    const auto true_normal = [&](vec2 t) {
        vec2 g;
        height(t, g);
        return glm::normalize(n_obj - depth * (g.x * grad_u + g.y * grad_v));
    };
    // The map, in glTF's tangent-space convention: x along +u', y along -v' (up), z out.
    const int res = 256;
    std::vector<float> rgb(size_t(res) * res * 3);
    for (int y = 0; y < res; ++y)
        for (int x = 0; x < res; ++x) {
            const vec2 t((float(x) + 0.5f) / res, (float(y) + 0.5f) / res);
            const vec3 n = true_normal(t);
            vec3 e = c.object_space ? n
                                    : vec3(glm::dot(n, glm::normalize(dpdu)),
                                           glm::dot(n, glm::normalize(-dpdv)), n.y);
            if (c.dx) e.y = -e.y;
            for (int k = 0; k < 3; ++k) rgb[(size_t(y) * res + x) * 3 + k] = 0.5f * e[k] + 0.5f;
        }
    const std::string file = write_rgb_exr(c.name + c.extension, res, res, rgb, c.type);
    add_detail(scene, material, "normal_map",
               {{"texture", {{"texture", file}}},
                {"space", c.object_space ? "object" : "tangent"},
                {"y", c.dx ? "dx" : "gl"}});
    transform_mesh(plane, c.node);
    plane.material = material;
    const mat3 normal_to_world = plane.normal_to_world;
    scene.meshes.push_back(plane);
    const vec3 centre = vec3(c.node * vec4(0, 0, 0, 1));
    const vec3 up = glm::normalize(normal_to_world * n_obj);
    scene.cameras.push_back(look_at(centre + 2.5f * up + vec3(0.01f, 0, 0.02f), centre, 40.0f,
                                    std::abs(up.z) > 0.9f ? vec3(0, 1, 0) : vec3(0, 0, 1)));
    scene.settings.width = scene.settings.height = 64;
    scene.settings.spp = 1;
    scene.settings.integrator = IntegratorKind::Aov;
    scene.settings.filter = FilterKind::Box;
    const Film film = render_scene(scene);

    double worst = 0.0, sum = 0.0;
    int count = 0;
    for (int y = 0; y < film.height(); ++y)
        for (int x = 0; x < film.width(); ++x) {
            if (film.at(x, y, film_channel("A")) != 1.0f) continue;
            const vec2 t(film.at(x, y, film_channel("uv.U")), film.at(x, y, film_channel("uv.V")));
            // Interior texels only: away from the texture's border (wrap filtering).
            if (std::min({t.x, t.y, 1.0f - t.x, 1.0f - t.y}) < 0.03f) continue;
            const vec3 got(film.at(x, y, film_channel("normal.X")),
                           film.at(x, y, film_channel("normal.Y")),
                           film.at(x, y, film_channel("normal.Z")));
            const vec3 want = glm::normalize(normal_to_world * true_normal(t));
            const double angle = glm::degrees(
                std::acos(std::clamp(double(glm::dot(glm::normalize(got), want)), -1.0, 1.0)));
            worst = std::max(worst, angle);
            sum += angle;
            ++count;
        }
    ASSERT_GT(count, 1000);
    std::cout << c.name << ": worst " << worst << ", mean " << sum / count << " degrees\n";
    EXPECT_LT(worst, c.threshold) << "mean " << sum / count << " degrees over " << count
                                  << " pixels";
}

TEST(NormalMap, TangentSpaceMapGivesTheReliefsTrueNormals) { check_analytic({"tangent"}); }

TEST(NormalMap, ObjectSpaceMapGivesTheReliefsTrueNormals) {
    AnalyticCase c{"object"};
    c.object_space = true;
    check_analytic(c);
}

TEST(NormalMap, RotatedUvs) {
    AnalyticCase c{"rotated"};
    const float a = glm::radians(35.0f);
    c.uv_linear = glm::mat2(std::cos(a), std::sin(a), -std::sin(a), std::cos(a));
    check_analytic(c);
}

TEST(NormalMap, MirroredUvs) {
    AnalyticCase c{"mirrored"};
    c.uv_linear = glm::mat2(-1.0f, 0.0f, 0.0f, 1.0f);  // u' = 1 - u: tangent w = -1
    check_analytic(c);
}

TEST(NormalMap, UnderANegativeScaleNode) {
    for (bool object_space : {false, true}) {
        AnalyticCase c{object_space ? "negative_scale_object" : "negative_scale"};
        c.object_space = object_space;
        c.node = glm::rotate(mat4(1.0f), 0.6f, vec3(1, 0, 0)) *
                 glm::scale(mat4(1.0f), vec3(-1.5f, 1.0f, 0.7f));
        check_analytic(c);
    }
}

TEST(NormalMap, SixteenAndEightBitPngMaps) {
    AnalyticCase c16{"png16"};
    c16.extension = ".png";
    c16.type = OIIO::TypeDesc::UINT16;
    check_analytic(c16);
    // 8 bits quantise each component to 1/255 (up to 0.22 degree per component on its own);
    // measured 0.56 worst, 0.19 mean, against 0.17 / 0.09 for float and 16-bit maps.
    AnalyticCase c8{"png8"};
    c8.extension = ".png";
    c8.type = OIIO::TypeDesc::UINT8;
    c8.threshold = 0.8;
    check_analytic(c8);
}

TEST(NormalMap, DirectXConventionWithYDx) {
    AnalyticCase c{"dx"};
    c.dx = true;
    check_analytic(c);
}

/// Largest angle between the normals of 4-neighbour pixels on a low-poly sphere (16 segments)
/// whose constant tangent-space map tilts every normal by 30 degrees, away from the silhouette.
/// With interpolated vertex tangents the mapped normal is continuous across triangle edges;
/// per-face tangents make it jump at every edge.
double largest_normal_step(const std::string& frame) {
    Scene scene = empty_scene();
    const int material = add_material(scene, "diffuse", {});
    const float tilt = glm::radians(30.0f);
    const vec3 c(std::sin(tilt) * 0.8f, std::sin(tilt) * 0.6f, std::cos(tilt));
    add_detail(
        scene, material, "normal_map",
        {{"texture", {0.5 * c.x + 0.5, 0.5 * c.y + 0.5, 0.5 * c.z + 0.5}}, {"frame", frame}});
    Mesh sphere = make_uv_sphere(1.0f, 16);
    sphere.material = material;
    scene.meshes.push_back(sphere);
    const vec3 eye(0.3f, 0.5f, 4.0f);
    scene.cameras.push_back(look_at(eye, vec3(0.0f), 35.0f));
    scene.settings.width = scene.settings.height = 160;
    scene.settings.spp = 1;
    scene.settings.integrator = IntegratorKind::Aov;
    scene.settings.filter = FilterKind::Box;
    const Film film = render_scene(scene);
    const auto normal = [&](int x, int y) {
        return vec3(film.at(x, y, film_channel("normal.X")),
                    film.at(x, y, film_channel("normal.Y")),
                    film.at(x, y, film_channel("normal.Z")));
    };
    const auto inside = [&](int x, int y) {
        if (film.at(x, y, film_channel("A")) != 1.0f) return false;
        const vec3 p(film.at(x, y, film_channel("position.X")),
                     film.at(x, y, film_channel("position.Y")),
                     film.at(x, y, film_channel("position.Z")));
        return glm::dot(glm::normalize(p), glm::normalize(eye - p)) > 0.75f;  // off the rim
    };
    double worst = 0.0;
    for (int y = 0; y + 1 < film.height(); ++y)
        for (int x = 0; x + 1 < film.width(); ++x) {
            if (!inside(x, y)) continue;
            for (const glm::ivec2 q : {glm::ivec2(x + 1, y), glm::ivec2(x, y + 1)}) {
                if (!inside(q.x, q.y)) continue;
                const double cos_step = glm::dot(normal(x, y), normal(q.x, q.y));
                worst = std::max(worst, glm::degrees(std::acos(std::clamp(cos_step, -1.0, 1.0))));
            }
        }
    return worst;
}

TEST(NormalMap, VertexTangentsAreContinuousAndPerFaceTangentsAreNot) {
    const double vertex = largest_normal_step("vertex");
    const double face = largest_normal_step("face");
    std::cout << "largest normal step between neighbour pixels: vertex frame " << vertex
              << " degrees, per-face frame " << face << " degrees\n";
    // A pixel step on this sphere turns the normal by about 1.3 degrees; a face frame jumps by
    // the angle between neighbouring faces' dP/du (22.5 degrees apart) times the tilt's share.
    EXPECT_LT(vertex, 3.0) << "vertex frame";
    EXPECT_GT(face, 2.0 * vertex) << "per-face frame: its jumps are not twice the smooth step";
}

// ---------------------------------------------------------------------------------------------
// detail_blend

TEST(DetailBlend, FlatDetailIsBitIdenticalToTheBaseMapAlone) {
    // The analytic plane's map as the base; a flat detail (constant and as an image).
    std::vector<float> rgb(32 * 32 * 3);
    for (int i = 0; i < 32 * 32; ++i) {
        const float a = 0.3f * std::sin(0.7f * float(i));
        rgb[size_t(i) * 3 + 0] = 0.5f + 0.5f * a;
        rgb[size_t(i) * 3 + 1] = 0.5f - 0.3f * a;
        rgb[size_t(i) * 3 + 2] = 0.9f;
    }
    const std::string base = write_rgb_exr("blend_base.exr", 32, 32, rgb);
    std::vector<float> flat(8 * 8 * 3);
    for (size_t i = 0; i < flat.size(); i += 3) flat[i] = 0.5f, flat[i + 1] = 0.5f, flat[i + 2] = 1;
    const std::string detail = write_rgb_exr("blend_flat.exr", 8, 8, flat);
    const auto render_with = [&](const std::string& plugin, const nlohmann::json& params) {
        Scene scene = identity_scene(false, {});
        for (int m = 0; m < 2; ++m) add_detail(scene, m, plugin, params);
        return render_scene(scene);
    };
    const Film alone = render_with("normal_map", {{"texture", {{"texture", base}}}});
    for (const char* method : {"rnm", "udn", "whiteout", "linear"}) {
        expect_identical(alone,
                         render_with("detail_blend", {{"base", {{"texture", base}}},
                                                      {"detail", {{"texture", detail}}},
                                                      {"method", method}}),
                         std::string("flat detail image, ") + method);
        expect_identical(alone, render_with("detail_blend", {{"base", {{"texture", base}}}}),
                         std::string("constant flat detail, ") + method);
    }
}

TEST(DetailBlend, RnmKeepsTheDetailOrientedOnATiltedBase) {
    // The detail, rotated rigidly by the rotation that takes +z to the base normal, is what
    // "the detail follows the base" means; RNM is exactly that, the others are not.
    for (float tilt_degrees : {30.0f, 60.0f, 75.0f}) {
        const float tb = glm::radians(tilt_degrees), td = glm::radians(25.0f);
        const vec3 n1 =
            glm::normalize(vec3(std::sin(tb) * 0.6f, std::sin(tb) * 0.8f, std::cos(tb)));
        const vec3 n2(0.0f, std::sin(td), std::cos(td));
        const vec3 z(0.0f, 0.0f, 1.0f);
        const vec3 axis = glm::normalize(glm::cross(z, n1));
        const float angle = std::acos(n1.z);
        // Rodrigues' rotation of n2 about axis by angle.
        const vec3 want = n2 * std::cos(angle) + glm::cross(axis, n2) * std::sin(angle) +
                          axis * glm::dot(axis, n2) * (1.0f - std::cos(angle));
        const auto error = [&](NormalBlend m) {
            return glm::degrees(
                std::acos(std::clamp(double(glm::dot(blend_normals(m, n1, n2), want)), -1.0, 1.0)));
        };
        EXPECT_LT(error(NormalBlend::Rnm), 0.01) << tilt_degrees;
        std::cout << "base tilted " << tilt_degrees << " degrees: detail orientation error rnm "
                  << error(NormalBlend::Rnm) << ", udn " << error(NormalBlend::Udn) << ", whiteout "
                  << error(NormalBlend::Whiteout) << ", linear " << error(NormalBlend::Linear)
                  << " degrees\n";
        EXPECT_GT(error(NormalBlend::Udn), 1.0);
        EXPECT_GT(error(NormalBlend::Linear), 1.0);
    }
}

TEST(NormalMap, SrgbColourspaceIsRefused) {
    Scene scene = empty_scene();
    std::vector<float> flat(4 * 4 * 3, 0.5f);
    const std::string file = write_rgb_exr("srgb.exr", 4, 4, flat);
    ProblemList problems;
    create_plugin("normal_map", PluginKind::Detail,
                  {{"texture", {{"texture", file}, {"colorspace", "srgb"}}}}, "scene.json",
                  "materials/m/detail/0", "", *scene.textures, problems);
    ASSERT_EQ(problems.size(), 1u);
    EXPECT_NE(problems.items().front().find("read raw"), std::string::npos)
        << problems.items().front();
}

}  // namespace
}  // namespace relief::test
