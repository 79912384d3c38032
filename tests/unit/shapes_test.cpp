// tests/unit/shapes_test.cpp: built-in shapes: normals, winding, UVs, the glTF tangent and
// bitangent convention, closedness and convergence to the analytic area and volume.
#include "renderer/scene/shapes.h"

#include <gtest/gtest.h>

#include <functional>
#include <glm/gtc/matrix_transform.hpp>
#include <map>
#include <tuple>

#include "renderer/util/error.h"

namespace relief {
namespace {

struct NamedShape {
    std::string name;
    std::function<Mesh(int)> make;
    bool closed;
};

std::vector<NamedShape> all_shapes() {
    return {
        {"plane", [](int res) { return make_plane(2.0f, res); }, false},
        {"cube", [](int res) { return make_cube(1.5f, res); }, true},
        {"sphere", [](int res) { return make_uv_sphere(0.7f, std::max(res, 3)); }, true},
        {"cylinder", [](int res) { return make_cylinder(0.5f, 2.0f, std::max(res, 3)); }, true},
    };
}

/// dP/du and dP/dv of one triangle from its positions and uv set 0.
void triangle_derivatives(const Mesh& m, size_t tri, vec3& dpdu, vec3& dpdv) {
    const uint32_t i0 = m.indices[3 * tri], i1 = m.indices[3 * tri + 1],
                   i2 = m.indices[3 * tri + 2];
    const vec3 e1 = m.positions[i1] - m.positions[i0], e2 = m.positions[i2] - m.positions[i0];
    const vec2 d1 = m.uvs[0][i1] - m.uvs[0][i0], d2 = m.uvs[0][i2] - m.uvs[0][i0];
    const float det = d1.x * d2.y - d1.y * d2.x;
    dpdu = (e1 * d2.y - e2 * d1.y) / det;
    dpdv = (e2 * d1.x - e1 * d2.x) / det;
}

void expect_valid_mesh(const Mesh& m, const std::string& what) {
    SCOPED_TRACE(what);
    ASSERT_EQ(m.indices.size() % 3, 0u);
    ASSERT_EQ(m.normals.size(), m.positions.size());
    ASSERT_EQ(m.tangents.size(), m.positions.size());
    ASSERT_EQ(m.uvs.size(), 1u);
    ASSERT_EQ(m.uvs[0].size(), m.positions.size());
    ASSERT_GT(m.triangle_count(), 0u);
    for (uint32_t i : m.indices) ASSERT_LT(i, m.positions.size());
    for (size_t v = 0; v < m.positions.size(); ++v) {
        const vec3 n = m.world_normal(v);
        const vec4 t = m.world_tangent(v);
        ASSERT_NEAR(glm::length(n), 1.0f, 1e-5f) << "vertex " << v;
        ASSERT_NEAR(glm::length(vec3(t)), 1.0f, 1e-5f) << "vertex " << v;
        ASSERT_NEAR(glm::dot(n, vec3(t)), 0.0f, 1e-5f) << "vertex " << v;
        ASSERT_TRUE(t.w == 1.0f || t.w == -1.0f) << "vertex " << v << " w " << t.w;
    }
    for (size_t tri = 0; tri < m.triangle_count(); ++tri) {
        const uint32_t i0 = m.indices[3 * tri], i1 = m.indices[3 * tri + 1],
                       i2 = m.indices[3 * tri + 2];
        const vec3 face =
            glm::cross(m.positions[i1] - m.positions[i0], m.positions[i2] - m.positions[i0]);
        ASSERT_GT(glm::length(face), 0.0f) << "degenerate triangle " << tri;
        vec3 dpdu, dpdv;
        triangle_derivatives(m, tri, dpdu, dpdv);
        ASSERT_TRUE(std::isfinite(dpdu.x) && std::isfinite(dpdv.x)) << "triangle " << tri;
        for (uint32_t i : {i0, i1, i2}) {
            const vec3 n = m.world_normal(i);
            const vec4 t = m.world_tangent(i);
            // Front side: the winding agrees with the vertex normals.
            ASSERT_GT(glm::dot(face, n), 0.0f) << "triangle " << tri << " vertex " << i;
            // glTF: the tangent follows dP/du and w * cross(n, t) follows -dP/dv.
            ASSERT_GT(glm::dot(vec3(t), dpdu), 0.0f) << "triangle " << tri << " vertex " << i;
            const vec3 bitangent = t.w * glm::cross(n, vec3(t));
            ASSERT_GT(glm::dot(bitangent, -dpdv), 0.0f) << "triangle " << tri << " vertex " << i;
        }
    }
}

/// Sum of triangle areas, and the enclosed volume by the divergence theorem (positive when
/// every triangle faces outwards).
void area_and_volume(const Mesh& m, double& area, double& volume) {
    area = volume = 0.0;
    for (size_t tri = 0; tri < m.triangle_count(); ++tri) {
        const dvec3 p0 = m.positions[m.indices[3 * tri]];
        const dvec3 p1 = m.positions[m.indices[3 * tri + 1]];
        const dvec3 p2 = m.positions[m.indices[3 * tri + 2]];
        area += 0.5 * glm::length(glm::cross(p1 - p0, p2 - p0));
        volume += glm::dot(p0, glm::cross(p1, p2)) / 6.0;
    }
}

/// Every edge, with vertices welded by position, is used exactly once in each direction: the
/// surface is closed and consistently oriented.
void expect_closed(const Mesh& m) {
    std::map<std::tuple<long, long, long>, int> ids;
    auto id_of = [&](const vec3& p) {
        const auto key =
            std::make_tuple(std::lround(p.x * 1e4), std::lround(p.y * 1e4), std::lround(p.z * 1e4));
        return ids.emplace(key, int(ids.size())).first->second;
    };
    std::map<std::pair<int, int>, int> edges;
    for (size_t tri = 0; tri < m.triangle_count(); ++tri) {
        int v[3];
        for (int k = 0; k < 3; ++k) v[k] = id_of(m.positions[m.indices[3 * tri + size_t(k)]]);
        for (int k = 0; k < 3; ++k) ++edges[{v[k], v[(k + 1) % 3]}];
    }
    for (const auto& [edge, count] : edges) {
        ASSERT_EQ(count, 1) << "edge " << edge.first << "-" << edge.second << " used " << count;
        ASSERT_EQ(edges.count({edge.second, edge.first}), 1u)
            << "edge " << edge.first << "-" << edge.second << " has no opposite";
    }
}

TEST(Shapes, EveryShapeHasUnitNormalsWindingAndGltfTangents) {
    for (const NamedShape& s : all_shapes())
        for (int res : {1, 3, 4, 7, 16})
            expect_valid_mesh(s.make(res), s.name + " resolution " + std::to_string(res));
}

TEST(Shapes, UvsStayInTheUnitSquareAndCoverIt) {
    for (const NamedShape& s : all_shapes()) {
        const Mesh m = s.make(8);
        vec2 lo(1e9f), hi(-1e9f);
        for (const vec2& uv : m.uvs[0]) {
            lo = glm::min(lo, uv);
            hi = glm::max(hi, uv);
        }
        EXPECT_FLOAT_EQ(lo.x, 0.0f) << s.name;
        EXPECT_FLOAT_EQ(lo.y, 0.0f) << s.name;
        EXPECT_FLOAT_EQ(hi.x, 1.0f) << s.name;
        EXPECT_FLOAT_EQ(hi.y, 1.0f) << s.name;
    }
}

TEST(Shapes, PlaneLiesInXzFacingUpWithVTowardsPlusZ) {
    const Mesh m = make_plane(3.0f, 4);
    EXPECT_EQ(m.positions.size(), 25u);
    EXPECT_EQ(m.triangle_count(), 32u);
    for (size_t v = 0; v < m.positions.size(); ++v) {
        EXPECT_EQ(m.positions[v].y, 0.0f);
        EXPECT_EQ(m.normals[v], vec3(0, 1, 0));
        EXPECT_EQ(m.tangents[v], vec4(1, 0, 0, 1));
        // u along +X, v along +Z, centred: uv (0,0) is the corner (-1.5, 0, -1.5).
        EXPECT_NEAR(m.positions[v].x, 3.0f * (m.uvs[0][v].x - 0.5f), 1e-6f);
        EXPECT_NEAR(m.positions[v].z, 3.0f * (m.uvs[0][v].y - 0.5f), 1e-6f);
    }
    double area, volume;
    area_and_volume(m, area, volume);
    EXPECT_NEAR(area, 9.0, 1e-5);
}

TEST(Shapes, CubeHasSixFacesOfTheRightSize) {
    const Mesh m = make_cube(2.0f, 3);
    EXPECT_EQ(m.triangle_count(), 6u * 2u * 9u);
    std::map<std::tuple<float, float, float>, int> normals;
    for (const vec3& n : m.normals) ++normals[{n.x, n.y, n.z}];
    EXPECT_EQ(normals.size(), 6u);
    for (size_t v = 0; v < m.positions.size(); ++v)
        EXPECT_NEAR(glm::dot(m.positions[v], m.normals[v]), 1.0f, 1e-6f);
    double area, volume;
    area_and_volume(m, area, volume);
    EXPECT_NEAR(area, 24.0, 1e-4);
    EXPECT_NEAR(volume, 8.0, 1e-4);
    expect_closed(m);
}

TEST(Shapes, SideFacesOfTheCubeAreUpright) {
    // On the four side faces the top of the image (v = 0) is at +Y.
    const Mesh m = make_cube(2.0f, 1);
    for (size_t v = 0; v < m.positions.size(); ++v) {
        if (std::abs(m.normals[v].y) > 0.5f) continue;
        EXPECT_NEAR(m.positions[v].y, 1.0f - 2.0f * m.uvs[0][v].y, 1e-6f);
    }
}

TEST(Shapes, ClosedShapesAreWatertightAndOutwardFacing) {
    for (const NamedShape& s : all_shapes()) {
        if (!s.closed) continue;
        SCOPED_TRACE(s.name);
        for (int res : {3, 5, 12}) {
            const Mesh m = s.make(res);
            expect_closed(m);
            double area, volume;
            area_and_volume(m, area, volume);
            EXPECT_GT(volume, 0.0) << "resolution " << res;
        }
    }
}

TEST(Shapes, SphereAreaAndVolumeConvergeToTheAnalyticValues) {
    const double r = 1.3;
    const double area_exact = 4.0 * M_PI * r * r, volume_exact = 4.0 / 3.0 * M_PI * r * r * r;
    double previous_error = 1e9;
    for (int res : {8, 16, 32, 64, 128}) {
        const Mesh m = make_uv_sphere(float(r), res);
        double area, volume;
        area_and_volume(m, area, volume);
        const double error = std::abs(area - area_exact) / area_exact;
        EXPECT_LT(area, area_exact) << "an inscribed polyhedron has less area";
        EXPECT_LT(error, previous_error) << "resolution " << res;
        previous_error = error;
        if (res == 128) {
            EXPECT_LT(error, 1e-3);
            EXPECT_NEAR(volume, volume_exact, 2e-3 * volume_exact);
        }
    }
    for (const vec3& p : make_uv_sphere(float(r), 16).positions)
        EXPECT_NEAR(glm::length(p), r, 1e-5);
}

TEST(Shapes, SphereUvsFollowLatitudeAndLongitude) {
    const Mesh m = make_uv_sphere(1.0f, 16);
    for (size_t v = 0; v < m.positions.size(); ++v) {
        const vec3 p = m.positions[v];
        const vec2 uv = m.uvs[0][v];
        // v = 0 at the north pole (+Y), 1 at the south pole.
        EXPECT_NEAR(p.y, std::cos(kPi * uv.y), 1e-5f);
        // The front of the sphere (+Z) is the middle of the image.
        if (std::abs(uv.x - 0.5f) < 1e-6f && uv.y > 0.0f && uv.y < 1.0f) {
            EXPECT_GT(p.z, 0.0f);
        }
    }
}

TEST(Shapes, CylinderAreaAndVolumeConverge) {
    const double r = 0.5, h = 2.0;
    const Mesh m = make_cylinder(float(r), float(h), 256);
    double area, volume;
    area_and_volume(m, area, volume);
    EXPECT_NEAR(area, 2.0 * M_PI * r * h + 2.0 * M_PI * r * r, 1e-3 * area);
    EXPECT_NEAR(volume, M_PI * r * r * h, 1e-3 * volume);
    for (size_t v = 0; v < m.positions.size(); ++v)
        EXPECT_LE(std::abs(m.positions[v].y), 1.0f + 1e-6f);
}

TEST(Shapes, TangentsMatchTheTriangleDerivatives) {
    // Analytic tangents agree with the direction of dP/du of the faces around them.
    for (const NamedShape& s : all_shapes()) {
        const Mesh m = s.make(32);
        for (size_t tri = 0; tri < m.triangle_count(); ++tri) {
            vec3 dpdu, dpdv;
            triangle_derivatives(m, tri, dpdu, dpdv);
            for (int k = 0; k < 3; ++k) {
                const uint32_t i = m.indices[3 * tri + size_t(k)];
                const vec3 n = m.normals[i];
                const vec3 projected = glm::normalize(dpdu - n * glm::dot(n, dpdu));
                ASSERT_GT(glm::dot(projected, vec3(m.tangents[i])), 0.97f)
                    << s.name << " triangle " << tri;
            }
        }
    }
}

TEST(Shapes, TransformKeepsConventionsUnderMirrorAndShear) {
    const mat4 mirror = glm::scale(mat4(1.0f), vec3(-1.0f, 1.0f, 1.0f));
    const mat4 skewed = glm::translate(mat4(1.0f), vec3(1, 2, 3)) *
                        glm::rotate(mat4(1.0f), 0.7f, glm::normalize(vec3(1, 1, 0))) *
                        glm::scale(mat4(1.0f), vec3(2.0f, 0.5f, -3.0f));
    for (const NamedShape& s : all_shapes()) {
        for (const mat4& xf : {mirror, skewed}) {
            Mesh m = s.make(4);
            const Mesh original = m;
            transform_mesh(m, xf);
            expect_valid_mesh(m, s.name + " transformed");
            const bool flips = glm::determinant(mat3(xf)) < 0.0f;
            EXPECT_EQ(m.handedness, flips ? -1.0f : 1.0f);
            for (size_t v = 0; v < m.positions.size(); ++v) {
                EXPECT_EQ(m.world_tangent(v).w,
                          flips ? -original.tangents[v].w : original.tangents[v].w);
                EXPECT_NEAR(
                    glm::distance(m.positions[v], vec3(xf * vec4(original.positions[v], 1))), 0.0f,
                    1e-5f);
            }
            if (s.closed) {
                double area, volume;
                area_and_volume(m, area, volume);
                EXPECT_GT(volume, 0.0) << s.name << ": still outward facing";
            }
        }
    }
}

TEST(Shapes, TransformedPlaneNormalIsPerpendicularToTheSurface) {
    Mesh m = make_plane(1.0f, 2);
    const mat4 xf = glm::rotate(mat4(1.0f), 0.4f, vec3(0, 0, 1)) *
                    glm::scale(mat4(1.0f), vec3(3.0f, 1.0f, 0.2f)) *
                    glm::rotate(mat4(1.0f), 0.9f, vec3(1, 0, 0));
    transform_mesh(m, xf);
    const vec3 e1 = m.positions[1] - m.positions[0];
    const vec3 e2 = m.positions[3] - m.positions[0];
    for (size_t v = 0; v < m.normals.size(); ++v) {
        const vec3 n = m.world_normal(v);
        EXPECT_NEAR(glm::dot(n, glm::normalize(e1)), 0.0f, 1e-5f);
        EXPECT_NEAR(glm::dot(n, glm::normalize(e2)), 0.0f, 1e-5f);
    }
}

TEST(Shapes, BadArgumentsAreInputErrors) {
    EXPECT_THROW(make_plane(0.0f, 1), InputError);
    EXPECT_THROW(make_plane(1.0f, 0), InputError);
    EXPECT_THROW(make_cube(-1.0f, 1), InputError);
    EXPECT_THROW(make_uv_sphere(1.0f, 2), InputError);
    EXPECT_THROW(make_uv_sphere(std::nanf(""), 8), InputError);
    EXPECT_THROW(make_cylinder(1.0f, 0.0f, 8), InputError);
    EXPECT_THROW(make_cylinder(1.0f, 1.0f, kMaxShapeResolution + 1), InputError);
    Mesh m = make_plane(1.0f, 1);
    EXPECT_THROW(transform_mesh(m, glm::scale(mat4(1.0f), vec3(1, 0, 1))), InputError);
}

}  // namespace
}  // namespace relief
