// tests/oracle/gltf_validator_test.cpp: a file written by `relief tangents --write` passes the
// Khronos glTF validator (npm gltf-validator, run by tests/oracle/gltf_validator.mjs): zero
// errors; the warnings are counted and printed.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

namespace fs = std::filesystem;

namespace {

std::string capture(const std::string& cmd, int& exit_code) {
    std::string out;
    FILE* pipe = popen(cmd.c_str(), "r");
    if (!pipe) return out;
    std::array<char, 4096> buf;
    size_t n;
    while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) out.append(buf.data(), n);
    const int status = pclose(pipe);
    exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return out;
}

nlohmann::json validate(const fs::path& file) {
    int rc = -1;
    const std::string out = capture(
        std::string(RELIEF_NODE) + " " + RELIEF_ORACLE_DIR + "/gltf_validator.mjs " + file.string(),
        rc);
    EXPECT_EQ(rc, 0) << out;
    return nlohmann::json::parse(out, nullptr, false);
}

TEST(GltfValidator, WrittenTangentsPassTheKhronosValidator) {
    const fs::path model = fs::path(RELIEF_SHARED_DIR) / "data/gltf/NormalTangentTest/glTF/" /
                           "NormalTangentTest.gltf";
    if (!fs::exists(model)) GTEST_SKIP() << "shared Khronos model not found: " << model;
    const fs::path dir =
        fs::temp_directory_path() / ("relief-validator-" + std::to_string(getpid()));
    fs::create_directories(dir);
    for (const char* ext : {".gltf", ".glb"}) {
        const fs::path out = dir / (std::string("NormalTangentTest-tangents") + ext);
        int rc = -1;
        const std::string log = capture(std::string(RELIEF_BINARY) + " tangents -q " +
                                            model.string() + " --write " + out.string() + " 2>&1",
                                        rc);
        ASSERT_EQ(rc, 0) << log;
        const nlohmann::json report = validate(out);
        ASSERT_TRUE(report.is_object());
        std::printf("%s: %d errors, %d warnings, %d infos, %d hints\n", out.filename().c_str(),
                    report["errors"].get<int>(), report["warnings"].get<int>(),
                    report["infos"].get<int>(), report["hints"].get<int>());
        for (const auto& m : report["messages"])
            std::printf("  %s\n", m.get<std::string>().c_str());
        EXPECT_EQ(report["errors"], 0) << report.dump(1);
    }
}

TEST(GltfValidator, TheValidatorFindsErrors) {
    // A test that cannot fail is a defect: a broken file must give errors.
    const fs::path bad =
        fs::temp_directory_path() / ("relief-validator-bad-" + std::to_string(getpid()) + ".gltf");
    FILE* f = std::fopen(bad.c_str(), "w");
    ASSERT_TRUE(f);
    std::fputs(R"({"asset":{"version":"2.0"},"meshes":[{"primitives":[{"attributes":)"
               R"({"POSITION":3}}]}]})",
               f);
    std::fclose(f);
    const nlohmann::json report = validate(bad);
    ASSERT_TRUE(report.is_object());
    EXPECT_GT(report["errors"].get<int>(), 0);
}

// Relief refuses uv sets that do not start at 0 or are not numbered (GltfLoader's bad corpus);
// the Khronos validator calls both errors too, with these codes.
TEST(GltfValidator, AgreesThatAttributeSetsStartAtZeroAndAreNumbered) {
    const fs::path bad = fs::path(RELIEF_FIXTURES_DIR) / "bad" / "gltf";
    const std::pair<const char*, const char*> cases[] = {
        {"texcoord_gap.gltf", "MESH_PRIMITIVE_INDEXED_SEMANTIC_CONTINUITY"},
        {"texcoord_not_a_number.gltf", "MESH_PRIMITIVE_INVALID_ATTRIBUTE"}};
    for (const auto& [file, code] : cases) {
        const nlohmann::json report = validate(bad / file);
        ASSERT_TRUE(report.is_object()) << file;
        EXPECT_GT(report["errors"].get<int>(), 0) << file;
        bool found = false;
        for (const auto& m : report["messages"])
            found = found || m.get<std::string>().find(code) != std::string::npos;
        EXPECT_TRUE(found) << file << ": no " << code << " in " << report.dump();
    }
}

}  // namespace

// `relief export` (a displaced plane) and `relief bake --write-gltf` (its base plane with the
// baked normalTexture) write glTF that the Khronos validator accepts with zero errors.
TEST(GltfValidator, ExportedAndBakedGltfPassTheKhronosValidator) {
    const fs::path dir =
        fs::temp_directory_path() / ("relief-validator-bake-" + std::to_string(getpid()));
    fs::create_directories(dir);
    {
        FILE* f = std::fopen((dir / "plane.json").c_str(), "w");
        ASSERT_TRUE(f);
        std::fputs(R"({"version": 1, "materials": {"m": {"bsdf": {"type": "diffuse"},
          "detail": [{"type": "displacement", "pattern": "bumps", "scale": 0.05, "midlevel": 0,
                      "tessellation": "uniform", "level": 32}]}},
          "objects": [{"shape": "plane", "size": 1, "material": "m"}]})",
                   f);
        std::fclose(f);
    }
    const std::string relief = RELIEF_BINARY, d = dir.string();
    int rc = -1;
    std::string log = capture(
        relief + " export " + d + "/plane.json -o " + d +
            "/high.gltf --detail displacement 2>&1 && " + relief + " export " + d +
            "/plane.json -o " + d + "/low.gltf --detail none 2>&1 && " + relief + " bake -q " + d +
            "/high.gltf " + d + "/low.gltf -o " + d + "/baked --size 64 --write-gltf 2>&1",
        rc);
    ASSERT_EQ(rc, 0) << log;
    for (const fs::path& file :
         {dir / "high.gltf", dir / "low.gltf", dir / "baked/low_baked.gltf"}) {
        const nlohmann::json report = validate(file);
        ASSERT_TRUE(report.is_object());
        std::printf("%s: %d errors, %d warnings\n", file.filename().c_str(),
                    report["errors"].get<int>(), report["warnings"].get<int>());
        for (const auto& m : report["messages"])
            std::printf("  %s\n", m.get<std::string>().c_str());
        EXPECT_EQ(report["errors"], 0) << report.dump(1);
    }
    fs::remove_all(dir);
}
