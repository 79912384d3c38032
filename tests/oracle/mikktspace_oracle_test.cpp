// tests/oracle/mikktspace_oracle_test.cpp: Relief's MikkTSpace (renderer/scene/mikktspace.h)
// against the reference implementation (npm package `mikktspace` 1.1.1, a WebAssembly build of
// Mikkelsen's algorithm, run by mikktspace_oracle.mjs), corner by corner, on the shared Khronos
// models and on procedural meshes that exercise welding, mirroring, zero uv area, degenerate
// triangles, seams and non-manifold edges. The ctest fixture npm_oracles_install installs the
// package into RELIEF_ORACLE_DIR; without it these tests fail and say so.
//
// Agreement: on every corner the tangents are within kMaxAngleDegrees of each other and the
// signs are equal. The reference's sign is negated first: it is computed on raw glTF uvs,
// whose v points down (glTF uvs run top-down; OracleConvention checks this on a unit quad).
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "renderer/scene/shapes.h"
#include "tests/common/tangent_meshes.h"

namespace relief {
namespace {

namespace fs = std::filesystem;
using test::TangentMesh;

constexpr double kMaxAngleDegrees = 0.01;

std::string oracle_missing() {
    const fs::path package = fs::path(RELIEF_ORACLE_DIR) / "node_modules/mikktspace/package.json";
    if (fs::exists(package)) return "";
    return "the MikkTSpace oracle is not installed (" + package.string() +
           " is missing): run `ctest -R npm_oracles_install` (npm ci in " RELIEF_ORACLE_DIR
           "), which needs node, npm and the npm registry";
}

std::string read_text(const fs::path& path) {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

/// The reference's tangents (xyz, raw sign) of every corner of `mesh`, or an error message.
std::vector<vec4> run_oracle(const TangentMesh& mesh, std::string& error) {
    static std::atomic<int> counter{0};
    const fs::path dir = fs::path(RELIEF_ORACLE_DIR) / "tmp";
    fs::create_directories(dir);
    const std::string stem = std::to_string(getpid()) + "_" + std::to_string(counter.fetch_add(1));
    const fs::path in = dir / (stem + "_corners.bin"), out = dir / (stem + "_tangents.bin"),
                   err = dir / (stem + "_stderr.txt");
    const uint32_t n = uint32_t(mesh.indices.size());
    {
        std::ofstream f(in, std::ios::binary);
        f.write("RMKT", 4);
        f.write(reinterpret_cast<const char*>(&n), 4);
        for (uint32_t v : mesh.indices)
            f.write(reinterpret_cast<const char*>(&mesh.positions[v]), 12);
        for (uint32_t v : mesh.indices)
            f.write(reinterpret_cast<const char*>(&mesh.normals[v]), 12);
        for (uint32_t v : mesh.indices) f.write(reinterpret_cast<const char*>(&mesh.uvs[v]), 8);
    }
    const std::string command =
        std::string("\"") + RELIEF_NODE + "\" \"" RELIEF_ORACLE_DIR "/mikktspace_oracle.mjs\" \"" +
        in.string() + "\" \"" + out.string() + "\" 2> \"" + err.string() + "\"";
    const int rc = std::system(command.c_str());
    std::vector<vec4> tangents;
    if (rc != 0) {
        error = "the oracle failed (" + command + ", status " + std::to_string(rc) +
                "): " + read_text(err);
    } else {
        tangents.resize(n);
        std::ifstream f(out, std::ios::binary);
        f.read(reinterpret_cast<char*>(tangents.data()), std::streamsize(16 * size_t(n)));
        if (!f) {
            error = "the oracle wrote a short file " + out.string();
            tangents.clear();
        }
    }
    fs::remove(in);
    fs::remove(out);
    fs::remove(err);
    return tangents;
}

/// How Relief's corners compare with the reference's (signs already in glTF's convention).
struct Agreement {
    double max_angle = 0.0;  ///< degrees, over corners with a defined reference tangent
    size_t worst = 0;        ///< corner of max_angle
    size_t sign_mismatches = 0;
    size_t first_sign_mismatch = 0;
    size_t undefined = 0;          ///< reference tangent parallel to the normal or zero
    size_t off_plane = 0;          ///< reference tangent not in the normal plane (its default)
    size_t invalid_undefined = 0;  ///< ... where Relief's is not unit and orthogonal to the normal
};

/// Compares per corner. The reference tangent is projected onto the normal plane first: the
/// reference leaves (1, 0, 0) on corners that no group reaches (a vertex whose triangles all
/// have zero uv area), where Relief's contract is a tangent orthogonal to the normal; on every
/// other corner the reference's tangent already lies in that plane, so the projection changes
/// nothing. Where the projection vanishes, Relief's tangent must just be valid.
Agreement compare(const TangentMesh& mesh, const std::vector<CornerTangent>& ours,
                  const std::vector<vec4>& reference) {
    Agreement a;
    for (size_t c = 0; c < ours.size(); ++c) {
        const vec3 n = mesh.normals[mesh.indices[c]];
        const vec3 t_ref = vec3(reference[c]) - n * glm::dot(n, vec3(reference[c]));
        const float sign_ref = -reference[c].w;
        if (std::abs(glm::dot(n, vec3(reference[c]))) > 1e-3f) ++a.off_plane;
        if (ours[c].sign != sign_ref) {
            if (a.sign_mismatches++ == 0) a.first_sign_mismatch = c;
        }
        if (glm::length(t_ref) < 1e-3f) {
            ++a.undefined;
            const vec3& t = ours[c].tangent;
            if (!(std::abs(glm::length(t) - 1.0f) < 1e-4f && std::abs(glm::dot(t, n)) < 1e-4f))
                ++a.invalid_undefined;
            continue;
        }
        const double angle = test::angle_degrees(ours[c].tangent, t_ref);
        if (!(angle <= a.max_angle)) {  // NaN counts as the worst
            a.max_angle = std::isnan(angle) ? 180.0 : angle;
            a.worst = c;
        }
    }
    return a;
}

std::string describe_corner(const TangentMesh& mesh, const std::vector<CornerTangent>& ours,
                            const std::vector<vec4>& reference, size_t c) {
    const auto v3 = [](const vec3& v) {
        char s[96];
        std::snprintf(s, sizeof s, "(%.7g, %.7g, %.7g)", v.x, v.y, v.z);
        return std::string(s);
    };
    const uint32_t v = mesh.indices[c];
    std::ostringstream s;
    s << "corner " << c << " (triangle " << c / 3 << ", vertex " << v << ", p "
      << v3(mesh.positions[v]) << ", n " << v3(mesh.normals[v]) << ", uv (" << mesh.uvs[v].x << ", "
      << mesh.uvs[v].y << ")): Relief t " << v3(ours[c].tangent) << " sign " << ours[c].sign
      << ", reference t " << v3(vec3(reference[c])) << " sign " << -reference[c].w << " (negated)";
    return s.str();
}

/// Expects Relief's tangents of `mesh` to agree with the reference's; returns the agreement.
Agreement expect_agreement(const TangentMesh& mesh, const std::vector<vec4>& reference) {
    const std::vector<CornerTangent> ours = mikktspace_tangents(mesh.input());
    EXPECT_EQ(ours.size(), reference.size());
    if (ours.size() != reference.size()) return {};
    const Agreement a = compare(mesh, ours, reference);
    EXPECT_LE(a.max_angle, kMaxAngleDegrees)
        << mesh.name << ": max angle " << a.max_angle << " degrees at "
        << describe_corner(mesh, ours, reference, a.worst);
    EXPECT_EQ(a.sign_mismatches, 0u)
        << mesh.name << ": " << a.sign_mismatches << " of " << ours.size()
        << " corners have the other sign; first: "
        << describe_corner(mesh, ours, reference, a.first_sign_mismatch);
    EXPECT_EQ(a.invalid_undefined, 0u)
        << mesh.name << ": corners without a reference tangent got no valid one";
    std::cout << "[ oracle   ] " << mesh.name << ": " << ours.size() << " corners, max angle "
              << a.max_angle << " deg, " << a.sign_mismatches << " sign mismatches, " << a.off_plane
              << " reference tangents off the normal plane, " << a.undefined
              << " without a direction there\n";
    return a;
}

/// The reference's tangents of `mesh`, failing the test when the oracle cannot run.
std::vector<vec4> reference_tangents(const TangentMesh& mesh) {
    std::string error = oracle_missing();
    if (!error.empty()) {
        ADD_FAILURE() << error;
        return {};
    }
    std::vector<vec4> t = run_oracle(mesh, error);
    if (!error.empty()) ADD_FAILURE() << error;
    return t;
}

// A unit quad in the xy plane facing +z, displayed upright: u along +x, the image's top (glTF
// v = 0) at +y. It pins down the reference's convention that the tests rely on.
TangentMesh unit_quad(bool v_up) {
    TangentMesh m;
    m.name = "unit quad";
    m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    m.normals.assign(4, vec3(0, 0, 1));
    for (const vec3& p : m.positions) m.uvs.push_back(vec2(p.x, v_up ? p.y : 1.0f - p.y));
    m.indices = {0, 1, 2, 0, 2, 3};
    return m;
}

TEST(OracleConvention, RawGltfUvsGiveNegativeSignVUpGivesPositive) {
    const std::vector<vec4> gltf = reference_tangents(unit_quad(false));
    const std::vector<vec4> v_up = reference_tangents(unit_quad(true));
    ASSERT_EQ(gltf.size(), 6u);
    ASSERT_EQ(v_up.size(), 6u);
    for (size_t c = 0; c < 6; ++c) {
        EXPECT_LT(test::angle_degrees(vec3(gltf[c]), vec3(1, 0, 0)), 1e-4) << c;
        EXPECT_EQ(gltf[c].w, -1.0f) << "corner " << c << ": the reference on v-down uvs";
        EXPECT_LT(test::angle_degrees(vec3(v_up[c]), vec3(1, 0, 0)), 1e-4) << c;
        EXPECT_EQ(v_up[c].w, 1.0f) << "corner " << c << ": the reference on v-up uvs";
    }
}

// Every triangle corner of every primitive of the shared Khronos models.
class OracleAsset : public testing::TestWithParam<const char*> {};

TEST_P(OracleAsset, TangentsEqualReference) {
    const std::string name = GetParam();
    const fs::path path =
        fs::path(RELIEF_SHARED_DIR) / "data/gltf" / name / "glTF" / (name + ".gltf");
    if (!fs::exists(path))
        GTEST_SKIP() << "shared sample model not found: " << path.string()
                     << " (RELIEF_SHARED_DIR = " RELIEF_SHARED_DIR ")";
    const std::vector<TangentMesh> meshes = test::read_gltf_meshes(path.string());
    ASSERT_FALSE(meshes.empty()) << path << " has no primitive with NORMAL and TEXCOORD_0";
    for (const TangentMesh& mesh : meshes) {
        const std::vector<vec4> reference = reference_tangents(mesh);
        if (reference.empty()) return;
        expect_agreement(mesh, reference);
    }
}

INSTANTIATE_TEST_SUITE_P(SharedModels, OracleAsset,
                         testing::Values("NormalTangentMirrorTest", "NormalTangentTest",
                                         "TextureCoordinateTest", "TwoSidedPlane"));

// Procedural meshes, each in three index layouts (as built, scrambled with duplicated
// vertices, unindexed), all against one run of the reference on the corners.
struct Procedural {
    const char* name;
    TangentMesh (*make)();
};
// Names the parameter in test output and ctest's test names (not its bytes).
void PrintTo(const Procedural& p, std::ostream* os) { *os << p.name; }

TangentMesh relief_sphere() {
    const Mesh s = make_uv_sphere(1.5f, 24);
    return {"relief uv sphere", s.positions, s.normals, s.uvs[0], {}, s.indices};
}
TangentMesh relief_cube() {
    const Mesh s = make_cube(2.0f, 3);
    return {"relief cube", s.positions, s.normals, s.uvs[0], {}, s.indices};
}

const Procedural kProcedural[] = {
    {"mirrored_grid", [] { return test::make_mirrored_grid(12, 10); }},
    {"rotated_islands", [] { return test::make_rotated_islands(5); }},
    {"zero_uv_area", [] { return test::make_zero_uv_area_grid(12); }},
    {"degenerate_positions", [] { return test::make_degenerate_position_grid(10); }},
    {"seam_sphere", [] { return test::make_seam_sphere(32, 16); }},
    {"fins", [] { return test::make_fins(); }},
    {"relief_uv_sphere", relief_sphere},
    {"relief_cube", relief_cube},
    {"large_grid", [] { return test::make_large_grid(100000); }},
};

class OracleProcedural : public testing::TestWithParam<Procedural> {};

TEST_P(OracleProcedural, TangentsEqualReferenceInEveryLayout) {
    const TangentMesh mesh = GetParam().make();
    const std::vector<vec4> reference = reference_tangents(mesh);
    if (reference.empty()) return;
    expect_agreement(mesh, reference);
    expect_agreement(test::scrambled(mesh, 7), reference);
    expect_agreement(test::unindexed(mesh), reference);
}

INSTANTIATE_TEST_SUITE_P(Meshes, OracleProcedural, testing::ValuesIn(kProcedural),
                         [](const testing::TestParamInfo<Procedural>& p) {
                             return std::string(p.param.name);
                         });

}  // namespace
}  // namespace relief
