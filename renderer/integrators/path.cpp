// renderer/integrators/path.cpp: the path tracer.
#include <algorithm>

#include "renderer/integrators/integrator.h"
#include "renderer/integrators/surface.h"
#include "renderer/math/sampling.h"
#include "renderer/shading/microfacet_normal.h"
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
    bool camera_ray = true;     // the ray is the camera's: the background setting applies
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
        camera_ray = true;
    }
};

/// A scattering vertex being shaded: the BSDF there and the directions it is evaluated with.
struct PathVertex {
    BsdfInstance bsdf;
    const BsdfPlugin* plugin = nullptr;  ///< the material's
    vec3 wo_local{0.0f};
    vec3 ng{0.0f};  ///< the geometric normal on the viewer's side
    /// Under NormalPolicy::Microfacet, at a mapped normal: the material's BSDF on its facet.
    MicrofacetNormalMapping facets;
    bool microfacet = false;
    /// model().offsets_shadow_origin(), asked once per vertex rather than once per light.
    bool lifted_shadows = false;
    /// The BSDF that scatters here: the material's, or the microsurface around it.
    const BsdfPlugin& model() const { return microfacet ? facets : *plugin; }
};

/// A vertex's 2D sampler values for the packet's paths, drawn for all lanes at once before the
/// lanes are shaded one by one: each light's position value and the BSDF sample's direction
/// value (sample_light's and scatter's get_2d), lane by lane.
struct DrawnValues {
    static constexpr int W = Accel::kPacketSize;
    static constexpr size_t kLights = 4;  ///< drawn for scenes of up to this many light samples
    // Cleared once: a light whose position is not read keeps the zeros (sample_light skips
    // its dimensions; the lane loop copies them with the others).
    float light_x[kLights][W] = {}, light_y[kLights][W] = {}, dir_x[W] = {}, dir_y[W] = {};
};

/// The working memory of trace_paths, one per thread, reused from packet to packet:
/// default-constructed arrays would be cleared for every pixel (about 10 KB per packet).
/// Nothing in it is read before it is written for the packet:
/// PathState::restart resets a path, make_shading_point fills a ShadingPoint, fill_hit a Hit.
/// One packet uses it at a time: nothing inside trace_paths waits on TBB work, so a
/// worker thread cannot start another tile's packet in the middle of one.
struct PacketScratch {
    static constexpr int N = Accel::kPacketSize;
    PathState state[N];
    PathVertex v[N];
    Color contribution[N];  ///< a light sample's, if its shadow ray is unblocked
    Ray rays[N];            ///< a packet query's
    LightSample light_samples[N];
    BsdfSample bsdf_samples[N];
    Hit hits[N];
    DrawnValues drawn;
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
    const bool camera_ray = state.camera_ray;
    state.camera_ray = false;
    if (!found) {
        if (camera_ray && ctx.settings.background != Background::Env) return false;
        float pdf_light;
        const Color l_env = ctx.lights.escaped(
            ctx.lights.escaped_reads_direction() ? glm::normalize(ray.dir) : ray.dir, pdf_light);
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
                  PathVertex& v, SampleRecord& out, ThreadState& ts) {
    state.in_shell = false;
    ++ts.vertices;
    const ShadingPoint& sp = state.sp;
    v.plugin = sp.material->bsdf.get();
    v.plugin->setup(sp, v.bsdf);
    v.microfacet = sp.facet_normal != vec3(0, 0, 1);
    if (v.microfacet) v.facets.reset(v.plugin, sp.facet_normal);
    v.lifted_shadows = v.model().offsets_shadow_origin();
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

/// The sampler values of the k-th light sample at a vertex: its pick and its position (zero
/// where the light does not read them; the sampler skips those dimensions). `drawn`, when
/// given, is the 2D value the sampler would give for the position, drawn before for the
/// packet (PixelSampler::peek_2d_lanes).
void light_values(const IntegratorContext& ctx, size_t k, PixelSampler& sampler, const vec2* drawn,
                  float& u_pick, vec2& u_light) {
    u_pick = 0.0f;
    u_light = vec2(0.0f);
    if (ctx.lights.reads_pick(k))
        u_pick = sampler.get_1d();
    else
        sampler.skip(1);
    if (!ctx.lights.reads_position(k)) {
        sampler.skip(2);
    } else if (drawn) {
        u_light = *drawn;
        sampler.skip(2);
    } else {
        u_light = sampler.get_2d();
    }
}

/// Whether the light sample `ls` can reach the vertex's BSDF: not from below its geometric
/// surface, unless the shadow ray leaves from the point lifted to the vertex normals.
bool light_above(const PathState& state, const PathVertex& v, const LightSample& ls) {
    // With Hanika's offset the shadow ray decides what a direction below the flat triangle
    // sees: from the lifted point it passes over the triangle where the smooth surface would.
    const bool lifted = v.lifted_shadows && !state.sp.shell.technique;
    return glm::dot(ls.wi, v.ng) > 0.0f || lifted;
}

/// Next-event estimation with the light sample `ls` at the vertex, whose BSDF gave `f` and
/// `bsdf_pdf` towards it (`wi_local`: its direction in the shading frame): false when it
/// contributes nothing; otherwise `shadow` is the shadow ray and `contribution` what passes
/// if it is unblocked.
bool light_contribution(const PathState& state, const PathVertex& v, const LightSample& ls,
                        const vec3& wi_local, const Color& f, float bsdf_pdf, Ray& shadow,
                        Color& contribution) {
    const ShadingPoint& sp = state.sp;
    const float cos_i = std::abs(wi_local.z);
    if (is_black(f) || !(cos_i > 0.0f)) return false;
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
        shadow.origin = offset_ray_origin(
            v.lifted_shadows ? shadow_origin_on_vertex_normals(sp) : sp.p, sp.n_geometric, ls.wi);
    }
    shadow.dir = ls.wi;
    shadow.tmin = 0.0f;
    shadow.tmax = distance_left < kInfinity ? distance_left * (1.0f - 1e-4f) : kInfinity;
    const float w = ls.delta ? 1.0f : power_heuristic(ls.pdf, bsdf_pdf);
    contribution = state.throughput * f * ls.li * (cos_i * w * visible / ls.pdf);
    return true;
}

/// Calls run(model, first, lanes) for each run of consecutive lanes of [0, n) with one BSDF
/// (model_of(x): lane x's), so that the BSDF is asked for all of them at once.
template <typename ModelOf, typename Run>
void for_each_run(int n, const ModelOf& model_of, const Run& run) {
    for (int j = 0; j < n;) {
        const BsdfPlugin& model = model_of(j);
        int end = j + 1;
        while (end < n && &model_of(end) == &model) ++end;
        run(model, j, end - j);
        j = end;
    }
}

uint32_t shadow_key(uint32_t path_key, size_t k) { return path_key ^ (0x5bd1e995U + uint32_t(k)); }

/// The sampler values of the BSDF sample at a vertex: a lobe choice and a direction. `drawn`,
/// when given, is the sampler's 2D value for the direction, drawn before for the packet.
void scatter_values(PixelSampler& sampler, const vec2* drawn, float& u_lobe, vec2& u_dir) {
    u_lobe = sampler.get_1d();
    if (drawn) {
        u_dir = *drawn;
        sampler.skip(2);
    } else {
        u_dir = sampler.get_2d();
    }
}

/// Continues the path along the BSDF sample `bs`, with Russian roulette. False when the path
/// ends; otherwise state.ray is the next ray, or (state.in_shell) state.sp already the next
/// vertex.
bool scatter(const IntegratorContext& ctx, PathState& state, const PathVertex& v, int depth,
             PixelSampler& sampler, const BsdfSample& bs) {
    ShadingPoint& sp = state.sp;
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

/// find_shading_point for a ray whose first Embree hit is already known (trace_paths traces
/// first, then shades): shades it, or goes on one ray at a time past a culled back face or a
/// discarded hit (with a fresh budget of passes: a ray through more than 15 culled back faces
/// goes one pass further than find_shading_point alone would).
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

/// Draws the 2D values of the vertex the `live` paths are at (`first_live` the first of their
/// lanes), for all of them at once
/// (PixelSampler::peek_2d_lanes): the paths of a packet stand at the same sampler dimension at
/// each depth, and at the vertex sample_light reads dimensions 3k to 3k + 2 for light k (a
/// pick, then a position) and scatter the next three (a lobe, then a direction). False, and
/// nothing drawn, when too few paths are alive for it to pay or the scene has too many lights.
bool draw_vertex_values(const IntegratorContext& ctx, int live, int first_live, int count,
                        const PixelSampler* samplers, DrawnValues& drawn) {
    constexpr int kMinLive = 2;
    const size_t lights = ctx.lights.samples_per_point();
    if (lights > DrawnValues::kLights || live < kMinLive) return false;
    for (size_t k = 0; k < lights; ++k)
        if (ctx.lights.reads_position(k))
            PixelSampler::peek_2d_lanes(samplers, count, first_live, uint32_t(3 * k + 1),
                                        drawn.light_x[k], drawn.light_y[k]);
    PixelSampler::peek_2d_lanes(samplers, count, first_live, uint32_t(3 * lights + 1), drawn.dir_x,
                                drawn.dir_y);
    return true;
}

/// Next-event estimation at the vertices of the lanes `at` (n of them), light by light: each
/// lane's light samples in the order sample_light draws them, then their shadow rays. At the
/// camera rays' vertices (`first`), which lie within one pixel's footprint, the shadow rays
/// towards a light whose rays travel together (LightSet::coherent_shadows) are one packet
/// query; all others go one by one. `predrawn`: the lanes' light values are in scratch.drawn.
void add_light_samples(const IntegratorContext& ctx, PacketScratch& scratch, const int* at, int n,
                       bool first, bool predrawn, PixelSampler* samplers, ThreadState& ts) {
    constexpr int N = Accel::kPacketSize;
    Color* contribution = scratch.contribution;
    const DrawnValues& drawn = scratch.drawn;
    for (size_t k = 0; k < ctx.lights.samples_per_point(); ++k) {
        // The lanes' sampler values, their light samples all at once, then each lane's
        // contribution and shadow ray.
        vec3 points[N];
        float u_pick[N];
        vec2 u_light[N];
        for (int j = 0; j < n; ++j) {
            const int i = at[j];
            const vec2 u = predrawn ? vec2(drawn.light_x[k][i], drawn.light_y[k][i]) : vec2(0.0f);
            light_values(ctx, k, samplers[i], predrawn ? &u : nullptr, u_pick[j], u_light[j]);
            points[j] = scratch.state[i].sp.p;
        }
        static_assert(N <= LightSet::kLanes);
        LightSample* samples = scratch.light_samples;
        bool sampled[N];
        ctx.lights.sample_lanes(k, points, u_pick, u_light, n, samples, sampled);
        // The lanes whose light is above their surface, their BSDFs towards it (each run of
        // lanes with one BSDF at once), then each lane's contribution and shadow ray.
        int on[N], g = 0;
        bool any_area = false;
        vec3 wi_local[N], wo[N];
        const BsdfInstance* bsdfs[N];
        for (int j = 0; j < n; ++j) {
            const int i = at[j];
            if (!sampled[j] || !light_above(scratch.state[i], scratch.v[i], samples[j])) continue;
            on[g] = j;
            wi_local[g] = scratch.state[i].sp.frame.to_local(samples[j].wi);
            wo[g] = scratch.v[i].wo_local;
            bsdfs[g] = &scratch.v[i].bsdf;
            any_area = any_area || !samples[j].delta;
            ++g;
        }
        Color f[N];
        float bsdf_pdf[N];
        for_each_run(
            g, [&](int x) -> const BsdfPlugin& { return scratch.v[at[on[x]]].model(); },
            [&](const BsdfPlugin& model, int j, int lanes) {
                model.eval_lanes(bsdfs + j, wo + j, wi_local + j, lanes, f + j,
                                 any_area ? bsdf_pdf + j : nullptr);
            });
        Ray* rays = scratch.rays;
        uint32_t keys[N];
        int which[N], m = 0;
        for (int x = 0; x < g; ++x) {
            const int j = on[x], i = at[j];
            if (light_contribution(scratch.state[i], scratch.v[i], samples[j], wi_local[x], f[x],
                                   any_area ? bsdf_pdf[x] : 0.0f, rays[m], contribution[i])) {
                keys[m] = shadow_key(samplers[i].key(), k);
                which[m++] = i;
            }
        }
        if (m == 0) continue;
        bool blocked[N];
        if (first && m > 1 && ctx.lights.coherent_shadows(k)) {
            ts.shadow_rays += uint64_t(m);
            record_packets(ctx.accel, rays, m, true, ts);
            ctx.accel.occluded_coherent(rays, keys, m, blocked);
        } else {
            for (int j = 0; j < m; ++j) blocked[j] = is_occluded(ctx, rays[j], keys[j], ts);
        }
        for (int j = 0; j < m; ++j)
            if (!blocked[j]) scratch.state[which[j]].radiance += contribution[which[j]];
    }
}

/// The path tracer: `count` paths (1 to Accel::kPacketSize samples of one pixel) from their
/// camera rays, in lockstep, vertex by vertex. At each depth:
/// 1. the rays are traced: the camera rays as one packet query, later rays one by one, the
///    cache lines of each hit requested as soon as it is known;
/// 2. the escaped paths add what the sky gives them and end;
/// 3. the hits are shaded (the detail stack runs there), in two loops: the interpolation of
///    every lane first, then the rest, so that the lanes' chains of dependent divisions and
///    square roots overlap; a path in a relief shell is already at its next vertex;
/// 4. next-event estimation, light by light over the lanes (add_light_samples);
/// 5. each path samples its BSDF, with Russian roulette.
/// Every path does the same steps in the same order whatever `count` is, with its own sampler
/// (the lanes' 2D values drawn at once, PixelSampler::peek_2d_lanes, are the values each
/// sampler would give), so one sample's value does not depend on the packet it was traced in:
/// `--no-packets` traces each sample alone (count 1), and expect_packets_match holds the two
/// to one image. The lists of live lanes are built without a branch per lane (which lanes
/// live is random, and the branch mispredicted).
void trace_paths(const IntegratorContext& ctx, const CameraRay* camera_rays, PixelSampler* samplers,
                 int count, ThreadState& ts, SampleRecord* out) {
    constexpr int N = Accel::kPacketSize;
    count = std::min(count, N);
    PacketScratch& scratch = packet_scratch();
    PathState* state = scratch.state;
    Hit* hits = scratch.hits;
    bool alive[N], found[N];
    for (int i = 0; i < count; ++i) {
        out[i].coverage = 0.0f;  // record_aovs writes the rest when the camera ray hits
        state[i].restart(camera_rays[i].ray);
        alive[i] = true;
    }
    for (int depth = 0;; ++depth) {
        const bool first = depth == 0;
        int live[N], n = 0;
        for (int i = 0; i < count; ++i) {
            live[n] = i;
            n += alive[i] ? 1 : 0;
        }
        if (n == 0) break;
        // 1. The rays.
        if (first) {
            Ray* rays = scratch.rays;
            uint32_t keys[N];
            for (int i = 0; i < count; ++i) {
                rays[i] = state[i].ray;
                keys[i] = samplers[i].key();
            }
            ts.rays += uint64_t(count);
            record_packets(ctx.accel, rays, count, false, ts);
            ctx.accel.intersect_coherent(rays, keys, count, hits, found);
            for (int i = 0; i < count; ++i)
                if (found[i]) prefetch_triangle(ctx.scene, hits[i]);
        } else {
            for (int j = 0; j < n; ++j) {
                const int i = live[j];
                if (state[i].in_shell) continue;
                found[i] = find_surface(ctx, state[i].ray, samplers[i].key() + uint32_t(depth), ts,
                                        hits[i]);
                if (found[i]) prefetch_triangle(ctx.scene, hits[i]);
            }
        }
        // 2. The paths at a vertex (a hit, or the next point in a relief shell), and the
        // escaped ones.
        int at[N], escaped[N], nv = 0, ne = 0;
        for (int j = 0; j < n; ++j) {
            const int i = live[j];
            const bool vertex = state[i].in_shell || found[i];
            at[nv] = escaped[ne] = i;
            nv += vertex ? 1 : 0;
            ne += vertex ? 0 : 1;
        }
        for (int j = 0; j < nv; ++j)
            if (!state[at[j]].in_shell) prefetch_vertices(ctx.scene, hits[at[j]]);
        for (int j = 0; j < ne; ++j) {
            arrive(ctx, state[escaped[j]], false, hits[escaped[j]]);
            alive[escaped[j]] = false;
        }
        // 3. The shading points, and what the rays see of the lights on their way.
        bool visible[N], unfinished[N];
        for (int j = 0; j < nv; ++j) {
            const int i = at[j];
            PathState& s = state[i];
            visible[i] = true;
            unfinished[i] = false;
            if (!s.in_shell)
                visible[i] = shade_found_hit(ctx, s.ray, first ? &camera_rays[i] : nullptr,
                                             samplers[i].key() + uint32_t(depth), ts, true, hits[i],
                                             s.sp, &unfinished[i]);
        }
        for (int j = 0; j < nv; ++j)
            if (unfinished[at[j]])
                finish_shading_point(ctx.settings.normal_policy, state[at[j]].sp);
        int m = 0;
        for (int j = 0; j < nv; ++j) {
            const int i = at[j];
            PathState& s = state[i];
            const bool shell = s.in_shell;  // begin_vertex clears it
            // The camera distance is read for the first vertex's AOVs only.
            const float distance = first ? hits[i].t * glm::length(s.ray.dir) : 0.0f;
            alive[i] = (shell || arrive(ctx, s, visible[i], hits[i])) &&
                       begin_vertex(ctx, s, distance, depth, scratch.v[i], out[i], ts);
            at[m] = i;
            m += alive[i] ? 1 : 0;
        }
        if (m == 0) continue;
        // 4. Next-event estimation.
        const bool predrawn = draw_vertex_values(ctx, m, at[0], count, samplers, scratch.drawn);
        add_light_samples(ctx, scratch, at, m, first, predrawn, samplers, ts);
        // 5. The BSDF samples: the lanes' values, then the samples of each run of lanes with
        // one BSDF at once (BsdfPlugin::sample_lanes), then each path goes on.
        static_assert(N <= BsdfPlugin::kLanes);
        float u_lobe[N];
        vec2 u_dir[N];
        const BsdfInstance* bsdfs[N];
        vec3 wo[N];
        for (int j = 0; j < m; ++j) {
            const int i = at[j];
            const vec2 u =
                predrawn ? vec2(scratch.drawn.dir_x[i], scratch.drawn.dir_y[i]) : vec2(0.0f);
            scatter_values(samplers[i], predrawn ? &u : nullptr, u_lobe[j], u_dir[j]);
            bsdfs[j] = &scratch.v[i].bsdf;
            wo[j] = scratch.v[i].wo_local;
        }
        BsdfSample* samples = scratch.bsdf_samples;
        for_each_run(
            m, [&](int x) -> const BsdfPlugin& { return scratch.v[at[x]].model(); },
            [&](const BsdfPlugin& model, int j, int lanes) {
                model.sample_lanes(bsdfs + j, wo + j, u_lobe + j, u_dir + j, lanes, samples + j);
            });
        for (int j = 0; j < m; ++j) {
            const int i = at[j];
            alive[i] = scatter(ctx, state[i], scratch.v[i], depth, samplers[i], samples[j]);
        }
    }
    for (int i = 0; i < count; ++i) out[i].radiance = state[i].radiance;
}

}  // namespace

void trace_path(const IntegratorContext& ctx, const CameraRay& camera_ray, PixelSampler& sampler,
                ThreadState& ts, SampleRecord& out) {
    trace_paths(ctx, &camera_ray, &sampler, 1, ts, &out);
}

void trace_path_packet(const IntegratorContext& ctx, const CameraRay* camera_rays,
                       PixelSampler* samplers, int count, ThreadState& ts, SampleRecord* out) {
    trace_paths(ctx, camera_rays, samplers, count, ts, out);
}

}  // namespace relief
