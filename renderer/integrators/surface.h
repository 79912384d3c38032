// renderer/integrators/surface.h: from an Embree hit to a ready-to-shade ShadingPoint.
#pragma once

#include "renderer/integrators/camera_ray.h"
#include "renderer/shading/shading_point.h"

namespace relief {

/// What make_shading_point derives from a triangle alone, not from where on it a ray hit it:
/// its corners, unit geometric normal and dp/du, dp/dv. The camera samples of a pixel mostly
/// hit one triangle, so a caller that shades many hits keeps the last triangle's setup and
/// make_shading_point reuses it when the next hit is on the same triangle. The shading point
/// is the same either way: the setup is a pure function of (scene, mesh, prim).
struct TriangleSetup {
    const Scene* scene = nullptr;  ///< null: nothing cached yet
    uint32_t mesh_index = 0, prim = 0;
    const Mesh* mesh = nullptr;
    glm::uvec3 tri{0};
    vec3 p0{0.0f}, p1{0.0f}, p2{0.0f};
    vec3 ng{0.0f};  ///< unit cross(p1 - p0, p2 - p0); (0, 1, 0) on a degenerate triangle
    vec3 dpdu{0.0f}, dpdv{0.0f};  ///< of uv set 0, when uv_ok
    bool uv_ok = false;           ///< uv set 0 spans the triangle

    bool holds(const Scene& s, const Hit& hit) const {
        return scene == &s && mesh_index == hit.mesh && prim == hit.prim;
    }
};

/// Interpolates vertex attributes at `hit`, orients normals for double-sided materials,
/// computes dp/du, dp/dv and (when `differentials` is given) uv derivatives per pixel by
/// intersecting the offset rays with the tangent plane (Igehy 1999; pbrt-v4
/// SurfaceInteraction::ComputeDifferentials). Then runs the material's detail stack and builds
/// the shading frame, after `policy` has made the shading normal consistent with wo. When a
/// technique discards the hit (sp.discarded: a parallax uv border), the stack stops there and
/// the caller continues the ray past the triangle. `cache`, when given, is the setup of the
/// last triangle shaded with it: reused when `hit` is on the same triangle, replaced otherwise.
void make_shading_point(const Scene& scene, const Ray& ray, const CameraRay* differentials,
                        const Hit& hit, NormalPolicy policy, ShadingPoint& sp,
                        TriangleSetup* cache = nullptr);

/// make_shading_point up to and including the detail stack, without finish_shading_point:
/// a caller shading several hits finishes them in a second loop, so that the long chains of
/// dependent divisions and square roots of neighbouring hits overlap.
void interpolate_shading_point(const Scene& scene, const Ray& ray, const CameraRay* differentials,
                               const Hit& hit, ShadingPoint& sp, TriangleSetup* cache = nullptr);

/// After the detail stack: records n_detail, applies `policy` and builds the BSDF frame.
void finish_shading_point(NormalPolicy policy, ShadingPoint& sp);

/// After DetailPlugin::shell_bounce moved sp to a new hit in its height field: runs the detail
/// plugins that follow the shell's technique, then finish_shading_point.
void finish_shell_hit(NormalPolicy policy, ShadingPoint& sp);

/// Cycles' valid-reflection fix (Blender 3.4's ensure_valid_reflection, the `bend` policy): the
/// unit normal n' closest to the unit normal n, in the plane of n and the unit geometric normal
/// ng, that reflects wo (unit, above the surface) at least q above the geometric surface; n itself
/// when it does already and faces wo, ng when no normal of that plane does.
vec3 lift_reflection(const vec3& ng, const vec3& wo, const vec3& n, float q);

/// Where shadow rays leave a hit on a smooth-shaded triangle with `terminator_offset` (Hanika
/// 2021): sp.p lifted onto the surface its corners' vertex normals describe
/// (lift_to_vertex_normals), on the side of the hit's normals; sp.p itself on meshes without
/// vertex normals and on Embree-displaced ones.
vec3 shadow_origin_on_vertex_normals(const ShadingPoint& sp);

/// Applies the geometric-normal consistency policy to sp.n_shading (see NormalPolicy). Does
/// nothing when wo lies above the shading hemisphere or below the geometric surface.
void apply_normal_policy(NormalPolicy policy, ShadingPoint& sp);

}  // namespace relief
