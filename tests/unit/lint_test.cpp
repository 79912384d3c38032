// tests/unit/lint_test.cpp: `relief lint`: one fixture per finding (tests/fixtures/lint), the
// DirectX statistic on maps derived from a known height field in both conventions and on the
// Khronos NormalTangentTest map, exit codes, and the shared Khronos models.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "renderer/scene/normal_lint.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct Lint {
    int exit_code = -1;
    json report;
};

Lint lint(const std::string& file) {
    const std::string cmd = std::string(RELIEF_BINARY) + " lint --json " + file + " 2>/dev/null";
    Lint r;
    FILE* pipe = popen(cmd.c_str(), "r");
    if (!pipe) return r;
    std::string out;
    std::array<char, 4096> buf;
    size_t n;
    while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) out.append(buf.data(), n);
    const int status = pclose(pipe);
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.report = json::parse(out, nullptr, false);
    return r;
}

std::string fixture(const std::string& name) {
    return (fs::path(RELIEF_FIXTURES_DIR) / "lint" / name).string();
}

/// The codes of a report's findings, with the path of the first.
std::vector<std::string> codes(const Lint& r, std::string* first_path = nullptr) {
    std::vector<std::string> out;
    if (!r.report.is_object()) return out;
    for (const json& f : r.report["findings"]) {
        out.push_back(f["code"]);
        if (first_path && out.size() == 1) *first_path = f["path"];
        EXPECT_FALSE(f["message"].get<std::string>().empty());
    }
    return out;
}

using Codes = std::vector<std::string>;

TEST(Lint, CleanModelExitsZero) {
    const Lint r = lint(fixture("clean.gltf"));
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_EQ(codes(r), Codes{});
    EXPECT_EQ(r.report["clean"], true);
}

TEST(Lint, EachFindingHasItsFixture) {
    const struct {
        const char* file;
        const char* code;
        const char* path;
    } cases[] = {
        {"relief_dx.gltf", "directx-normal-map", "materials[0].normalTexture"},
        {"srgb_normal.gltf", "srgb-normal-map", "materials[0].normalTexture"},
        {"shared_base_color.gltf", "normal-map-is-base-color", "materials[0].normalTexture"},
        {"low_blue.gltf", "normal-below-surface", "materials[0].normalTexture"},
        {"no_uv_set_with_tangents.gltf", "normal-map-without-uvs", "meshes[0].primitives[0]"},
        {"no_uvs_no_tangents.gltf", "normal-map-without-uvs-or-tangents",
         "meshes[0].primitives[0]"},
        {"mixed_w.gltf", "mixed-tangent-w", "meshes[0].primitives[0].attributes.TANGENT"},
    };
    for (const auto& c : cases) {
        const Lint r = lint(fixture(c.file));
        std::string path;
        EXPECT_EQ(r.exit_code, 1) << c.file;
        EXPECT_EQ(codes(r, &path), Codes{c.code}) << c.file;
        EXPECT_EQ(path, c.path) << c.file;
    }
}

TEST(Lint, LowBlueTexelsAreCounted) {
    const Lint r = lint(fixture("low_blue.gltf"));
    ASSERT_EQ(r.report["normal_textures"].size(), 1u);
    EXPECT_EQ(r.report["normal_textures"][0]["low_blue_texels"], 4);
    EXPECT_EQ(r.report["normal_textures"][0]["texels"], 16);
}

TEST(Lint, DirectXStatisticSeparatesTheConventions) {
    const relief::GreenConventionStats gl =
        relief::green_convention_stats(fixture("relief_gl.png"));
    const relief::GreenConventionStats dx =
        relief::green_convention_stats(fixture("relief_dx.png"));
    std::printf("relief_gl.png: curl_gl %.3g curl_dx %.3g div %.3g score %.4f\n", gl.curl_gl,
                gl.curl_dx, gl.divergence, gl.score);
    std::printf("relief_dx.png: curl_gl %.3g curl_dx %.3g div %.3g score %.4f\n", dx.curl_gl,
                dx.curl_dx, dx.divergence, dx.score);
    EXPECT_TRUE(gl.decisive);
    EXPECT_FALSE(gl.directx);
    EXPECT_LT(gl.score, -0.9);
    EXPECT_TRUE(dx.directx);
    EXPECT_GT(dx.score, 0.9);
    // The same map read either way: flipping green swaps the two curls.
    EXPECT_NEAR(gl.curl_gl, dx.curl_dx, 0.05 * gl.curl_gl + 1e-9);
    EXPECT_FALSE(lint(fixture("relief_gl.gltf")).exit_code != 0);
}

TEST(Lint, FlatMapIsNotJudged) {
    const float flat[4 * 3] = {0.5f, 0.5f, 1, 0.5f, 0.5f, 1, 0.5f, 0.5f, 1, 0.5f, 0.5f, 1};
    const relief::GreenConventionStats s = relief::green_convention_stats(flat, 2, 2, 3);
    EXPECT_EQ(s.quads, 1u);
    EXPECT_FALSE(s.decisive);
    EXPECT_FALSE(s.directx);
}

TEST(Lint, KhronosNormalTangentTestMapIsOpenGl) {
    const fs::path map = fs::path(RELIEF_SHARED_DIR) /
                         "data/gltf/NormalTangentTest/glTF/NormalTangentTest_Normal.png";
    if (!fs::exists(map)) GTEST_SKIP() << "shared Khronos map not found: " << map;
    const relief::GreenConventionStats s = relief::green_convention_stats(map.string());
    std::printf("NormalTangentTest_Normal.png: curl_gl %.3g curl_dx %.3g div %.3g score %.4f\n",
                s.curl_gl, s.curl_dx, s.divergence, s.score);
    EXPECT_TRUE(s.decisive);
    EXPECT_FALSE(s.directx);
    EXPECT_LT(s.score, -0.5);
}

TEST(Lint, KhronosModelsAreClean) {
    const fs::path root = fs::path(RELIEF_SHARED_DIR) / "data/gltf";
    if (!fs::exists(root)) GTEST_SKIP() << "shared Khronos models not found: " << root;
    size_t models = 0;
    for (const char* name : {"NormalTangentTest", "NormalTangentMirrorTest", "TwoSidedPlane",
                             "TextureCoordinateTest"}) {
        const fs::path model = root / name / "glTF" / (std::string(name) + ".gltf");
        if (!fs::exists(model)) continue;
        ++models;
        const Lint r = lint(model.string());
        EXPECT_EQ(r.exit_code, 0) << name << ": " << r.report.dump(1);
    }
    if (models == 0) GTEST_SKIP() << "no shared Khronos model found under " << root;
}

TEST(Lint, UnreadableInputExitsTwo) {
    EXPECT_EQ(lint(fixture("no_such_file.gltf")).exit_code, 2);
    EXPECT_EQ(lint(fixture("flat.png")).exit_code, 2);
}

}  // namespace
