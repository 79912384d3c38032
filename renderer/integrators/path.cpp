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
    const BsdfPlugin* plugin = nullptr;  ///< the material's
    vec3 wo_local{0.0f};
    vec3 ng{0.0f};  ///< the geometric normal on the viewer's side
    /// Under NormalPolicy::Microfacet, at a mapped normal: the material's BSDF on its facet.
    MicrofacetNormalMapping facets;
    bool microfacet = false;
    /// The BSDF that scatters here: the material's, or the microsurface around it.
    const BsdfPlugin& model() const { return microfacet ? facets : *plugin; }
};

/// A light sample whose contribution counts if its shadow ray is not blocked.
struct PendingLight {
    Ray shadow;
    Color contribution{0.0f};
};

/// The first vertices of a packet in vector form, when every live path is at a Lambertian
/// vertex outside a relief shell (BsdfPlugin::lambertian): next-event estimation towards the
/// uniform lights (LightSet::UniformLight: suns and a constant sky) and BSDF sampling, lane by
/// lane in loops of a fixed width, which GCC turns into AVX-512 code. Each lane evaluates
/// sample_light's and scatter's expressions, with Diffuse's and LightSet::sample's, in their
/// order and without a branch, so the image is the one continue_path makes, bit for bit
/// (expect_packets_match holds the two to each other; path.cpp, lights.cpp and diffuse.cpp are
/// compiled without fused multiply-adds, which GCC places differently in vector code). The
/// sampler values are drawn before, the dimensions in the order the scalar code draws them,
/// each 2D value for all lanes at once (PixelSampler::get_2d_lanes). Dead lanes compute a live
/// lane's values, which are thrown away.
struct VectorVertices {
    static constexpr int W = Accel::kPacketSize;
    float p[3][W], n_geo[3][W], ng[3][W], fx[3][W], fy[3][W], fz[3][W], wo_z[W], f[3][W], thr[3][W];

    /// Reads the lanes' shading points and BSDFs (lanes that are not alive copy lane `live`).
    void gather(const PathState* state, const PathVertex* v, const bool* alive, int count,
                int live) {
        for (int i = 0; i < W; ++i) {
            const int j = i < count && alive[i] ? i : live;
            const ShadingPoint& sp = state[j].sp;
            for (int c = 0; c < 3; ++c) {
                p[c][i] = sp.p[c];
                n_geo[c][i] = sp.n_geometric[c];
                ng[c][i] = v[j].ng[c];
                fx[c][i] = sp.frame.x[c];
                fy[c][i] = sp.frame.y[c];
                fz[c][i] = sp.frame.z[c];
                // Diffuse::eval's and sample's f: reflectance(b) * kInvPi.
                f[c][i] = v[j].bsdf.data[c] * kInvPi;
                thr[c][i] = state[j].throughput[c];
            }
            wo_z[i] = v[j].wo_local.z;
        }
    }
    vec3 lane(const float (&a)[3][W], int i) const { return vec3(a[0][i], a[1][i], a[2][i]); }
    Frame frame(int i) const {
        Frame fr;
        fr.x = lane(fx, i);
        fr.y = lane(fy, i);
        fr.z = lane(fz, i);
        return fr;
    }
};

/// The outcome of a vector step per lane: whether it goes on, a ray, and a colour (the light
/// sample's contribution, or the scattered path's throughput) and a pdf (the BSDF sample's).
struct VectorRays {
    static constexpr int W = VectorVertices::W;
    float ok[W];  ///< 1 where the step goes on, else 0
    float origin[3][W], dir[3][W], color[3][W], pdf[W];
    void set(int i, float go, const vec3& o, const vec3& d, const Color& c, float pd) {
        ok[i] = go;
        for (int k = 0; k < 3; ++k) {
            origin[k][i] = o[k];
            dir[k][i] = d[k];
            color[k][i] = c[k];
        }
        pdf[i] = pd;
    }
    Ray ray(int i) const {
        Ray r;
        r.origin = vec3(origin[0][i], origin[1][i], origin[2][i]);
        r.dir = vec3(dir[0][i], dir[1][i], dir[2][i]);
        r.tmin = 0.0f;
        r.tmax = kInfinity;
        return r;
    }
    Color colour(int i) const { return Color(color[0][i], color[1][i], color[2][i]); }
};

/// A later vertex's 2D sampler values for the packet's paths, drawn for all lanes at once
/// before the lanes are shaded one by one: each light's position value and the BSDF sample's
/// direction value (sample_light's and scatter's get_2d), lane by lane.
struct DrawnValues {
    static constexpr int W = Accel::kPacketSize;
    static constexpr size_t kLights = 4;  ///< drawn for scenes of up to this many light samples
    // Cleared once: a light whose position is not read keeps the zeros (sample_light skips
    // its dimensions; the lane loop copies them with the others).
    float light_x[kLights][W] = {}, light_y[kLights][W] = {}, dir_x[W] = {}, dir_y[W] = {};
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
    VectorVertices vertices;
    VectorRays rays;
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
    if (!found) {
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
                  PathVertex& v, SampleRecord& out) {
    state.in_shell = false;
    const ShadingPoint& sp = state.sp;
    v.plugin = sp.material->bsdf.get();
    v.plugin->setup(sp, v.bsdf);
    v.microfacet = sp.facet_normal != vec3(0, 0, 1);
    if (v.microfacet) v.facets.reset(v.plugin, sp.facet_normal);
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
/// `drawn`, when given, is the 2D value the sampler would give for the light's position,
/// drawn before for the packet (PixelSampler::peek_2d_lanes).
bool sample_light(const IntegratorContext& ctx, const PathState& state, const PathVertex& v,
                  size_t k, PixelSampler& sampler, PendingLight& pending,
                  const vec2* drawn = nullptr) {
    const ShadingPoint& sp = state.sp;
    float u_pick = 0.0f;
    vec2 u_light(0.0f);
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
    LightSample ls;
    // With Hanika's offset the shadow ray decides what a direction below the flat triangle
    // sees: from the lifted point it passes over the triangle where the smooth surface would.
    const bool lifted = v.model().offsets_shadow_origin() && !sp.shell.technique;
    if (!ctx.lights.sample(k, sp.p, u_pick, u_light, ls) ||
        (glm::dot(ls.wi, v.ng) <= 0.0f && !lifted))
        return false;
    const vec3 wi_local = sp.frame.to_local(ls.wi);
    const Color f = v.model().eval(v.bsdf, v.wo_local, wi_local);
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
        shadow.origin = offset_ray_origin(lifted ? shadow_origin_on_vertex_normals(sp) : sp.p,
                                          sp.n_geometric, ls.wi);
    }
    shadow.dir = ls.wi;
    shadow.tmin = 0.0f;
    shadow.tmax = distance_left < kInfinity ? distance_left * (1.0f - 1e-4f) : kInfinity;
    const float w =
        ls.delta ? 1.0f : power_heuristic(ls.pdf, v.model().pdf(v.bsdf, v.wo_local, wi_local));
    pending.contribution = state.throughput * f * ls.li * (cos_i * w * visible / ls.pdf);
    return true;
}

uint32_t shadow_key(uint32_t path_key, size_t k) { return path_key ^ (0x5bd1e995U + uint32_t(k)); }

/// Next-event estimation at the vertex with one shadow ray at a time: adds each light sample's
/// contribution when its shadow ray is unblocked. `drawn`, when given, holds each light's 2D
/// value (sample_light).
void add_light_samples(const IntegratorContext& ctx, PathState& state, const PathVertex& v,
                       PixelSampler& sampler, ThreadState& ts, const vec2* drawn = nullptr) {
    for (size_t k = 0; k < ctx.lights.samples_per_point(); ++k) {
        PendingLight pending;
        if (sample_light(ctx, state, v, k, sampler, pending, drawn ? &drawn[k] : nullptr) &&
            !is_occluded(ctx, pending.shadow, shadow_key(sampler.key(), k), ts))
            state.radiance += pending.contribution;
    }
}

/// Continues the path by sampling the BSDF, with Russian roulette. False when the path ends;
/// otherwise state.ray is the next ray, or (state.in_shell) state.sp already the next vertex.
/// `drawn`, when given, is the sampler's 2D value for the direction, drawn before.
bool scatter(const IntegratorContext& ctx, PathState& state, const PathVertex& v, int depth,
             PixelSampler& sampler, const vec2* drawn = nullptr) {
    ShadingPoint& sp = state.sp;
    const float u_lobe = sampler.get_1d();
    vec2 u_dir;
    if (drawn) {
        u_dir = *drawn;
        sampler.skip(2);
    } else {
        u_dir = sampler.get_2d();
    }
    const BsdfSample bs = v.model().sample(v.bsdf, v.wo_local, u_lobe, u_dir);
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

/// sample_light at every lane for a uniform light of kind K (u: the lanes' 2D values; a
/// Direction reads none).
template <LightSet::UniformLight::Kind K>
void vector_light_samples(const VectorVertices& __restrict vv,
                          const LightSet::UniformLight& __restrict light,
                          const float* __restrict ux, const float* __restrict uy,
                          VectorRays& __restrict out) {
    using Kind = LightSet::UniformLight::Kind;
    for (int i = 0; i < VectorVertices::W; ++i) {
        vec3 wi;
        if constexpr (K == Kind::Direction)
            wi = light.frame.z;
        else if constexpr (K == Kind::Cone)
            wi = light.frame.to_world(sample_uniform_cone(vec2(ux[i], uy[i]), light.cos_max));
        else
            wi = sample_uniform_sphere(vec2(ux[i], uy[i]));
        const vec3 wi_local = vv.frame(i).to_local(wi);
        // Diffuse::eval is f where wo and wi are both above the shading horizon, else black,
        // which sample_light refuses as it refuses a light below the geometric surface.
        const Color f = vv.lane(vv.f, i);
        const float cos_i = std::abs(wi_local.z);
        float go = vv.wo_z[i] > 0.0f ? 1.0f : 0.0f;
        go = wi_local.z > 0.0f ? go : 0.0f;
        go = glm::dot(wi, vv.lane(vv.ng, i)) <= 0.0f ? 0.0f : go;
        go = is_black(f) ? 0.0f : go;
        go = cos_i > 0.0f ? go : 0.0f;
        const vec3 origin = offset_ray_origin(vv.lane(vv.p, i), vv.lane(vv.n_geo, i), wi);
        // (Where f is not black, Diffuse::pdf is cosine_hemisphere_pdf.)
        const float w = K == Kind::Direction
                            ? 1.0f
                            : power_heuristic(light.pdf, cosine_hemisphere_pdf(wi_local.z));
        const float visible = 1.0f;  // no relief shell
        const Color c = vv.lane(vv.thr, i) * f * light.li * (cos_i * w * visible / light.pdf);
        out.set(i, go, origin, wi, c, 0.0f);
    }
}

/// scatter's BSDF sample at every lane (u: the lanes' direction values), up to Russian
/// roulette: the ray, the new throughput and the sample's pdf.
void vector_scatter(const VectorVertices& __restrict vv, const float* __restrict ux,
                    const float* __restrict uy, VectorRays& __restrict out) {
    for (int i = 0; i < VectorVertices::W; ++i) {
        // Diffuse::sample
        const vec3 wl = sample_cosine_hemisphere(vec2(ux[i], uy[i]));
        const Color f = vv.lane(vv.f, i);
        const float pdf = cosine_hemisphere_pdf(wl.z);
        // scatter
        const vec3 wi = vv.frame(i).to_world(wl);
        float go = vv.wo_z[i] > 0.0f ? 1.0f : 0.0f;
        go = wl.z > 0.0f ? go : 0.0f;
        go = pdf > 0.0f ? go : 0.0f;
        go = is_black(f) ? 0.0f : go;
        go = glm::dot(wi, vv.lane(vv.ng, i)) <= 0.0f ? 0.0f : go;
        const Color thr = vv.lane(vv.thr, i) * (f * (std::abs(wl.z) / pdf));
        out.set(i, go, offset_ray_origin(vv.lane(vv.p, i), vv.lane(vv.n_geo, i), wi), wi, thr, pdf);
    }
}

/// Whether the packet's vertices take the vector form; `live` is then a live lane.
bool vector_vertices(const PathState* state, const PathVertex* v, const bool* alive, int count,
                     int& live) {
    live = -1;
    for (int i = 0; i < count; ++i) {
        if (!alive[i]) continue;
        if (!v[i].model().lambertian() || state[i].sp.shell.technique) return false;
        if (live < 0) live = i;
    }
    return live >= 0;
}

/// Next-event estimation and scattering at the packet's first vertices, whose shading points
/// and BSDFs begin_vertex has set up (the live lanes of `alive`; false for the paths that end
/// here). Each path does what add_light_samples and scatter do, in their order, light by light
/// over the lanes: the shadow rays towards a light whose rays travel together are one packet
/// query. When every live path is at a Lambertian vertex outside a relief shell
/// (vector_vertices), the light samples towards suns and constant skies and the BSDF samples
/// are evaluated in vector form. (The later vertices do not: with a third of a packet's paths
/// still alive at the second vertex, the same steps there made the flat bench 3-7 % slower.)
void shade_first_vertices(const IntegratorContext& ctx, PacketScratch& scratch, bool* alive,
                          int count, PixelSampler* samplers, ThreadState& ts) {
    constexpr int N = Accel::kPacketSize;
    constexpr int depth = 0;
    PathState* state = scratch.state;
    PathVertex* v = scratch.v;
    PendingLight* pending = scratch.pending;
    Ray rays[N];
    uint32_t keys[N];
    // Light samples, light by light: rays towards one light from the points one pixel sees
    // travel together (a packet query), those of an environment scatter (one by one).
    int live;
    const bool vector = vector_vertices(state, v, alive, count, live);
    VectorVertices& vv = scratch.vertices;
    VectorRays& vr = scratch.rays;
    if (vector) {
        vv.gather(state, v, alive, count, live);
        for (int i = 0; i < count; ++i) ts.vector_vertices += alive[i];
    }
    for (size_t k = 0; k < ctx.lights.samples_per_point(); ++k) {
        int which[N], n = 0;
        const LightSet::UniformLight light =
            vector ? ctx.lights.uniform_light(k) : LightSet::UniformLight{};
        if (light.kind != LightSet::UniformLight::Kind::None) {
            using Kind = LightSet::UniformLight::Kind;
            // sample_light's sampler values, then its expressions for all lanes at once.
            float ux[N] = {}, uy[N] = {};
            for (int i = 0; i < count; ++i) samplers[i].skip(alive[i] ? 1 : 0);  // no pick
            if (ctx.lights.reads_position(k))
                PixelSampler::get_2d_lanes(samplers, alive, count, live, ux, uy);
            else
                for (int i = 0; i < count; ++i) samplers[i].skip(alive[i] ? 2 : 0);
            if (light.kind == Kind::Direction)
                vector_light_samples<Kind::Direction>(vv, light, ux, uy, vr);
            else if (light.kind == Kind::Cone)
                vector_light_samples<Kind::Cone>(vv, light, ux, uy, vr);
            else
                vector_light_samples<Kind::Sphere>(vv, light, ux, uy, vr);
            // The lanes whose sample goes on, listed without a branch (a sky's samples below
            // the surface are random), then their shadow rays.
            for (int i = 0; i < count; ++i) {
                which[n] = i;
                n += alive[i] && vr.ok[i] != 0.0f ? 1 : 0;
            }
            for (int j = 0; j < n; ++j) {
                const int i = which[j];
                rays[j] = vr.ray(i);
                pending[i].contribution = vr.colour(i);
                keys[j] = shadow_key(samplers[i].key(), k);
            }
        } else {
            for (int i = 0; i < count; ++i)
                if (alive[i] && sample_light(ctx, state[i], v[i], k, samplers[i], pending[i])) {
                    rays[n] = pending[i].shadow;
                    keys[n] = shadow_key(samplers[i].key(), k);
                    which[n++] = i;
                }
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
    // The BSDF samples.
    if (vector) {
        // scatter: its sampler values, the BSDF samples of all lanes at once, then Russian
        // roulette lane by lane (it draws a value only for the paths that got that far).
        float ux[N], uy[N];
        // The lobe choice, which Lambert does not read, then the direction.
        for (int i = 0; i < count; ++i) samplers[i].skip(alive[i] ? 1 : 0);
        PixelSampler::get_2d_lanes(samplers, alive, count, live, ux, uy);
        vector_scatter(vv, ux, uy, vr);
        for (int i = 0; i < count; ++i) {
            if (!alive[i]) continue;
            PathState& s = state[i];
            alive[i] = vr.ok[i] != 0.0f;
            if (!alive[i]) continue;
            s.throughput = vr.colour(i);
            s.prev_bsdf_pdf = vr.pdf[i];
            s.prev_specular = false;
            if (depth + 1 >= ctx.settings.rr_depth) {  // scatter's Russian roulette
                const float q = std::min(max_component(s.throughput), 0.95f);
                if (samplers[i].get_1d() >= q) {
                    alive[i] = false;
                    continue;
                }
                s.throughput /= q;
            }
            s.ray = vr.ray(i);
        }
    } else {
        for (int i = 0; i < count; ++i)
            alive[i] = alive[i] && scatter(ctx, state[i], v[i], depth, samplers[i]);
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

/// continue_path for the `count` paths of a packet in lockstep, bounce by bounce: at each depth
/// every path traces its ray (one by one), then the cache lines of all their hits are
/// requested before any is shaded, so that the misses of a large mesh overlap instead of
/// following one another. Each path does what continue_path does, in the same order.
void continue_paths(const IntegratorContext& ctx, PacketScratch& scratch, bool* alive, int count,
                    PixelSampler* samplers, ThreadState& ts, SampleRecord* out) {
    constexpr int N = Accel::kPacketSize;
    PathState* state = scratch.state;
    Hit* hits = scratch.hits;
    DrawnValues& drawn = scratch.drawn;
    bool found[N];
    for (int depth = 1;; ++depth) {
        // The live paths' lanes, in lane order: a list rather than a branch per lane and loop
        // (which lanes still live is random, and the branch mispredicted).
        int live[N], n = 0;
        for (int i = 0; i < count; ++i) {
            live[n] = i;
            n += alive[i] ? 1 : 0;
        }
        if (n == 0) break;
        for (int j = 0; j < n; ++j) {
            const int i = live[j];
            if (state[i].in_shell) continue;
            found[i] =
                find_surface(ctx, state[i].ray, samplers[i].key() + uint32_t(depth), ts, hits[i]);
            if (found[i]) prefetch_triangle(ctx.scene, hits[i]);
        }
        // The paths whose rays escaped, which only add what the sky gives them, apart from
        // those at a vertex (a hit, or the next point in a relief shell): again lists, not a
        // branch per lane. Each path's steps stay in their order; only the order of the paths
        // changes, and the escaped ones trace no ray.
        int at_vertex[N], escaped[N], nv = 0, ne = 0;
        for (int j = 0; j < n; ++j) {
            const int i = live[j];
            const bool vertex = state[i].in_shell || found[i];
            at_vertex[nv] = escaped[ne] = i;
            nv += vertex ? 1 : 0;
            ne += vertex ? 0 : 1;
        }
        for (int j = 0; j < nv; ++j) {
            const int i = at_vertex[j];
            if (!state[i].in_shell) prefetch_vertices(ctx.scene, hits[i]);
        }
        for (int j = 0; j < ne; ++j) {
            const int i = escaped[j];
            arrive(ctx, state[i], false, hits[i]);
            alive[i] = false;
        }
        const bool predrawn =
            nv > 0 && draw_vertex_values(ctx, nv, at_vertex[0], count, samplers, drawn);
        for (int j = 0; j < nv; ++j) {
            const int i = at_vertex[j];
            PathState& s = state[i];
            const uint32_t key = samplers[i].key();
            if (!s.in_shell) {
                const bool visible = shade_found_hit(ctx, s.ray, nullptr, key + uint32_t(depth), ts,
                                                     true, hits[i], s.sp);
                if (!arrive(ctx, s, visible, hits[i])) {
                    alive[i] = false;
                    continue;
                }
            }
            // No camera distance: begin_vertex reads it for the first vertex's AOVs only.
            PathVertex& v = scratch.v[i];
            alive[i] = begin_vertex(ctx, s, 0.0f, depth, v, out[i]);
            if (!alive[i]) continue;
            if (predrawn) {
                vec2 u_lights[DrawnValues::kLights];
                for (size_t k = 0; k < ctx.lights.samples_per_point(); ++k)
                    u_lights[k] = vec2(drawn.light_x[k][i], drawn.light_y[k][i]);
                const vec2 u_dir(drawn.dir_x[i], drawn.dir_y[i]);
                add_light_samples(ctx, s, v, samplers[i], ts, u_lights);
                alive[i] = scatter(ctx, s, v, depth, samplers[i], &u_dir);
            } else {
                add_light_samples(ctx, s, v, samplers[i], ts);
                alive[i] = scatter(ctx, s, v, depth, samplers[i]);
            }
        }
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
    Hit* hits = scratch.hits;
    Ray rays[N];
    uint32_t keys[N];
    bool found[N];
    for (int i = 0; i < count; ++i) {
        out[i].coverage = 0.0f;  // record_aovs writes the rest when the camera ray hits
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
    shade_first_vertices(ctx, scratch, alive, count, samplers, ts);
    continue_paths(ctx, scratch, alive, count, samplers, ts, out);
}

}  // namespace relief
