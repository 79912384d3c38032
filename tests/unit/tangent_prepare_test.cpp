// tests/unit/tangent_prepare_test.cpp: where tangents come from (glTF 2.0 3.7.2.1 and 3.9.3):
// supplied TANGENT is kept; a normal-mapped primitive without it gets MikkTSpace tangents of
// the normal texture's uv set; without NORMAL, flat normals first and supplied tangents
// ignored; scene-file materials that add a normal map get tangents too.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "renderer/scene/load.h"
#include "renderer/scene/mikktspace.h"

namespace relief {
namespace {

namespace fs = std::filesystem;

std::string base64(const std::vector<unsigned char>& bytes) {
    static const char* abc = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (size_t i = 0; i < bytes.size(); i += 3) {
        const uint32_t n = (uint32_t(bytes[i]) << 16) |
                           (i + 1 < bytes.size() ? uint32_t(bytes[i + 1]) << 8 : 0) |
                           (i + 2 < bytes.size() ? uint32_t(bytes[i + 2]) : 0);
        out += abc[(n >> 18) & 63];
        out += abc[(n >> 12) & 63];
        out += i + 1 < bytes.size() ? abc[(n >> 6) & 63] : '=';
        out += i + 2 < bytes.size() ? abc[n & 63] : '=';
    }
    return out;
}

/// A glTF with one quad (two triangles) in the XY plane facing +Z: TEXCOORD_0 maps u to +X,
/// TEXCOORD_1 maps u to +Y (rotated); the material's normalTexture reads `tex_coord`.
/// `with_normals` / `with_tangents` choose the attributes (supplied tangents point along -X).
std::string write_quad_gltf(int tex_coord, bool with_normals, bool with_tangents) {
    std::vector<float> data;
    const float pos[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    const float nrm[] = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
    const float tan[] = {-1, 0, 0, 1, -1, 0, 0, 1, -1, 0, 0, 1, -1, 0, 0, 1};
    const float uv0[] = {0, 1, 1, 1, 1, 0, 0, 0};  // v down: image top at +Y
    const float uv1[] = {0, 0, 0, 1, 1, 1, 1, 0};  // u along +Y
    nlohmann::json attributes, accessors = nlohmann::json::array(), views = nlohmann::json::array();
    const auto add = [&](const float* v, int n, int components, const char* name) {
        const size_t offset = data.size() * 4;
        data.insert(data.end(), v, v + n);
        views.push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", n * 4}});
        nlohmann::json a = {{"bufferView", views.size() - 1},
                            {"componentType", 5126},
                            {"count", n / components},
                            {"type", components == 2   ? "VEC2"
                                     : components == 3 ? "VEC3"
                                                       : "VEC4"}};
        if (std::string(name) == "POSITION") a["min"] = {0, 0, 0}, a["max"] = {1, 1, 0};
        accessors.push_back(a);
        attributes[name] = accessors.size() - 1;
    };
    add(pos, 12, 3, "POSITION");
    if (with_normals) add(nrm, 12, 3, "NORMAL");
    if (with_tangents) add(tan, 16, 4, "TANGENT");
    add(uv0, 8, 2, "TEXCOORD_0");
    add(uv1, 8, 2, "TEXCOORD_1");
    const uint16_t idx[] = {0, 1, 2, 0, 2, 3};
    std::vector<unsigned char> bytes(data.size() * 4 + sizeof(idx));
    std::memcpy(bytes.data(), data.data(), data.size() * 4);
    std::memcpy(bytes.data() + data.size() * 4, idx, sizeof(idx));
    views.push_back({{"buffer", 0}, {"byteOffset", data.size() * 4}, {"byteLength", 12}});
    accessors.push_back({{"bufferView", views.size() - 1},
                         {"componentType", 5123},
                         {"count", 6},
                         {"type", "SCALAR"}});
    // A 2x2 flat normal map as a data: URI PNG is not needed: any image works for the frame.
    const fs::path dir =
        fs::temp_directory_path() / ("relief-tangents-" + std::to_string(getpid()));
    fs::create_directories(dir);
    {
        std::ofstream ppm(dir / "flat.ppm", std::ios::binary);
        ppm << "P6 2 2 255\n";
        for (int i = 0; i < 4; ++i) ppm << char(128) << char(128) << char(255);
    }
    const nlohmann::json gltf = {
        {"asset", {{"version", "2.0"}}},
        {"scene", 0},
        {"scenes", {{{"nodes", {0}}}}},
        {"nodes", {{{"mesh", 0}}}},
        {"meshes",
         {{{"primitives",
            {{{"attributes", attributes}, {"indices", accessors.size() - 1}, {"material", 0}}}}}}},
        {"materials", {{{"normalTexture", {{"index", 0}, {"texCoord", tex_coord}}}}}},
        {"textures", {{{"source", 0}}}},
        {"images", {{{"uri", "flat.ppm"}}}},
        {"buffers",
         {{{"byteLength", bytes.size()},
           {"uri", "data:application/octet-stream;base64," + base64(bytes)}}}},
        {"bufferViews", views},
        {"accessors", accessors}};
    const fs::path file = dir / ("quad" + std::to_string(tex_coord) + std::to_string(with_normals) +
                                 std::to_string(with_tangents) + ".gltf");
    std::ofstream(file) << gltf.dump(1);
    return file.string();
}

TEST(Tangents, GeneratedFromTheNormalTexturesUvSet) {
    for (int set : {0, 1}) {
        const Scene scene = load_scene(write_quad_gltf(set, true, false));
        ASSERT_EQ(scene.meshes.size(), 1u);
        const Mesh& m = scene.meshes[0];
        EXPECT_TRUE(m.tangents_generated);
        EXPECT_EQ(m.tangent_uv_set, set);
        ASSERT_EQ(m.tangents.size(), m.positions.size());
        // Set 0: u along +X; set 1: u along +Y. The bitangent w cross(n, t) points towards -v.
        const vec3 want = set == 0 ? vec3(1, 0, 0) : vec3(0, 1, 0);
        for (const vec4& t : m.tangents) {
            EXPECT_NEAR(glm::distance(vec3(t), want), 0.0f, 1e-5f) << "set " << set;
            const vec3 b = t.w * glm::cross(vec3(0, 0, 1), vec3(t));
            // Set 0 has v down the image (-Y): up = +Y. Set 1 has v along +X: up = -X.
            EXPECT_NEAR(glm::distance(b, set == 0 ? vec3(0, 1, 0) : vec3(-1, 0, 0)), 0.0f, 1e-5f);
        }
    }
}

TEST(Tangents, SuppliedTangentsAreKept) {
    const Scene scene = load_scene(write_quad_gltf(0, true, true));
    const Mesh& m = scene.meshes.at(0);
    EXPECT_FALSE(m.tangents_generated);
    for (const vec4& t : m.tangents) EXPECT_EQ(vec3(t), vec3(-1, 0, 0));
}

TEST(Tangents, WithoutNormalsSuppliedTangentsAreIgnoredAndFlatNormalsGenerated) {
    testing::internal::CaptureStderr();
    const Scene scene = load_scene(write_quad_gltf(0, false, true));
    testing::internal::GetCapturedStderr();
    const Mesh& m = scene.meshes.at(0);
    EXPECT_TRUE(m.tangents_generated);
    ASSERT_EQ(m.normals.size(), m.positions.size());
    for (const vec3& n : m.normals) EXPECT_NEAR(glm::distance(n, vec3(0, 0, 1)), 0.0f, 1e-6f);
    for (const vec4& t : m.tangents)
        EXPECT_NEAR(glm::distance(vec3(t), vec3(1, 0, 0)), 0.0f, 1e-5f);
}

TEST(Tangents, KhronosNormalTangentTestGetsMikkTSpaceTangents) {
    const std::string path =
        std::string(RELIEF_SHARED_DIR) + "/data/gltf/NormalTangentTest/glTF/NormalTangentTest.gltf";
    if (!fs::is_regular_file(path)) GTEST_SKIP() << "shared glTF sample model not found: " << path;
    const Scene scene = load_scene(path);
    ASSERT_FALSE(scene.meshes.empty());
    for (const Mesh& m : scene.meshes) {
        EXPECT_TRUE(m.tangents_generated) << m.name;
        ASSERT_EQ(m.tangents.size(), m.positions.size());
        // Every triangle's corners agree on w after welding by tangent.
        for (size_t t = 0; t < m.triangle_count(); ++t) {
            const float w = m.tangents[m.indices[3 * t]].w;
            EXPECT_EQ(m.tangents[m.indices[3 * t + 1]].w, w);
            EXPECT_EQ(m.tangents[m.indices[3 * t + 2]].w, w);
        }
    }
    const std::string mirror =
        std::string(RELIEF_SHARED_DIR) +
        "/data/gltf/NormalTangentMirrorTest/glTF/NormalTangentMirrorTest.gltf";
    if (!fs::is_regular_file(mirror)) GTEST_SKIP() << "shared model not found: " << mirror;
    for (const Mesh& m : load_scene(mirror).meshes) EXPECT_FALSE(m.tangents_generated) << m.name;
}

}  // namespace
}  // namespace relief
