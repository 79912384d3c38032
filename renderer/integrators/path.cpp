// renderer/integrators/path.cpp: the path tracer.
#include "renderer/integrators/integrator.h"
#include "renderer/integrators/surface.h"
#include "renderer/shading/plugin.h"

namespace relief {

bool find_surface(const IntegratorContext& ctx, Ray ray, uint32_t ray_key, ThreadState& ts,
                  Hit& hit) {
    for (int pass = 0; pass < 16; ++pass) {
        ++ts.rays;
        if (ts.record) ts.record->push_back({ray, false});
        if (!ctx.accel.intersect(ray, hit, ray_key)) return false;
        const Mesh& mesh = ctx.scene.meshes[hit.mesh];
        const bool back = glm::dot(hit.n_geometric, ray.dir) > 0.0f;
        if (!back || ctx.scene.materials[size_t(mesh.material)].double_sided) return true;
        // Culled back face: continue just beyond it (same ray, later segment).
        ray.tmin = hit.t * (1.0f + 1e-5f) + 1e-6f;
    }
    return false;
}

bool find_shading_point(const IntegratorContext& ctx, Ray ray, const CameraRay* differentials,
                        uint32_t ray_key, ThreadState& ts, Hit& hit, ShadingPoint& sp) {
    for (int pass = 0; pass < 16; ++pass) {
        if (!find_surface(ctx, ray, ray_key, ts, hit)) return false;
        make_shading_point(ctx.scene, ray, differentials, hit, ctx.settings.normal_policy, sp);
        if (!sp.discarded) return true;
        ray.tmin = hit.t * (1.0f + 1e-5f) + 1e-6f;  // no surface here: continue past it
    }
    return false;
}

bool is_occluded(const IntegratorContext& ctx, const Ray& ray, uint32_t ray_key, ThreadState& ts) {
    ++ts.shadow_rays;
    if (ts.record) ts.record->push_back({ray, true});
    return ctx.accel.occluded(ray, ray_key);
}

void record_aovs(const ShadingPoint& sp, float distance, const Color& albedo, SampleRecord& out) {
    out.coverage = 1.0f;
    out.normal = sp.n_detail;  // the technique's normal, before the consistency policy
    out.geonormal = sp.n_geometric;
    // The frame's tangent, made perpendicular to the recorded normal.
    const vec3 t = sp.frame.x - glm::dot(sp.frame.x, sp.n_detail) * sp.n_detail;
    const float t_len = glm::length(t);
    out.tangent = t_len > 1e-6f ? t / t_len : sp.frame.x;
    out.uv = sp.uv[0];
    out.depth = distance + sp.depth_offset;
    out.pom_depth = sp.depth_offset;
    out.position = sp.p;
    out.albedo = albedo;
}

void trace_path(const IntegratorContext& ctx, const CameraRay& camera_ray, PixelSampler& sampler,
                ThreadState& ts, SampleRecord& out) {
    const RenderSettings& settings = ctx.settings;
    Ray ray = camera_ray.ray;
    Color radiance(0.0f), throughput(1.0f);
    float prev_bsdf_pdf = 0.0f;
    bool prev_specular = true;  // camera rays count as specular: no MIS on what they see
    const uint32_t key = sampler.key();
    ShadingPoint sp;
    bool in_shell = false;  // sp already holds the next hit: a bounce met the same height field

    for (int depth = 0;; ++depth) {
        float distance = 0.0f;
        if (!in_shell) {
            Hit hit;
            const bool found = find_shading_point(ctx, ray, depth == 0 ? &camera_ray : nullptr,
                                                  key + uint32_t(depth), ts, hit, sp);
            const float t_surface = found ? hit.t : kInfinity;

            // Rect area lights are analytic: hit them before the surface?
            float t_light, pdf_light;
            Color le;
            if (ctx.lights.hit_area(ray.origin, ray.dir, t_surface, t_light, le, pdf_light)) {
                const float w = prev_specular ? 1.0f : power_heuristic(prev_bsdf_pdf, pdf_light);
                radiance += throughput * le * w;
                if (depth == 0) out.coverage = 0.0f;
                break;
            }
            if (!found) {
                const Color l_env = ctx.lights.escaped(glm::normalize(ray.dir), pdf_light);
                const float w = prev_specular ? 1.0f : power_heuristic(prev_bsdf_pdf, pdf_light);
                radiance += throughput * l_env * w;
                break;
            }
            distance = hit.t * glm::length(ray.dir);
        }
        in_shell = false;
        BsdfInstance bsdf;
        const BsdfPlugin& plugin = *sp.material->bsdf;
        plugin.setup(sp, bsdf);
        const vec3 wo_local = sp.frame.to_local(sp.wo);
        if (depth == 0) record_aovs(sp, distance, bsdf.albedo, out);

        // Emission is only seen by BSDF-sampled rays (emissive triangles are not light-sampled).
        radiance += throughput * plugin.emitted(bsdf, wo_local);
        if (depth >= settings.max_depth) break;  // max_depth = scattering events per path

        // The geometric normal on the viewer's side: directions below it are inside the object
        // (at a parallax point, the height field's normal there).
        const vec3 ng = glm::dot(sp.n_geometric, sp.wo) >= 0.0f ? sp.n_geometric : -sp.n_geometric;
        const DetailPlugin* shell = sp.shell.technique;

        // Next-event estimation: one sample per light (or of one picked light, see LightSet).
        for (size_t k = 0; k < ctx.lights.samples_per_point(); ++k) {
            const float u_pick = sampler.get_1d();
            const vec2 u_light = sampler.get_2d();
            LightSample ls;
            if (!ctx.lights.sample(k, sp.p, u_pick, u_light, ls) || glm::dot(ls.wi, ng) <= 0.0f)
                continue;
            const vec3 wi_local = sp.frame.to_local(ls.wi);
            const Color f = plugin.eval(bsdf, wo_local, wi_local);
            const float cos_i = std::abs(wi_local.z);
            if (is_black(f) || !(cos_i > 0.0f)) continue;
            Ray shadow;
            float visible = 1.0f;
            float distance_left = ls.distance;
            if (shell) {
                // Through the height field first (self-shadowing), then the scene from where
                // the ray leaves the relief shell, above the base triangle.
                vec3 exit;
                visible = shell->shell_transmission(sp, ls.wi, exit);
                if (!(visible > 0.0f)) continue;
                shadow.origin = offset_ray_origin(exit, sp.shell.n_triangle, ls.wi);
                distance_left -= glm::length(exit - sp.p);
                if (!(distance_left > 0.0f)) continue;  // the light lies inside the shell
            } else {
                shadow.origin = offset_ray_origin(sp.p, sp.n_geometric, ls.wi);
            }
            shadow.dir = ls.wi;
            shadow.tmax = distance_left < kInfinity ? distance_left * (1.0f - 1e-4f) : kInfinity;
            if (is_occluded(ctx, shadow, key ^ (0x5bd1e995U + uint32_t(k)), ts)) continue;
            const float w =
                ls.delta ? 1.0f : power_heuristic(ls.pdf, plugin.pdf(bsdf, wo_local, wi_local));
            radiance += throughput * f * ls.li * (cos_i * w * visible / ls.pdf);
        }

        // Continue the path by sampling the BSDF.
        const float u_lobe = sampler.get_1d();
        const vec2 u_dir = sampler.get_2d();
        const BsdfSample bs = plugin.sample(bsdf, wo_local, u_lobe, u_dir);
        if (!(bs.pdf > 0.0f) || is_black(bs.f)) break;
        const vec3 wi = sp.frame.to_world(bs.wi);
        if (glm::dot(wi, ng) <= 0.0f) break;  // below the geometric surface
        throughput *= bs.f * (std::abs(bs.wi.z) / bs.pdf);
        prev_bsdf_pdf = bs.pdf;
        prev_specular = bs.delta;

        // Russian roulette (after rr_depth bounces), survival by throughput.
        if (depth + 1 >= settings.rr_depth) {
            const float q = std::min(max_component(throughput), 0.95f);
            if (sampler.get_1d() >= q) break;
            throughput /= q;
        }
        if (shell) {
            // The bounce may meet the same height field again (inter-reflection in the relief);
            // otherwise it leaves the shell above the base triangle and traces the scene.
            vec3 exit;
            if (shell->shell_bounce(sp, wi, exit)) {
                finish_shell_hit(settings.normal_policy, sp);
                in_shell = true;
                continue;
            }
            ray.origin = offset_ray_origin(exit, sp.shell.n_triangle, wi);
        } else {
            ray.origin = offset_ray_origin(sp.p, sp.n_geometric, wi);
        }
        ray.dir = wi;
        ray.tmin = 0.0f;
        ray.tmax = kInfinity;
    }
    out.radiance = radiance;
}

}  // namespace relief
