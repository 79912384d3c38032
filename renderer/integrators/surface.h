// renderer/integrators/surface.h: from an Embree hit to a ready-to-shade ShadingPoint.
#pragma once

#include "renderer/integrators/camera_ray.h"
#include "renderer/shading/shading_point.h"

namespace relief {

/// Interpolates vertex attributes at `hit`, orients normals for double-sided materials,
/// computes dp/du, dp/dv and (when `differentials` is given) uv derivatives per pixel by
/// intersecting the offset rays with the tangent plane (Igehy 1999; pbrt-v4
/// SurfaceInteraction::ComputeDifferentials). Then runs the material's detail stack and builds
/// the shading frame, after `policy` has made the shading normal consistent with wo. When a
/// technique discards the hit (sp.discarded: a parallax uv border), the stack stops there and
/// the caller continues the ray past the triangle.
void make_shading_point(const Scene& scene, const Ray& ray, const CameraRay* differentials,
                        const Hit& hit, NormalPolicy policy, ShadingPoint& sp);

/// After the detail stack: records n_detail, applies `policy` and builds the BSDF frame.
void finish_shading_point(NormalPolicy policy, ShadingPoint& sp);

/// After DetailPlugin::shell_bounce moved sp to a new hit in its height field: runs the detail
/// plugins that follow the shell's technique, then finish_shading_point.
void finish_shell_hit(NormalPolicy policy, ShadingPoint& sp);

/// Applies the geometric-normal consistency policy to sp.n_shading (see NormalPolicy). Does
/// nothing when wo lies above the shading hemisphere or below the geometric surface.
void apply_normal_policy(NormalPolicy policy, ShadingPoint& sp);

}  // namespace relief
