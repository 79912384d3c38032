// renderer/integrators/raster.cpp: what a game engine's fragment shader shows, and AOVs only.
#include "renderer/integrators/integrator.h"
#include "renderer/integrators/surface.h"
#include "renderer/shading/plugin.h"

namespace relief {

namespace {

/// Shades the camera ray's first hit; false when it escapes.
bool primary_hit(const IntegratorContext& ctx, const CameraRay& camera_ray, uint32_t sample_key,
                 ThreadState& ts, ShadingPoint& sp, BsdfInstance& bsdf, SampleRecord& out) {
    Hit hit;
    if (!find_shading_point(ctx, camera_ray.ray, &camera_ray, sample_key, ts, hit, sp))
        return false;
    sp.material->bsdf->setup(sp, bsdf);
    record_aovs(sp, hit.t * glm::length(camera_ray.ray.dir), bsdf.albedo, out);
    return true;
}

}  // namespace

void trace_raster(const IntegratorContext& ctx, const CameraRay& camera_ray, uint32_t sample_key,
                  ThreadState& ts, SampleRecord& out) {
    ShadingPoint sp;
    BsdfInstance bsdf;
    if (!primary_hit(ctx, camera_ray, sample_key, ts, sp, bsdf, out)) return;
    // The seed article's shader: diffuse = max(dot(N, L), 0); colour = albedo * (diff * 0.8 +
    // 0.2). Light colour, intensity, distance and shadows are ignored on purpose. Every point
    // and directional light adds its diffuse term; with none, a headlight at the camera.
    float diffuse = 0.0f;
    bool any = false;
    for (const Light& l : ctx.lights.lights()) {
        vec3 to_light;
        if (l.type == LightType::Directional)
            to_light = -glm::normalize(l.direction);
        else if (l.type == LightType::Point || l.type == LightType::Spot)
            to_light = glm::normalize(l.position - sp.p);
        else
            continue;
        diffuse += std::max(glm::dot(sp.n_shading, to_light), 0.0f);
        any = true;
    }
    if (!any) diffuse = std::max(glm::dot(sp.n_shading, sp.wo), 0.0f);
    // The ambient term is dimmed by a material's baked occlusion (glTF occlusionTexture), as in
    // a game engine; without one it is 1 and this is the article's expression exactly.
    out.radiance = bsdf.albedo * (diffuse * 0.8f + 0.2f * sp.material->bsdf->ambient_occlusion(sp));
}

void trace_aov(const IntegratorContext& ctx, const CameraRay& camera_ray, uint32_t sample_key,
               ThreadState& ts, SampleRecord& out) {
    ShadingPoint sp;
    BsdfInstance bsdf;
    primary_hit(ctx, camera_ray, sample_key, ts, sp, bsdf, out);
    out.radiance = Color(0.0f);
}

}  // namespace relief
