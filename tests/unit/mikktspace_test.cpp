// tests/unit/mikktspace_test.cpp: Relief's MikkTSpace (renderer/scene/mikktspace.h) without
// the reference: glTF's sign convention on a flat quad, mirroring, independence of the index
// layout, the angular threshold, degenerate and invalid input, weld_tangents, and the
// agreement with the tangents Blender exported into NormalTangentMirrorTest. The comparison
// with the reference implementation itself is in tests/oracle.
#include "renderer/scene/mikktspace.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <limits>

#include "tests/common/tangent_meshes.h"

namespace relief {
namespace {

namespace fs = std::filesystem;
using test::TangentMesh;

// A unit quad in the xy plane facing +z, image upright: u along +x, glTF v = 0 at the top
// (+y). `mirror_u` flips the image left-right.
TangentMesh quad(bool mirror_u) {
    TangentMesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    m.normals.assign(4, vec3(0, 0, 1));
    for (const vec3& p : m.positions) m.uvs.push_back(vec2(mirror_u ? 1 - p.x : p.x, 1 - p.y));
    m.indices = {0, 1, 2, 0, 2, 3};
    return m;
}

void expect_near(const vec3& a, const vec3& b, const std::string& what) {
    EXPECT_LT(glm::length(a - b), 1e-6f) << what << ": (" << a.x << ", " << a.y << ", " << a.z
                                         << ") vs (" << b.x << ", " << b.y << ", " << b.z << ")";
}

TEST(Mikktspace, FlatQuadWithGltfUvsHasPositiveSignAndBitangentUpTheImage) {
    const TangentMesh m = quad(false);
    const std::vector<CornerTangent> t = mikktspace_tangents(m.input());
    ASSERT_EQ(t.size(), 6u);
    // dP/dv points down the image (glTF v grows downwards), so B = -dP/dv = +y.
    const vec3 dp_dv(0, -1, 0);
    for (size_t c = 0; c < t.size(); ++c) {
        const std::string corner = "corner " + std::to_string(c);
        expect_near(t[c].tangent, vec3(1, 0, 0), corner + " tangent");
        EXPECT_EQ(t[c].sign, 1.0f) << corner;
        expect_near(t[c].sign * glm::cross(m.normals[0], t[c].tangent), -dp_dv, corner + " B");
        expect_near(t[c].bitangent, -dp_dv, corner + " bitangent");
        EXPECT_NEAR(t[c].mag_s, 1.0f, 1e-6f) << corner;
        EXPECT_NEAR(t[c].mag_t, 1.0f, 1e-6f) << corner;
    }
}

TEST(Mikktspace, MirroredUvsGiveNegativeSign) {
    const TangentMesh m = quad(true);
    const std::vector<CornerTangent> t = mikktspace_tangents(m.input());
    for (size_t c = 0; c < t.size(); ++c) {
        expect_near(t[c].tangent, vec3(-1, 0, 0), "tangent (dP/du) of corner " + std::to_string(c));
        EXPECT_EQ(t[c].sign, -1.0f) << "corner " << c;
        // The image's up direction is still +y: B = sign * cross(n, t) = -dP/dv.
        expect_near(t[c].sign * glm::cross(m.normals[0], t[c].tangent), vec3(0, 1, 0),
                    "B of corner " + std::to_string(c));
    }
}

TEST(Mikktspace, MagnitudesAreLengthsPerUvUnit) {
    TangentMesh m = quad(false);
    for (vec3& p : m.positions) p *= vec3(3.0f, 0.5f, 1.0f);
    const std::vector<CornerTangent> t = mikktspace_tangents(m.input());
    for (const CornerTangent& c : t) {
        EXPECT_NEAR(c.mag_s, 3.0f, 1e-5f);
        EXPECT_NEAR(c.mag_t, 0.5f, 1e-5f);
    }
}

bool bit_equal(const std::vector<CornerTangent>& a, const std::vector<CornerTangent>& b) {
    if (a.size() != b.size()) return false;
    for (size_t c = 0; c < a.size(); ++c) {
        if (std::memcmp(&a[c].tangent, &b[c].tangent, sizeof(vec3)) != 0 ||
            a[c].sign != b[c].sign || std::memcmp(&a[c].bitangent, &b[c].bitangent, sizeof(vec3)))
            return false;
    }
    return true;
}

// Welding makes the result a function of the corners only: the same triangles indexed,
// unindexed or scrambled with duplicated vertices get bit-identical tangents.
TEST(Mikktspace, IndexLayoutDoesNotChangeTheTangents) {
    for (const TangentMesh& mesh :
         {test::make_mirrored_grid(8, 6), test::make_zero_uv_area_grid(10),
          test::make_degenerate_position_grid(7), test::make_seam_sphere(12, 6),
          test::make_rotated_islands(3), test::make_fins()}) {
        const std::vector<CornerTangent> indexed = mikktspace_tangents(mesh.input());
        EXPECT_TRUE(bit_equal(indexed, mikktspace_tangents(test::unindexed(mesh).input())))
            << mesh.name << ": unindexed";
        for (uint32_t seed : {1u, 2u, 3u}) {
            const TangentMesh s = test::scrambled(mesh, seed);
            EXPECT_TRUE(bit_equal(indexed, mikktspace_tangents(s.input()))) << s.name;
        }
    }
}

// Where mirrored and unmirrored triangles meet at one welded vertex (the fold lines of the
// mirrored grid), the vertex splits by handedness: its corners get both signs.
TEST(Mikktspace, HandednessSplitsAVertex) {
    const TangentMesh m = test::make_mirrored_grid(8, 6);
    const std::vector<CornerTangent> t = mikktspace_tangents(m.input());
    std::vector<int> signs(m.positions.size(), 0);  // bit 1: +1 seen, bit 2: -1 seen
    for (size_t c = 0; c < t.size(); ++c) signs[m.indices[c]] |= t[c].sign > 0 ? 1 : 2;
    const vec3 centre = m.positions[size_t(3 * 9 + 4)];  // x = 0.5, y = 0.5
    ASSERT_NEAR(centre.x, 0.5f, 1e-6f);
    ASSERT_NEAR(centre.y, 0.5f, 1e-6f);
    EXPECT_EQ(signs[size_t(3 * 9 + 4)], 3);
    // The island at the origin has v growing along +y, so seen from +z its image is upside
    // down (glTF's v points down the image): mirrored, sign -1.
    EXPECT_EQ(signs[0], 2);
}

// Two triangles around vertex O with dP/du 63.4 degrees apart: averaged at 180 degrees (the
// default), kept apart by a 30 degree threshold.
TEST(Mikktspace, AngularThresholdSplitsSubgroups) {
    TangentMesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}};
    m.normals.assign(4, vec3(0, 0, 1));
    // Triangle OAB maps uv = (x, y); triangle OBC maps uv = (x, 2x + y) (same at O and B).
    m.uvs = {{0, 0}, {1, 0}, {0, 1}, {-1, -2}};
    m.indices = {0, 1, 2, 0, 2, 3};
    const std::vector<CornerTangent> joined = mikktspace_tangents(m.input());
    expect_near(joined[0].tangent, joined[3].tangent, "corner O at 180 degrees");
    const std::vector<CornerTangent> split = mikktspace_tangents(m.input(), 30.0f);
    expect_near(split[0].tangent, vec3(1, 0, 0), "corner O of OAB at 30 degrees");
    expect_near(split[3].tangent, glm::normalize(vec3(1, -2, 0)), "corner O of OBC at 30 degrees");
    EXPECT_GT(test::angle_degrees(joined[0].tangent, split[0].tangent), 1.0);
}

// Every corner valid: finite, unit tangent orthogonal to the (unit) normal, sign +-1, finite
// magnitudes.
void expect_valid(const TangentMesh& mesh, const std::vector<CornerTangent>& t) {
    ASSERT_EQ(t.size(), mesh.indices.size());
    for (size_t c = 0; c < t.size(); ++c) {
        const vec3 n = mesh.normals[mesh.indices[c]];
        const CornerTangent& x = t[c];
        const std::string what = mesh.name + " corner " + std::to_string(c);
        EXPECT_NEAR(glm::length(x.tangent), 1.0f, 1e-5f) << what;
        EXPECT_NEAR(glm::length(x.bitangent), 1.0f, 1e-5f) << what;
        if (std::abs(glm::length(n) - 1.0f) < 1e-5f) {
            EXPECT_LT(std::abs(glm::dot(n, x.tangent)), 1e-5f) << what;
        }
        EXPECT_TRUE(x.sign == 1.0f || x.sign == -1.0f) << what;
        EXPECT_TRUE(std::isfinite(x.mag_s) && std::isfinite(x.mag_t)) << what;
    }
}

TEST(Mikktspace, DegenerateInputGivesValidTangents) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const vec3 tilted = glm::normalize(vec3(0.3f, -0.5f, 0.8f));
    std::vector<TangentMesh> meshes;
    // All three positions equal / two equal: no good triangle at all.
    meshes.push_back({"all degenerate",
                      {{1, 2, 3}, {1, 2, 3}, {4, 5, 6}},
                      {tilted, tilted, tilted},
                      {{0, 0}, {1, 0}, {0, 1}},
                      {},
                      {0, 1, 2, 0, 0, 0, 2, 2, 1}});
    // Zero uv area everywhere (repeated and collinear uvs), tilted normal, and x along it.
    meshes.push_back({"zero uv area",
                      {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}},
                      {tilted, tilted, vec3(1, 0, 0), vec3(1, 0, 0)},
                      {{0.5f, 0.5f}, {0.5f, 0.5f}, {0.5f, 0.5f}, {1, 1}},
                      {},
                      {0, 1, 2, 1, 3, 2}});
    // Collinear positions (zero position area, distinct points).
    meshes.push_back({"collinear",
                      {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}},
                      {tilted, tilted, tilted},
                      {{0, 0}, {1, 0}, {0, 1}},
                      {},
                      {0, 1, 2}});
    // Tangents that cancel: uvs folded so that the two triangles' dP/du are opposite.
    meshes.push_back({"cancelling",
                      {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}},
                      std::vector<vec3>(4, vec3(0, 0, 1)),
                      {{0, 0}, {1, 0}, {0, 1}, {1, 0}},
                      {},
                      {0, 1, 2, 0, 3, 2}});
    // NaN attributes and a zero normal.
    meshes.push_back({"nan",
                      {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {nan, 0, 0}},
                      {vec3(0, 0, 1), vec3(0, 0, 1), vec3(0), vec3(0, 0, 1)},
                      {{0, 0}, {1, 0}, {nan, 1}, {1, 1}},
                      {},
                      {0, 1, 2, 1, 3, 2, 0, 1, 3}});
    // Huge and tiny coordinates.
    meshes.push_back({"huge",
                      {{0, 0, 0}, {1e30f, 0, 0}, {0, 1e30f, 0}},
                      std::vector<vec3>(3, vec3(0, 0, 1)),
                      {{0, 0}, {1e-30f, 0}, {0, 1e-30f}},
                      {},
                      {0, 1, 2}});
    for (const TangentMesh& m : meshes) expect_valid(m, mikktspace_tangents(m.input()));
    for (const TangentMesh& m :
         {test::make_zero_uv_area_grid(9), test::make_degenerate_position_grid(9)})
        expect_valid(m, mikktspace_tangents(m.input()));
    EXPECT_TRUE(mikktspace_tangents(TangentInput{}).empty());
}

TEST(Mikktspace, DegenerateTriangleCopiesTheSpaceOfItsWeldedVertex) {
    TangentMesh m = quad(false);
    m.indices.insert(m.indices.end(), {2, 2, 1});
    const std::vector<CornerTangent> t = mikktspace_tangents(m.input());
    expect_near(t[6].tangent, t[2].tangent, "degenerate corner at vertex 2");
    expect_near(t[8].tangent, t[1].tangent, "degenerate corner at vertex 1");
    EXPECT_EQ(t[6].sign, t[2].sign);
}

TEST(Mikktspace, BadInputThrows) {
    TangentMesh m = quad(false);
    m.indices.back() = 4;
    EXPECT_THROW(mikktspace_tangents(m.input()), std::invalid_argument);
    m = quad(false);
    m.uvs.pop_back();
    EXPECT_THROW(mikktspace_tangents(m.input()), std::invalid_argument);
    m = quad(false);
    m.indices.pop_back();
    EXPECT_THROW(mikktspace_tangents(m.input()), std::invalid_argument);
}

// weld_tangents keeps every triangle's corners pointing at a vertex of the same original
// vertex and the corner's own tangent, and copies a vertex only for a different tangent.
TEST(Mikktspace, WeldTangentsRoundTrip) {
    for (const TangentMesh& mesh : {test::make_mirrored_grid(8, 6), test::make_seam_sphere(12, 6),
                                    test::make_large_grid(2000)}) {
        const std::vector<CornerTangent> corners = mikktspace_tangents(mesh.input());
        const TangentWelding w = weld_tangents(mesh.indices, corners, mesh.positions.size());
        ASSERT_EQ(w.indices.size(), mesh.indices.size());
        ASSERT_EQ(w.vertex_of_new.size(), w.tangents.size());
        ASSERT_GE(w.vertex_of_new.size(), mesh.positions.size());
        for (size_t v = 0; v < mesh.positions.size(); ++v) EXPECT_EQ(w.vertex_of_new[v], v);
        std::vector<int> uses(w.tangents.size(), 0);
        for (size_t c = 0; c < mesh.indices.size(); ++c) {
            const uint32_t k = w.indices[c];
            ASSERT_LT(k, w.tangents.size());
            EXPECT_EQ(w.vertex_of_new[k], mesh.indices[c]) << mesh.name << " corner " << c;
            const vec4 expected(corners[c].tangent, corners[c].sign);
            EXPECT_EQ(std::memcmp(&w.tangents[k], &expected, sizeof(vec4)), 0)
                << mesh.name << " corner " << c;
            ++uses[k];
        }
        // Each copy is used, and two vertices of one original never carry the same tangent.
        for (size_t k = mesh.positions.size(); k < uses.size(); ++k) EXPECT_GT(uses[k], 0);
        for (size_t k = mesh.positions.size(); k < w.tangents.size(); ++k) {
            for (size_t j = 0; j < k; ++j) {
                if (w.vertex_of_new[j] != w.vertex_of_new[k]) continue;
                EXPECT_NE(std::memcmp(&w.tangents[j], &w.tangents[k], sizeof(vec4)), 0);
            }
        }
        // Re-running on the welded mesh gives the same tangents: welding lost nothing.
        TangentMesh welded;
        for (uint32_t v : w.vertex_of_new) {
            welded.positions.push_back(mesh.positions[v]);
            welded.normals.push_back(mesh.normals[v]);
            welded.uvs.push_back(mesh.uvs[v]);
        }
        welded.indices = w.indices;
        const std::vector<CornerTangent> again = mikktspace_tangents(welded.input());
        for (size_t c = 0; c < again.size(); ++c) {
            const vec4 t(again[c].tangent, again[c].sign);
            EXPECT_EQ(std::memcmp(&w.tangents[w.indices[c]], &t, sizeof(vec4)), 0);
        }
    }
    // The fold vertices of the mirrored grid are split; islands of one handedness each, with
    // no pole, stay as they are. (At a sphere's pole the 180-degree test drops the exactly
    // opposite triangle from each corner's subgroup, so the pole corners differ.)
    const TangentMesh grid = test::make_mirrored_grid(8, 6);
    const TangentWelding w =
        weld_tangents(grid.indices, mikktspace_tangents(grid.input()), grid.positions.size());
    EXPECT_GT(w.vertex_of_new.size(), grid.positions.size());
    const TangentMesh islands = test::make_rotated_islands(3);
    const TangentWelding wi = weld_tangents(islands.indices, mikktspace_tangents(islands.input()),
                                            islands.positions.size());
    EXPECT_EQ(wi.vertex_of_new.size(), islands.positions.size());
}

// NormalTangentMirrorTest carries the tangents Blender's MikkTSpace exported. Relief's must have
// the same sign on every corner, and the same direction up to kBlenderMaxAngle. Blender computed
// them on its own mesh, in its own float arithmetic and (Blender's MikkTSpace port) summation
// order, with normals that the exporter then wrote as floats; the file's vertices are Blender's
// welded on (position, normal, uv, tangent) by the exporter. So welding and precision differences
// are expected, not different rules: measured here, the max is 0.0029 degrees (mean 0.00017, no
// corner over 0.01) with every sign equal; the bound keeps a margin of about 3x over the
// measurement and is still 10^4 times smaller than the error of any rule change (a wrong handedness
// group or subgroup moves a tangent by degrees).
constexpr double kBlenderMaxAngle = 0.01;  // degrees

TEST(Mikktspace, MatchesBlenderTangentsOfNormalTangentMirrorTest) {
    const fs::path path = fs::path(RELIEF_SHARED_DIR) /
                          "data/gltf/NormalTangentMirrorTest/glTF/NormalTangentMirrorTest.gltf";
    if (!fs::exists(path))
        GTEST_SKIP() << "shared sample model not found: " << path.string()
                     << " (RELIEF_SHARED_DIR = " RELIEF_SHARED_DIR ")";
    const std::vector<TangentMesh> meshes = test::read_gltf_meshes(path.string());
    ASSERT_EQ(meshes.size(), 1u);
    const TangentMesh& m = meshes[0];
    ASSERT_EQ(m.tangents.size(), m.positions.size()) << "the file supplies TANGENT";
    const std::vector<CornerTangent> t = mikktspace_tangents(m.input());
    size_t sign_agree = 0, worst = 0, over_001 = 0, over_01 = 0;
    double max_angle = 0.0, sum_angle = 0.0;
    for (size_t c = 0; c < t.size(); ++c) {
        const vec4& supplied = m.tangents[m.indices[c]];
        if (t[c].sign == (supplied.w < 0.0f ? -1.0f : 1.0f)) ++sign_agree;
        const double angle = test::angle_degrees(t[c].tangent, vec3(supplied));
        sum_angle += angle;
        over_001 += angle > 0.01;
        over_01 += angle > 0.1;
        if (!(angle <= max_angle)) {
            max_angle = angle;
            worst = c;
        }
    }
    std::cout << "[ blender  ] " << m.name << ": " << t.size() << " corners, signs agree on "
              << sign_agree << ", angle max " << max_angle << " deg (corner " << worst << "), mean "
              << sum_angle / double(t.size()) << " deg, " << over_001 << " corners over 0.01 deg, "
              << over_01 << " over 0.1 deg\n";
    EXPECT_EQ(sign_agree, t.size());
    EXPECT_LE(max_angle, kBlenderMaxAngle) << "worst corner " << worst;
}

}  // namespace
}  // namespace relief
