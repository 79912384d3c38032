// tests/render/shading_point_test.cpp: make_shading_point's triangle cache (TriangleSetup)
// changes nothing.
//
// The cache holds the part of a shading point that depends only on the triangle (corners, unit
// geometric normal, dP/du and dP/dv). A shading point made with it must equal, bit for bit,
// one made from scratch: whether the cache was empty, held the same triangle or held another
// one, of this scene or of another scene with the same mesh and triangle numbers.
#include <cstring>
#include <glm/gtc/matrix_transform.hpp>
#include <random>

#include "renderer/integrators/surface.h"
#include "tests/render/render_fixture.h"

namespace relief::test {
namespace {

bool same_bits(const vec2& a, const vec2& b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool same_bits(const vec3& a, const vec3& b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool same_bits(const vec4& a, const vec4& b) { return std::memcmp(&a, &b, sizeof a) == 0; }

/// Every field make_shading_point writes, compared bit for bit.
void expect_same(const ShadingPoint& a, const ShadingPoint& b, const char* what) {
    EXPECT_TRUE(same_bits(a.p, b.p)) << what;
    EXPECT_TRUE(same_bits(a.wo, b.wo)) << what;
    EXPECT_TRUE(same_bits(a.n_geometric, b.n_geometric)) << what;
    EXPECT_TRUE(same_bits(a.n_smooth, b.n_smooth)) << what;
    EXPECT_TRUE(same_bits(a.tangent, b.tangent)) << what;
    EXPECT_TRUE(same_bits(a.n_object, b.n_object)) << what;
    EXPECT_TRUE(same_bits(a.t_object, b.t_object)) << what;
    EXPECT_TRUE(same_bits(a.dpdu, b.dpdu)) << what;
    EXPECT_TRUE(same_bits(a.dpdv, b.dpdv)) << what;
    EXPECT_TRUE(same_bits(a.dpdx, b.dpdx)) << what;
    EXPECT_TRUE(same_bits(a.dpdy, b.dpdy)) << what;
    ASSERT_EQ(a.uv_count, b.uv_count) << what;
    for (int s = 0; s < kMaxUvSets; ++s) {
        EXPECT_TRUE(same_bits(a.uv[s], b.uv[s])) << what;
        EXPECT_TRUE(same_bits(a.duv_dx[s], b.duv_dx[s])) << what;
        EXPECT_TRUE(same_bits(a.duv_dy[s], b.duv_dy[s])) << what;
    }
    EXPECT_TRUE(same_bits(a.n_shading, b.n_shading)) << what;
    EXPECT_TRUE(same_bits(a.n_detail, b.n_detail)) << what;
    EXPECT_TRUE(same_bits(a.frame.x, b.frame.x)) << what;
    EXPECT_TRUE(same_bits(a.frame.y, b.frame.y)) << what;
    EXPECT_TRUE(same_bits(a.frame.z, b.frame.z)) << what;
    EXPECT_EQ(a.back_face, b.back_face) << what;
    EXPECT_EQ(a.flipped, b.flipped) << what;
    EXPECT_EQ(a.mesh, b.mesh) << what;
    EXPECT_EQ(a.material, b.material) << what;
    EXPECT_EQ(a.prim, b.prim) << what;
}

/// A uv sphere (smooth normals, tangents, uvs) under a rotation and a scale with a negative
/// determinant, and a double-sided plane seen from both sides, with `radius`.
Scene two_shapes(float radius) {
    Scene scene = empty_scene();
    const int front = add_material(scene, "diffuse", {{"reflectance", {0.5, 0.5, 0.5}}});
    const int both = add_material(scene, "diffuse", {{"reflectance", {0.5, 0.5, 0.5}}}, true);
    Mesh sphere = make_uv_sphere(radius, 24);
    sphere.material = front;
    const mat4 m = glm::scale(glm::rotate(mat4(1.0f), 0.7f, glm::normalize(vec3(1, 2, 3))),
                              vec3(1.0f, -1.5f, 0.8f));
    for (vec3& p : sphere.positions) p = vec3(m * vec4(p, 1.0f));
    sphere.object_to_world = mat3(m);
    sphere.normal_to_world = glm::transpose(glm::inverse(mat3(m)));
    sphere.handedness = glm::determinant(mat3(m)) < 0.0f ? -1.0f : 1.0f;
    scene.meshes.push_back(sphere);
    Mesh plane = make_plane(4.0f, 3);
    plane.material = both;
    for (vec3& p : plane.positions) p.y -= 2.0f;
    scene.meshes.push_back(plane);
    return scene;
}

TEST(ShadingPoint, TriangleCacheChangesNothing) {
    const Scene scene = two_shapes(1.0f);
    const Scene other = two_shapes(1.3f);  // same mesh and triangle numbers, other corners
    const Accel accel(scene), other_accel(other);
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    TriangleSetup cache;
    int hits = 0, reused = 0, back = 0;
    for (int i = 0; i < 4000; ++i) {
        // From a random point outside, towards a random point near the shapes; every fourth
        // ray repeats the previous one slightly moved (mostly the same triangle), and every
        // tenth is shaded in the other scene with the same cache.
        const bool other_scene = i % 10 == 9;
        const Scene& s = other_scene ? other : scene;
        const Accel& a = other_scene ? other_accel : accel;
        Ray ray;
        ray.origin = 4.0f * vec3(u(rng), u(rng), u(rng));
        if (glm::length(ray.origin) < 2.0f) ray.origin *= 2.0f;
        ray.dir = glm::normalize(vec3(u(rng), u(rng) - 1.0f, u(rng)) - ray.origin);
        Hit hit;
        if (!a.intersect(ray, hit)) continue;
        for (int repeat = 0; repeat < (i % 4 == 0 ? 2 : 1); ++repeat) {
            if (repeat == 1) {
                hit.barycentric = glm::clamp(hit.barycentric * 0.9f + 0.01f, 0.0f, 1.0f);
            }
            ++hits;
            reused += cache.holds(s, hit);
            const CameraRay differentials{ray, ray.dir + vec3(1e-3f, 0.0f, 0.0f),
                                          ray.dir + vec3(0.0f, 1e-3f, 0.0f)};
            for (NormalPolicy policy : {NormalPolicy::Bend, NormalPolicy::Flip}) {
                ShadingPoint fresh, cached;
                make_shading_point(s, ray, &differentials, hit, policy, fresh);
                make_shading_point(s, ray, &differentials, hit, policy, cached, &cache);
                expect_same(fresh, cached, other_scene ? "other scene" : "scene");
                back += fresh.back_face;
            }
            if (HasFailure()) return;
        }
    }
    // The cases the test is about did occur.
    EXPECT_GT(hits, 1000);
    EXPECT_GT(reused, 300);
    EXPECT_GT(back, 100);  // the plane's back face (double-sided: flipped normals)
}

}  // namespace
}  // namespace relief::test
