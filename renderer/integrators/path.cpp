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
        make_shading_point(ctx.scene, ray, differentials, hit, ctx.settings.normal_policy, sp,
                           &ts.triangle);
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

namespace {

/// A path between its vertices: what carries over from one bounce to the next.
struct PathState {
    Ray ray;
    Color radiance{0.0f}, throughput{1.0f};
    float prev_bsdf_pdf = 0.0f;
    bool prev_specular = true;  // camera rays count as specular: no MIS on what they see
    bool in_shell = false;      // sp already holds the next hit: a bounce met the same height field
    ShadingPoint sp;

    /// Starts a new path along the camera ray `r`. Leaves `sp` as it is: it is read only after
    /// make_shading_point has filled it.
    void restart(const Ray& r) {
        ray = r;
        radiance = Color(0.0f);
        throughput = Color(1.0f);
        prev_bsdf_pdf = 0.0f;
        prev_specular = true;
        in_shell = false;
    }
};

/// A scattering vertex being shaded: the BSDF there and the directions it is evaluated with.
struct PathVertex {
    BsdfInstance bsdf;
    const BsdfPlugin* plugin = nullptr;
    vec3 wo_local{0.0f};
    vec3 ng{0.0f};  ///< the geometric normal on the viewer's side
};

/// A light sample whose contribution counts if its shadow ray is not blocked.
struct PendingLight {
    Ray shadow;
    Color contribution{0.0f};
};

/// The working memory of trace_path_packet and continue_paths, one per thread, reused from
/// packet to packet: default-constructed arrays would be cleared for every pixel (about 10 KB
/// per packet, 2-3 % of a render). Nothing in it is read before it is written for the packet:
/// PathState::restart resets a path, make_shading_point fills a ShadingPoint, fill_hit a Hit.
/// One packet uses it at a time: nothing inside trace_path_packet waits on TBB work, so a
/// worker thread cannot start another tile's packet in the middle of one.
struct PacketScratch {
    static constexpr int N = Accel::kPacketSize;
    PathState state[N];
    PathVertex v[N];
    PendingLight pending[N];
    Hit hits[N];
};

PacketScratch& packet_scratch() {
    thread_local PacketScratch scratch;
    return scratch;
}

/// Where a ray arrived (`found`: at state.sp, `hit` its Embree hit): adds what it sees of rect
/// lights and the environment. False when the path ends there.
bool arrive(const IntegratorContext& ctx, PathState& state, bool found, const Hit& hit) {
    const Ray& ray = state.ray;
    // Rect area lights are analytic emitters without a surface: the ray passes through those
    // before the surface (or the sky), as shadow rays do.
    state.radiance +=
        state.throughput * ctx.lights.area_emission(ray.origin, ray.dir, found ? hit.t : kInfinity,
                                                    state.prev_specular, state.prev_bsdf_pdf);
    if (!found) {
        float pdf_light;
        const Color l_env = ctx.lights.escaped(glm::normalize(ray.dir), pdf_light);
        const float w =
            state.prev_specular ? 1.0f : power_heuristic(state.prev_bsdf_pdf, pdf_light);
        state.radiance += state.throughput * l_env * w;
        return false;
    }
    return true;
}

/// Sets up the BSDF at state.sp, records the AOVs of the first vertex (`distance`: its
/// distance from the camera, read at depth 0 only) and adds emission. False when the path has
/// reached its maximum depth.
bool begin_vertex(const IntegratorContext& ctx, PathState& state, float distance, int depth,
                  PathVertex& v, SampleRecord& out) {
    state.in_shell = false;
    const ShadingPoint& sp = state.sp;
    v.plugin = sp.material->bsdf.get();
    v.plugin->setup(sp, v.bsdf);
    v.wo_local = sp.frame.to_local(sp.wo);
    if (depth == 0) record_aovs(sp, distance, v.bsdf.albedo, out);
    // Emission is only seen by BSDF-sampled rays (emissive triangles are not light-sampled).
    state.radiance += state.throughput * v.plugin->emitted(v.bsdf, v.wo_local);
    if (depth >= ctx.settings.max_depth) return false;  // max_depth = scattering events per path
    // The geometric normal on the viewer's side: directions below it are inside the object
    // (at a parallax point, the height field's normal there).
    v.ng = glm::dot(sp.n_geometric, sp.wo) >= 0.0f ? sp.n_geometric : -sp.n_geometric;
    return true;
}

/// Next-event estimation: the k-th light sample at the vertex. False when it contributes
/// nothing; otherwise `pending` holds the shadow ray and what passes if it is unblocked.
bool sample_light(const IntegratorContext& ctx, const PathState& state, const PathVertex& v,
                  size_t k, PixelSampler& sampler, PendingLight& pending) {
    const ShadingPoint& sp = state.sp;
    float u_pick = 0.0f;
    vec2 u_light(0.0f);
    if (ctx.lights.reads_pick(k))
        u_pick = sampler.get_1d();
    else
        sampler.skip(1);
    if (ctx.lights.reads_position(k))
        u_light = sampler.get_2d();
    else
        sampler.skip(2);
    LightSample ls;
    if (!ctx.lights.sample(k, sp.p, u_pick, u_light, ls) || glm::dot(ls.wi, v.ng) <= 0.0f)
        return false;
    const vec3 wi_local = sp.frame.to_local(ls.wi);
    const Color f = v.plugin->eval(v.bsdf, v.wo_local, wi_local);
    const float cos_i = std::abs(wi_local.z);
    if (is_black(f) || !(cos_i > 0.0f)) return false;
    Ray& shadow = pending.shadow;
    float visible = 1.0f;
    float distance_left = ls.distance;
    if (const DetailPlugin* shell = sp.shell.technique) {
        // Through the height field first (self-shadowing), then the scene from where the ray
        // leaves the relief shell, above the base triangle.
        vec3 exit;
        visible = shell->shell_transmission(sp, ls.wi, exit);
        if (!(visible > 0.0f)) return false;
        shadow.origin = offset_ray_origin(exit, sp.shell.n_triangle, ls.wi);
        distance_left -= glm::length(exit - sp.p);
        if (!(distance_left > 0.0f)) return false;  // the light lies inside the shell
    } else {
        shadow.origin = offset_ray_origin(sp.p, sp.n_geometric, ls.wi);
    }
    shadow.dir = ls.wi;
    shadow.tmin = 0.0f;
    shadow.tmax = distance_left < kInfinity ? distance_left * (1.0f - 1e-4f) : kInfinity;
    const float w =
        ls.delta ? 1.0f : power_heuristic(ls.pdf, v.plugin->pdf(v.bsdf, v.wo_local, wi_local));
    pending.contribution = state.throughput * f * ls.li * (cos_i * w * visible / ls.pdf);
    return true;
}

uint32_t shadow_key(uint32_t path_key, size_t k) { return path_key ^ (0x5bd1e995U + uint32_t(k)); }

/// Next-event estimation at the vertex with one shadow ray at a time: adds each light sample's
/// contribution when its shadow ray is unblocked.
void add_light_samples(const IntegratorContext& ctx, PathState& state, const PathVertex& v,
                       PixelSampler& sampler, ThreadState& ts) {
    for (size_t k = 0; k < ctx.lights.samples_per_point(); ++k) {
        PendingLight pending;
        if (sample_light(ctx, state, v, k, sampler, pending) &&
            !is_occluded(ctx, pending.shadow, shadow_key(sampler.key(), k), ts))
            state.radiance += pending.contribution;
    }
}

/// Continues the path by sampling the BSDF, with Russian roulette. False when the path ends;
/// otherwise state.ray is the next ray, or (state.in_shell) state.sp already the next vertex.
bool scatter(const IntegratorContext& ctx, PathState& state, const PathVertex& v, int depth,
             PixelSampler& sampler) {
    ShadingPoint& sp = state.sp;
    const float u_lobe = sampler.get_1d();
    const vec2 u_dir = sampler.get_2d();
    const BsdfSample bs = v.plugin->sample(v.bsdf, v.wo_local, u_lobe, u_dir);
    if (!(bs.pdf > 0.0f) || is_black(bs.f)) return false;
    const vec3 wi = sp.frame.to_world(bs.wi);
    if (glm::dot(wi, v.ng) <= 0.0f) return false;  // below the geometric surface
    state.throughput *= bs.f * (std::abs(bs.wi.z) / bs.pdf);
    state.prev_bsdf_pdf = bs.pdf;
    state.prev_specular = bs.delta;

    // Russian roulette (after rr_depth bounces), survival by throughput.
    if (depth + 1 >= ctx.settings.rr_depth) {
        const float q = std::min(max_component(state.throughput), 0.95f);
        if (sampler.get_1d() >= q) return false;
        state.throughput /= q;
    }
    Ray& ray = state.ray;
    if (const DetailPlugin* shell = sp.shell.technique) {
        // The bounce may meet the same height field again (inter-reflection in the relief);
        // otherwise it leaves the shell above the base triangle and traces the scene.
        vec3 exit;
        if (shell->shell_bounce(sp, wi, exit)) {
            finish_shell_hit(ctx.settings.normal_policy, sp);
            state.in_shell = true;
            return true;
        }
        ray.origin = offset_ray_origin(exit, sp.shell.n_triangle, wi);
    } else {
        ray.origin = offset_ray_origin(sp.p, sp.n_geometric, wi);
    }
    ray.dir = wi;
    ray.tmin = 0.0f;
    ray.tmax = kInfinity;
    return true;
}

/// The path from vertex `depth` on, one ray at a time: state.ray is the ray to trace (the
/// camera's, with its `differentials`, at depth 0), or state.sp the vertex (state.in_shell).
/// This is trace_path, the plain form of the algorithm: `--no-packets` renders with it, and
/// the PacketQueriesTraceTheSameImage tests hold trace_path_packet and continue_paths, which
/// do the same steps in another order, to its image.
void continue_path(const IntegratorContext& ctx, PathState& state, int depth,
                   const CameraRay* differentials, PixelSampler& sampler, ThreadState& ts,
                   SampleRecord& out) {
    const uint32_t key = sampler.key();
    for (;; ++depth) {
        float distance = 0.0f;
        if (!state.in_shell) {
            Hit hit;
            const bool found =
                find_shading_point(ctx, state.ray, depth == 0 ? differentials : nullptr,
                                   key + uint32_t(depth), ts, hit, state.sp);
            if (!arrive(ctx, state, found, hit)) break;
            distance = hit.t * glm::length(state.ray.dir);
        }
        PathVertex v;
        if (!begin_vertex(ctx, state, distance, depth, v, out)) break;
        add_light_samples(ctx, state, v, sampler, ts);
        if (!scatter(ctx, state, v, depth, sampler)) break;
    }
    out.radiance = state.radiance;
}

/// For the bench: the rays of a coherent query, marked with the packet queries the Accel makes
/// of them (RecordedRay::packet).
void record_packets(const Accel& accel, const Ray* rays, int count, bool shadow, ThreadState& ts) {
    if (!ts.record) return;
    const int width = accel.packet_width();
    for (int i = 0; i < count; ++i) {
        const int in_query = std::min(width, count - (i - i % width));
        const bool first = i % width == 0 && in_query > 1;
        ts.record->push_back({rays[i], shadow, uint8_t(first ? in_query : 0)});
    }
}

/// find_shading_point for a ray whose first Embree hit is already known (a packet query, or
/// the lockstep loop below): shades it, or goes on one ray at a time past a culled back face or
/// a discarded hit (with a fresh budget of passes: a ray through more than 15 culled back faces
/// would go one pass further than in trace_path).
/// With `unfinished`, a shading point made on the first try is left for the caller to finish
/// (interpolate_shading_point; *unfinished says whether it was).
bool shade_found_hit(const IntegratorContext& ctx, Ray ray, const CameraRay* differentials,
                     uint32_t ray_key, ThreadState& ts, bool found, Hit& hit, ShadingPoint& sp,
                     bool* unfinished = nullptr) {
    if (unfinished) *unfinished = false;
    if (!found) return false;
    const Mesh& mesh = ctx.scene.meshes[hit.mesh];
    const bool back = glm::dot(hit.n_geometric, ray.dir) > 0.0f;
    if (!back || ctx.scene.materials[size_t(mesh.material)].double_sided) {
        if (unfinished)
            interpolate_shading_point(ctx.scene, ray, differentials, hit, sp, &ts.triangle);
        else
            make_shading_point(ctx.scene, ray, differentials, hit, ctx.settings.normal_policy, sp,
                               &ts.triangle);
        if (!sp.discarded) {
            if (unfinished) *unfinished = true;
            return true;
        }
    }
    ray.tmin = hit.t * (1.0f + 1e-5f) + 1e-6f;  // as find_surface and find_shading_point do
    return find_shading_point(ctx, ray, differentials, ray_key, ts, hit, sp);
}

/// Asks for the cache lines make_shading_point reads at a triangle hit: the indices first (the
/// vertices need them), the vertex attributes on a second call.
void prefetch_triangle(const Scene& scene, const Hit& hit) {
    const Mesh& mesh = scene.meshes[hit.mesh];
    if (mesh.grids.empty()) __builtin_prefetch(&mesh.indices[3 * size_t(hit.prim)]);
}
void prefetch_vertices(const Scene& scene, const Hit& hit) {
    const Mesh& mesh = scene.meshes[hit.mesh];
    const glm::uvec3 tri = mesh.triangle(hit.prim);
    for (int c = 0; c < 3; ++c) {
        const uint32_t i = tri[c];
        __builtin_prefetch(&mesh.positions[i]);
        if (!mesh.normals.empty()) __builtin_prefetch(&mesh.normals[i]);
        if (!mesh.tangents.empty()) __builtin_prefetch(&mesh.tangents[i]);
        if (!mesh.uvs.empty()) __builtin_prefetch(&mesh.uvs[0][i]);
    }
}

/// continue_path for the `count` paths of a packet in lockstep, bounce by bounce: at each depth
/// every path traces its ray (one by one), then the cache lines of all their hits are
/// requested before any is shaded, so that the misses of a large mesh overlap instead of
/// following one another. Each path does what continue_path does, in the same order.
void continue_paths(const IntegratorContext& ctx, PacketScratch& scratch, bool* alive, int count,
                    PixelSampler* samplers, ThreadState& ts, SampleRecord* out) {
    constexpr int N = Accel::kPacketSize;
    PathState* state = scratch.state;
    Hit* hits = scratch.hits;
    bool found[N];
    for (int depth = 1;; ++depth) {
        bool any = false;
        for (int i = 0; i < count; ++i) {
            if (!alive[i] || state[i].in_shell) continue;
            any = true;
            found[i] =
                find_surface(ctx, state[i].ray, samplers[i].key() + uint32_t(depth), ts, hits[i]);
            if (found[i]) prefetch_triangle(ctx.scene, hits[i]);
        }
        for (int i = 0; i < count; ++i)
            if (alive[i] && !state[i].in_shell && found[i]) prefetch_vertices(ctx.scene, hits[i]);
        for (int i = 0; i < count; ++i) {
            if (!alive[i]) continue;
            any = true;
            PathState& s = state[i];
            const uint32_t key = samplers[i].key();
            if (!s.in_shell) {
                const bool visible = shade_found_hit(ctx, s.ray, nullptr, key + uint32_t(depth), ts,
                                                     found[i], hits[i], s.sp);
                if (!arrive(ctx, s, visible, hits[i])) {
                    alive[i] = false;
                    continue;
                }
            }
            // No camera distance: begin_vertex reads it for the first vertex's AOVs only.
            PathVertex& v = scratch.v[i];
            alive[i] = begin_vertex(ctx, s, 0.0f, depth, v, out[i]);
            if (!alive[i]) continue;
            add_light_samples(ctx, s, v, samplers[i], ts);
            alive[i] = scatter(ctx, s, v, depth, samplers[i]);
        }
        if (!any) break;
    }
    for (int i = 0; i < count; ++i) out[i].radiance = state[i].radiance;
}

}  // namespace

void trace_path(const IntegratorContext& ctx, const CameraRay& camera_ray, PixelSampler& sampler,
                ThreadState& ts, SampleRecord& out) {
    PathState state;
    state.ray = camera_ray.ray;
    continue_path(ctx, state, 0, &camera_ray, sampler, ts, out);
}

void trace_path_packet(const IntegratorContext& ctx, const CameraRay* camera_rays,
                       PixelSampler* samplers, int count, ThreadState& ts, SampleRecord* out) {
    constexpr int N = Accel::kPacketSize;
    count = std::min(count, N);
    PacketScratch& scratch = packet_scratch();
    PathState* state = scratch.state;
    PathVertex* v = scratch.v;
    PendingLight* pending = scratch.pending;
    Hit* hits = scratch.hits;
    Ray rays[N];
    uint32_t keys[N];
    bool found[N];
    for (int i = 0; i < count; ++i) {
        state[i].restart(camera_rays[i].ray);
        rays[i] = camera_rays[i].ray;
        keys[i] = samplers[i].key();
    }
    // The camera rays: one packet query.
    ts.rays += uint64_t(count);
    record_packets(ctx.accel, rays, count, false, ts);
    ctx.accel.intersect_coherent(rays, keys, count, hits, found);

    // The first vertices, each on its own.
    // (In three loops: make_shading_point is a chain of dependent divisions and square roots,
    // and those of the lanes overlap only when nothing long comes between them.)
    bool alive[N], visible[N], unfinished[N];
    for (int i = 0; i < count; ++i)
        visible[i] = shade_found_hit(ctx, state[i].ray, &camera_rays[i], keys[i], ts, found[i],
                                     hits[i], state[i].sp, &unfinished[i]);
    for (int i = 0; i < count; ++i)
        if (unfinished[i]) finish_shading_point(ctx.settings.normal_policy, state[i].sp);
    for (int i = 0; i < count; ++i) {
        PathState& s = state[i];
        alive[i] = arrive(ctx, s, visible[i], hits[i]) &&
                   begin_vertex(ctx, s, hits[i].t * glm::length(s.ray.dir), 0, v[i], out[i]);
    }
    // Light samples, light by light: rays towards one light from the points one pixel sees
    // travel together (a packet query), those of an environment scatter (one by one).
    for (size_t k = 0; k < ctx.lights.samples_per_point(); ++k) {
        int which[N], n = 0;
        for (int i = 0; i < count; ++i)
            if (alive[i] && sample_light(ctx, state[i], v[i], k, samplers[i], pending[i])) {
                rays[n] = pending[i].shadow;
                keys[n] = shadow_key(samplers[i].key(), k);
                which[n++] = i;
            }
        if (n == 0) continue;
        bool blocked[N];
        if (ctx.lights.coherent_shadows(k)) {
            ts.shadow_rays += uint64_t(n);
            record_packets(ctx.accel, rays, n, true, ts);
            ctx.accel.occluded_coherent(rays, keys, n, blocked);
        } else {
            for (int j = 0; j < n; ++j) blocked[j] = is_occluded(ctx, rays[j], keys[j], ts);
        }
        for (int j = 0; j < n; ++j)
            if (!blocked[j]) state[which[j]].radiance += pending[which[j]].contribution;
    }
    // The rest of the paths, one ray at a time (later rays scatter too much for packets).
    for (int i = 0; i < count; ++i)
        alive[i] = alive[i] && scatter(ctx, state[i], v[i], 0, samplers[i]);
    continue_paths(ctx, scratch, alive, count, samplers, ts, out);
}

}  // namespace relief
