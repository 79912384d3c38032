// renderer/integrators/surface.cpp
#include "renderer/integrators/surface.h"

#include <algorithm>

#include "renderer/shading/plugin.h"
#include "renderer/shading/terminator.h"

namespace relief {

vec3 lift_reflection(const vec3& ng, const vec3& wo, const vec3& n, float q) {
    const float wo_z = glm::dot(wo, ng);
    // High enough already, and facing the viewer: the reflection about n is the one about -n,
    // so a normal turned into the surface (a normal-map texel with z < 0) can pass the height
    // test while wo lies below its hemisphere, where a BSDF reflects nothing. Blender 3.4 keeps
    // such a normal; Relief bends it like any other.
    const float cos_on = glm::dot(wo, n);
    if (cos_on > 0.0f && 2.0f * cos_on * glm::dot(n, ng) - wo_z >= q) return n;
    // The new normal lies in the plane of ng and n: n' = s x + c ng, with x the unit direction
    // of n's part along the surface and c = cos(n', ng), s = sqrt(1 - c^2). Only wo's
    // components in that plane matter: wx along x, wz along ng (wo's part across the plane
    // does not change n'.wo). The reflection's height 2 (n'.wo) c - wz = q, squared to remove
    // s, is a quadratic in c^2:
    //   4 (wx^2 + wz^2) c^4 - 4 (wx^2 + wz^2 + q wz) c^2 + (q + wz)^2 = 0.
    const vec3 along = n - glm::dot(n, ng) * ng;
    const float along_len = glm::length(along);
    if (!(along_len > 0.0f)) return ng;
    const vec3 x = along / along_len;
    const float wx = glm::dot(wo, x);
    const float a = wx * wx + wo_z * wo_z;
    const float mid = a + q * wo_z;
    // The discriminant mid^2 - a (q + wz)^2 is wx^2 (a - q^2): never negative when q <= |wo|.
    const float root = std::sqrt(std::max(0.0f, wx * wx * (a - q * q)));
    const float c2[2] = {0.5f * (mid + root) / a, 0.5f * (mid - root) / a};
    // s^2 = 1 - c^2 from its own formula: no cancellation when c is close to 1.
    const float s2[2] = {0.5f * (a - q * wo_z - root) / a, 0.5f * (a - q * wo_z + root) / a};
    // Squaring admits a root per sign of s, and c^2 outside (0, 1] is no normal of the upper
    // hemisphere. Of the admissible roots the one whose reflection lies at q is the solution;
    // the other one reflects at some other height (the mirror image of the solution reflects
    // at q). Blender 3.4 takes the lower reflection of the two when both are above the
    // surface, which for 0.26 % of the normals it bends (random normals tilted up to 86 degrees,
    // random views) is the wrong root (a reflection
    // lower than q, or a normal turned away from ng); Relief takes the one closest to q.
    bool ok[2];
    vec2 sc[2];   // (s, c) of each root
    float up[2];  // its reflection's height
    for (int k = 0; k < 2; ++k) {
        ok[k] = c2[k] > 1e-5f && c2[k] <= 1.0f + 1e-5f;
        const float c = std::sqrt(std::clamp(c2[k], 0.0f, 1.0f));
        sc[k] = vec2(std::sqrt(std::clamp(s2[k], 0.0f, 1.0f)), c);
        up[k] = 2.0f * (sc[k].x * wx + c * wo_z) * c - wo_z;
    }
    int pick;
    if (ok[0] && ok[1]) {
        pick = std::abs(up[0] - q) <= std::abs(up[1] - q) ? 0 : 1;
    } else if (ok[0] || ok[1]) {
        pick = ok[0] ? 0 : 1;
    } else {
        return ng;  // nothing admissible (e.g. n deep in the wrong hemisphere)
    }
    return sc[pick].x * x + sc[pick].y * ng;
}

vec3 shadow_origin_on_vertex_normals(const ShadingPoint& sp) {
    const Mesh& mesh = *sp.mesh;
    if (mesh.normals.empty() || mesh.subdiv) return sp.p;
    const glm::uvec3 tri = mesh.triangle(sp.prim);
    const vec3 corners[3] = {mesh.positions[tri.x], mesh.positions[tri.y], mesh.positions[tri.z]};
    const float side = sp.flipped ? -1.0f : 1.0f;
    const vec3 normals[3] = {side * mesh.world_normal(tri.x), side * mesh.world_normal(tri.y),
                             side * mesh.world_normal(tri.z)};
    const float b[3] = {1.0f - sp.barycentric.x - sp.barycentric.y, sp.barycentric.x,
                        sp.barycentric.y};
    return lift_to_vertex_normals(sp.p, corners, normals, b);
}

void apply_normal_policy(NormalPolicy policy, ShadingPoint& sp) {
    const vec3 ng = sp.n_geometric;
    const float cos_og = glm::dot(sp.wo, ng);
    if (policy == NormalPolicy::Leave || !(cos_og > 0.0f)) return;
    constexpr float kMinCos = 1e-4f;  // wo must lie this far above the shading horizon
    if (policy == NormalPolicy::Flip) {
        if (glm::dot(sp.wo, sp.n_shading) >= kMinCos) return;
        const float len = glm::length(sp.n_smooth);
        const vec3 n0 = len > 0.0f ? sp.n_smooth / len : ng;
        // Mirror the tangential part: (x, y, z) -> (-x, -y, z) in the unperturbed frame.
        const vec3 flipped = 2.0f * glm::dot(sp.n_shading, n0) * n0 - sp.n_shading;
        sp.n_shading = glm::dot(sp.wo, flipped) >= kMinCos ? glm::normalize(flipped) : ng;
        return;
    }
    // Bend: Cycles' valid-reflection fix, with its threshold.
    sp.n_shading = lift_reflection(ng, sp.wo, sp.n_shading, std::min(0.9f * cos_og, 0.01f));
}

namespace {

/// The triangle's part of make_shading_point (TriangleSetup).
void setup_triangle(const Scene& scene, const Hit& hit, TriangleSetup& t) {
    t.scene = &scene;
    t.mesh_index = hit.mesh;
    t.prim = hit.prim;
    const Mesh& mesh = scene.meshes[hit.mesh];
    t.mesh = &mesh;
    t.tri = mesh.triangle(hit.prim);
    t.p0 = mesh.positions[t.tri.x];
    t.p1 = mesh.positions[t.tri.y];
    t.p2 = mesh.positions[t.tri.z];
    const vec3 e1 = t.p1 - t.p0, e2 = t.p2 - t.p0;
    const vec3 ng = glm::cross(e1, e2);
    const float ng_len = glm::length(ng);
    t.ng = ng_len > 0.0f ? ng / ng_len : vec3(0, 1, 0);

    // dp/du and dp/dv of uv set 0 (pbrt-v4 Triangle::InteractionFromIntersection).
    t.dpdu = vec3(0.0f);
    t.dpdv = vec3(0.0f);
    t.uv_ok = false;
    if (!mesh.uvs.empty()) {
        const auto& uv = mesh.uvs[0];
        const vec2 duv02 = uv[t.tri.x] - uv[t.tri.z], duv12 = uv[t.tri.y] - uv[t.tri.z];
        const vec3 dp02 = t.p0 - t.p2, dp12 = t.p1 - t.p2;
        const float det = duv02.x * duv12.y - duv02.y * duv12.x;
        if (std::abs(det) > 1e-12f) {
            const float inv = 1.0f / det;
            t.dpdu = (duv12.y * dp02 - duv02.y * dp12) * inv;
            t.dpdv = (duv02.x * dp12 - duv12.x * dp02) * inv;
            t.uv_ok = glm::dot(glm::cross(t.dpdu, t.dpdv), glm::cross(t.dpdu, t.dpdv)) > 0.0f;
        }
    }
}

}  // namespace

void make_shading_point(const Scene& scene, const Ray& ray, const CameraRay* differentials,
                        const Hit& hit, NormalPolicy policy, ShadingPoint& sp,
                        TriangleSetup* cache) {
    interpolate_shading_point(scene, ray, differentials, hit, sp, cache);
    if (!sp.discarded) finish_shading_point(policy, sp);
}

void interpolate_shading_point(const Scene& scene, const Ray& ray, const CameraRay* differentials,
                               const Hit& hit, ShadingPoint& sp, TriangleSetup* cache) {
    TriangleSetup local;
    TriangleSetup& t = cache ? *cache : local;
    if (!cache || !t.holds(scene, hit)) setup_triangle(scene, hit, t);
    const Mesh& mesh = *t.mesh;
    const uint32_t i0 = t.tri.x, i1 = t.tri.y, i2 = t.tri.z;
    const float b1 = hit.barycentric.x, b2 = hit.barycentric.y, b0 = 1.0f - b1 - b2;

    sp.mesh = &mesh;
    sp.material = &scene.materials[size_t(mesh.material)];
    sp.textures = scene.textures.get();
    sp.prim = hit.prim;
    sp.barycentric = hit.barycentric;
    const vec3& p0 = t.p0;
    const vec3& p1 = t.p1;
    const vec3& p2 = t.p2;
    // Barycentric interpolation is more precise than origin + t * dir far from the origin.
    sp.p = b0 * p0 + b1 * p1 + b2 * p2;
    sp.wo = -glm::normalize(ray.dir);

    vec3 ng = t.ng;
    sp.back_face = glm::dot(ng, sp.wo) < 0.0f;

    sp.n_object = mesh.normals.empty()
                      ? glm::transpose(mesh.object_to_world) * ng
                      : b0 * mesh.normals[i0] + b1 * mesh.normals[i1] + b2 * mesh.normals[i2];
    sp.n_smooth = mesh.normals.empty() ? ng : mesh.normal_to_world * sp.n_object;
    if (mesh.tangents.empty()) {
        sp.t_object = sp.tangent = vec4(0.0f);
    } else {
        // w is constant per triangle (glTF: corners SHOULD agree; corner 0 decides otherwise).
        const float w = mesh.tangents[i0].w < 0.0f ? -1.0f : 1.0f;
        const vec3 tg = b0 * vec3(mesh.tangents[i0]) + b1 * vec3(mesh.tangents[i1]) +
                        b2 * vec3(mesh.tangents[i2]);
        sp.t_object = vec4(tg, w);
        sp.tangent = vec4(mesh.object_to_world * tg, w * mesh.handedness);
    }

    sp.uv_count = int(std::min<size_t>(mesh.uvs.size(), kMaxUvSets));
    for (int s = 0; s < sp.uv_count; ++s) {
        const auto& uv = mesh.uvs[size_t(s)];
        sp.uv[s] = b0 * uv[i0] + b1 * uv[i1] + b2 * uv[i2];
    }
    if (sp.uv_count == 0) sp.uv[0] = vec2(b1, b2);
    sp.vertex_color = mesh.colors.empty()
                          ? vec4(1.0f)
                          : b0 * mesh.colors[i0] + b1 * mesh.colors[i1] + b2 * mesh.colors[i2];

    sp.dpdu = t.dpdu;
    sp.dpdv = t.dpdv;
    const bool uv_ok = t.uv_ok;
    if (hit.patch) {
        // Embree's displaced subdivision surface (Mesh::subdiv): prim is the base triangle, the
        // point is on the displaced micro-facet with its normal, and the base surface's uv and
        // smooth normal were interpolated there by the Accel.
        sp.p = ray.origin + hit.t * ray.dir;
        const float len = glm::length(hit.n_geometric);
        if (len > 0.0f) ng = hit.n_geometric / len;
        sp.back_face = glm::dot(ng, sp.wo) < 0.0f;
        sp.n_object = sp.n_smooth = hit.patch_normal;
        sp.t_object = sp.tangent = vec4(0.0f);
        sp.uv_count = 1;
        sp.uv[0] = hit.patch_uv;
    }
    if (!uv_ok) {
        const Frame f = Frame::from_z(ng);
        sp.dpdu = f.x;
        sp.dpdv = f.y;
    }

    // Ray differentials: intersect the offset rays with the tangent plane at p.
    sp.dpdx = sp.dpdy = vec3(0.0f);
    sp.pixel_width = 0.0f;
    for (int s = 0; s < kMaxUvSets; ++s) sp.duv_dx[s] = sp.duv_dy[s] = vec2(0.0f);
    // Only what reads textures uses them: the BSDF's lookups and every detail technique.
    if (differentials && (!sp.material->detail.empty() || sp.material->bsdf->reads_textures())) {
        const vec3& o = ray.origin;
        sp.pixel_width = differentials->spread * glm::length(sp.p - o);
        const float d = glm::dot(ng, sp.p);
        const float den_x = glm::dot(ng, differentials->dir_dx);
        const float den_y = glm::dot(ng, differentials->dir_dy);
        if (differentials->footprint && std::abs(den_x) > 1e-12f && std::abs(den_y) > 1e-12f) {
            const float tx = (d - glm::dot(ng, o)) / den_x;
            const float ty = (d - glm::dot(ng, o)) / den_y;
            if (std::isfinite(tx) && std::isfinite(ty)) {
                sp.dpdx = o + tx * differentials->dir_dx - sp.p;
                sp.dpdy = o + ty * differentials->dir_dy - sp.p;
            }
        }
        // Per uv set: the chain rule through that set's own dp/du, dp/dv.
        for (int s = 0; s < sp.uv_count; ++s) {
            vec3 dpdu = sp.dpdu, dpdv = sp.dpdv;
            if (s > 0) {
                const auto& uv = mesh.uvs[size_t(s)];
                const vec2 duv02 = uv[i0] - uv[i2], duv12 = uv[i1] - uv[i2];
                const float det = duv02.x * duv12.y - duv02.y * duv12.x;
                if (!(std::abs(det) > 1e-12f)) continue;
                const float inv = 1.0f / det;
                dpdu = (duv12.y * (p0 - p2) - duv02.y * (p1 - p2)) * inv;
                dpdv = (duv02.x * (p1 - p2) - duv12.x * (p0 - p2)) * inv;
            }
            sp.duv_dx[s] = solve_uv_differential(dpdu, dpdv, sp.dpdx);
            sp.duv_dy[s] = solve_uv_differential(dpdu, dpdv, sp.dpdy);
        }
    }

    // Orientation: on double-sided materials a back-face hit sees the surface from its back,
    // so the normals are reversed (glTF 2.0, "double-sided"); the detail stack then works on
    // the flipped frame and the final normal is the reversed one.
    sp.n_geometric = ng;
    sp.flipped = sp.back_face && sp.material->double_sided;
    if (sp.flipped) {
        sp.n_geometric = -ng;
        sp.n_smooth = -sp.n_smooth;
    }
    const float ns_len = glm::length(sp.n_smooth);
    sp.n_shading = ns_len > 0.0f ? sp.n_smooth / ns_len : sp.n_geometric;
    sp.depth_offset = 0.0f;
    sp.normal_variance = 0.0f;
    sp.discarded = false;
    sp.shell.technique = nullptr;

    for (const auto& detail : sp.material->detail) {
        detail->apply(sp);
        if (sp.discarded) return;
    }
}

void finish_shading_point(NormalPolicy policy, ShadingPoint& sp) {
    sp.n_detail = sp.n_shading;
    sp.facet_normal = vec3(0, 0, 1);
    if (policy == NormalPolicy::Microfacet) {
        // The frame is the unperturbed normal's (the smooth one, or the geometric one where the
        // viewer is below the smooth one); the mapped normal is a facet in it.
        const float len = glm::length(sp.n_smooth);
        vec3 base = len > 0.0f ? sp.n_smooth / len : sp.n_geometric;
        if (!(glm::dot(base, sp.wo) > 0.0f)) base = sp.n_geometric;
        const vec3 mapped = sp.n_shading;
        sp.n_shading = base;
        sp.build_frame();
        if (glm::dot(mapped, base) < 1.0f - 1e-7f) sp.facet_normal = sp.frame.to_local(mapped);
        return;
    }
    apply_normal_policy(policy, sp);
    sp.build_frame();
}

void finish_shell_hit(NormalPolicy policy, ShadingPoint& sp) {
    // The plugins after the shell's technique read the moved uv (e.g. a normal map).
    const auto& stack = sp.material->detail;
    auto it = std::find_if(stack.begin(), stack.end(),
                           [&](const auto& d) { return d.get() == sp.shell.technique; });
    if (it != stack.end())
        for (++it; it != stack.end(); ++it) (*it)->apply(sp);
    finish_shading_point(policy, sp);
}

}  // namespace relief
