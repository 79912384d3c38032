// tests/unit/tangents_cli_test.cpp: `relief tangents` end to end: report counts on hand-made
// fixtures (tests/fixtures/lint), --dump against mikktspace_tangents, --write loaded back,
// refusing to overwrite the input, exit 2 on bad input.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "renderer/scene/gltf_loader.h"
#include "renderer/scene/load.h"
#include "renderer/scene/mikktspace.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct RunResult {
    int exit_code = -1;
    std::string out;  ///< stdout
};

RunResult run(const std::string& args) {
    const std::string cmd = std::string(RELIEF_BINARY) + " " + args + " 2>/dev/null";
    RunResult r;
    FILE* pipe = popen(cmd.c_str(), "r");
    if (!pipe) return r;
    std::array<char, 4096> buf;
    size_t n;
    while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.out.append(buf.data(), n);
    const int status = pclose(pipe);
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

std::string fixture(const std::string& name) {
    return (fs::path(RELIEF_FIXTURES_DIR) / "lint" / name).string();
}

fs::path temp_dir() {
    const fs::path dir =
        fs::temp_directory_path() / ("relief-tangents-cli-" + std::to_string(getpid()));
    fs::create_directories(dir);
    return dir;
}

json report(const std::string& file) {
    const RunResult r = run("tangents --json " + file);
    EXPECT_EQ(r.exit_code, 0) << file;
    const json j = json::parse(r.out, nullptr, false);
    EXPECT_FALSE(j.is_discarded()) << r.out;
    return j.is_discarded() ? json() : j.at("primitives").at(0);
}

TEST(TangentsCli, MirroredIslandIsCounted) {
    const json p = report(fixture("mirrored_island.gltf"));
    EXPECT_EQ(p["source"], "generated");
    EXPECT_EQ(p["uv_islands"], 2);
    EXPECT_EQ(p["mirrored_uv_islands"], 1);
    EXPECT_EQ(p["mixed_w_triangles"], 0);
}

TEST(TangentsCli, DegenerateUvAndPositionTriangles) {
    const json p = report(fixture("degenerate_uv.gltf"));
    EXPECT_EQ(p["triangle_count"], 3);
    EXPECT_EQ(p["degenerate_position_triangles"], 1);
    // The collapsed-uv triangle and the zero-area one (its uvs are collinear too).
    EXPECT_EQ(p["degenerate_uv_triangles"], 2);
}

TEST(TangentsCli, MixedWPerTriangle) {
    const json p = report(fixture("mixed_w.gltf"));
    EXPECT_EQ(p["source"], "supplied");
    EXPECT_EQ(p["mixed_w_triangles"], 1);
    EXPECT_EQ(p["sign_disagreements_with_mikktspace"], 1);
}

TEST(TangentsCli, NonOrthogonalAndNonUnitSuppliedTangents) {
    const json p = report(fixture("non_orthogonal.gltf"));
    EXPECT_NEAR(p["max_normal_dot_tangent"].get<double>(), 0.5, 1e-6);
    EXPECT_EQ(p["non_unit_tangents"], 1);
    EXPECT_NEAR(p["max_angle_to_mikktspace_degrees"].get<double>(), 30.0, 1e-3);
    EXPECT_EQ(report(fixture("clean.gltf"))["max_angle_to_mikktspace_degrees"], 0.0);
}

TEST(TangentsCli, DumpMatchesMikktspaceForGeneratedTangents) {
    const std::string model = fixture("mirrored_island.gltf");
    const fs::path out = temp_dir() / "dump.json";
    ASSERT_EQ(run("tangents -q " + model + " --dump " + out.string()).exit_code, 0);
    std::ifstream in(out);
    const json dump = json::parse(in);
    ASSERT_EQ(dump["primitives"].size(), 1u);
    const json& p = dump["primitives"][0];
    EXPECT_EQ(p["source"], "generated");
    const relief::GltfDocument doc = relief::read_gltf_document(model);
    const relief::GltfPrimitive& g = doc.primitives.at(0);
    const relief::TangentInput input{g.positions, g.normals, g.uvs.at(0), g.indices};
    const std::vector<relief::CornerTangent> want = relief::mikktspace_tangents(input);
    ASSERT_EQ(p["corners"].size(), want.size());
    for (size_t c = 0; c < want.size(); ++c) {
        const json& t = p["corners"][c];
        for (int k = 0; k < 3; ++k) EXPECT_FLOAT_EQ(t[k].get<float>(), want[c].tangent[k]) << c;
        EXPECT_EQ(t[3].get<float>(), want[c].sign) << c;
    }
    // The mirrored quad (triangles 2, 3) has w = -1, the other +1.
    EXPECT_EQ(p["corners"][0][3], 1.0);
    EXPECT_EQ(p["corners"][6][3], -1.0);
}

/// Every corner's tangent of a loaded scene, in index order.
std::vector<relief::vec4> corner_tangents(const relief::Mesh& m) {
    std::vector<relief::vec4> out;
    for (uint32_t i : m.indices) out.push_back(m.tangents.at(i));
    return out;
}

void check_written(const std::string& model, const std::string& ext) {
    const fs::path out = temp_dir() / ("written" + ext);
    const RunResult r = run("tangents -q " + model + " --write " + out.string());
    ASSERT_EQ(r.exit_code, 0);
    const relief::Scene before = relief::load_scene(model);
    const relief::Scene after = relief::load_scene(out.string());
    ASSERT_EQ(before.meshes.size(), after.meshes.size());
    for (size_t k = 0; k < before.meshes.size(); ++k) {
        EXPECT_TRUE(before.meshes[k].tangents_generated);
        EXPECT_FALSE(after.meshes[k].tangents_generated) << "the written TANGENT is supplied";
        const std::vector<relief::vec4> a = corner_tangents(before.meshes[k]),
                                        b = corner_tangents(after.meshes[k]);
        ASSERT_EQ(a.size(), b.size());
        for (size_t c = 0; c < a.size(); ++c) EXPECT_EQ(a[c], b[c]) << "corner " << c;
        EXPECT_EQ(before.meshes[k].positions.size(), after.meshes[k].positions.size());
    }
    // The written file reports its tangents as supplied and equal to MikkTSpace's.
    const json p = report(out.string());
    EXPECT_EQ(p["source"], "supplied");
    // MikkTSpace run again on the split vertices sums in another order: equal up to rounding
    // (the corners themselves were compared bit for bit above).
    EXPECT_LT(p["max_angle_to_mikktspace_degrees"].get<double>(), 1e-4);
    EXPECT_EQ(p["sign_disagreements_with_mikktspace"], 0);
}

TEST(TangentsCli, WrittenTangentsLoadBackAsSuppliedAndEqualToGenerated) {
    check_written(fixture("mirrored_island.gltf"), ".gltf");
    check_written(fixture("degenerate_uv.gltf"), ".glb");
}

TEST(TangentsCli, WrittenKhronosModelLoadsBack) {
    const fs::path model = fs::path(RELIEF_SHARED_DIR) / "data/gltf/NormalTangentTest/glTF/" /
                           "NormalTangentTest.gltf";
    if (!fs::exists(model)) GTEST_SKIP() << "shared Khronos model not found: " << model;
    check_written(model.string(), ".gltf");
}

TEST(TangentsCli, RefusesToOverwriteTheInput) {
    const fs::path copy = temp_dir() / "input.gltf";
    fs::copy_file(fixture("mixed_w.gltf"), copy, fs::copy_options::overwrite_existing);
    fs::copy_file(fixture("flat.png"), temp_dir() / "flat.png",
                  fs::copy_options::overwrite_existing);
    const auto size = fs::file_size(copy);
    const std::string same = (copy.parent_path() / "." / "input.gltf").string();
    EXPECT_EQ(run("tangents " + copy.string() + " --write " + same).exit_code, 2);
    EXPECT_EQ(fs::file_size(copy), size);
    // Nor the dump, nor over a file the model reads (its image).
    EXPECT_EQ(run("tangents " + copy.string() + " --dump " + same).exit_code, 2);
    EXPECT_EQ(fs::file_size(copy), size);
    const fs::path image = temp_dir() / "flat.png";
    const auto image_size = fs::file_size(image);
    EXPECT_EQ(run("tangents " + copy.string() + " --dump " + image.string()).exit_code, 2);
    EXPECT_EQ(run("tangents " + copy.string() + " --write " + image.string()).exit_code, 2);
    EXPECT_EQ(fs::file_size(image), image_size);
}

TEST(TangentsCli, BadInputExitsTwoWithTheJsonPath) {
    const fs::path bad = temp_dir() / "bad.gltf";
    std::ofstream(bad) << R"({"asset":{"version":"2.0"},"meshes":[{"primitives":[)"
                       << R"({"attributes":{"POSITION":7}}]}]})";
    const std::string cmd = std::string(RELIEF_BINARY) + " tangents " + bad.string() + " 2>&1";
    FILE* pipe = popen(cmd.c_str(), "r");
    ASSERT_TRUE(pipe);
    std::string out;
    std::array<char, 4096> buf;
    size_t n;
    while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) out.append(buf.data(), n);
    const int status = pclose(pipe);
    EXPECT_EQ(WEXITSTATUS(status), 2);
    EXPECT_NE(out.find("bad.gltf"), std::string::npos) << out;
    EXPECT_NE(out.find("meshes[0].primitives[0].attributes.POSITION"), std::string::npos) << out;
    EXPECT_EQ(run("tangents " + (temp_dir() / "missing.gltf").string()).exit_code, 2);
}

}  // namespace
