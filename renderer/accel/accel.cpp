// renderer/accel/accel.cpp: Embree 3 triangle scene, one geometry per Mesh (world space).
#include "renderer/accel/accel.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <string>

#include "renderer/shading/height_source.h"

namespace relief {

namespace {

void device_error(void* user, RTCError code, const char* message) {
    // Recorded and rethrown after the call that failed (Embree may call this from any thread).
    auto* last = static_cast<std::string*>(user);
    *last = "Embree error " + std::to_string(int(code)) + ": " + (message ? message : "");
}

/// The intersection context extended with what the filter callback needs (Embree's
/// recommended way to pass per-ray data to filters).
struct FilterContext {
    RTCIntersectContext context;
    const AnyHitFilter* filter;
    uint32_t ray_key;
};

/// A hit on an Embree grid (grid index, u and v across the whole grid) as the triangle of
/// Mesh::indices Embree intersected: cells split into (v0, v1, v3) and (v2, v3, v1) with v0 = (i,
/// j), v1 = (i+1, j), v2 = (i+1, j+1), v3 = (i, j+1); the second's u, v are 1 - its barycentrics.
void grid_hit_to_triangle(const Mesh& mesh, uint32_t grid_id, float u, float v, uint32_t& prim,
                          vec2& barycentric) {
    const Mesh::Grid& g = mesh.grids[grid_id];
    const float x = u * float(g.width - 1), y = v * float(g.height - 1);
    const int i = std::clamp(int(x), 0, int(g.width) - 2);
    const int j = std::clamp(int(y), 0, int(g.height) - 2);
    const float fu = std::clamp(x - float(i), 0.0f, 1.0f),
                fv = std::clamp(y - float(j), 0.0f, 1.0f);
    const uint32_t cell = g.first_triangle + 2 * (uint32_t(j) * (g.width - 1) + uint32_t(i));
    if (fu + fv <= 1.0f) {
        prim = cell;
        barycentric = vec2(fu, fv);
    } else {
        prim = cell + 1;
        barycentric = vec2(1.0f - fu, 1.0f - fv);
    }
}

void alpha_filter(const RTCFilterFunctionNArguments* args) {
    const auto* ctx = reinterpret_cast<const FilterContext*>(args->context);
    if (!ctx->filter) return;
    // Single rays only (rtcIntersect1/rtcOccluded1): N == 1.
    RTCHit hit = rtcGetHitFromHitN(args->hit, args->N, 0);
    const uint32_t mesh = hit.geomID;
    uint32_t prim = hit.primID;
    vec2 bary(hit.u, hit.v);
    const Scene* scene = static_cast<const Scene*>(args->geometryUserPtr);
    if (scene && !scene->meshes[mesh].grids.empty())
        grid_hit_to_triangle(scene->meshes[mesh], hit.primID, hit.u, hit.v, prim, bary);
    if (!ctx->filter->accept(mesh, prim, bary, ctx->ray_key)) args->valid[0] = 0;
}

/// Embree's displacement callback for Mesh::subdiv: each point of Embree's tessellation (patch
/// coordinates of a base triangle) moves by (h - m) D along the interpolated welded normal, h
/// read at the interpolated face-varying uv, or shared across a uv seam on base edges and
/// corners (SubdivDisplacement::height_at). rtcInterpolate reads the undisplaced base surface.
void displace_subdiv(const RTCDisplacementFunctionNArguments* args) {
    const auto* sd = static_cast<const SubdivDisplacement*>(args->geometryUserPtr);
    const HeightSource& height = *sd->height;
    const float D = height.scale(), m = height.midlevel();
    for (unsigned i = 0; i < args->N; ++i) {
        float uv[2], n[3];
        rtcInterpolate0(args->geometry, args->primID, args->u[i], args->v[i],
                        RTC_BUFFER_TYPE_VERTEX_ATTRIBUTE, 0, uv, 2);
        rtcInterpolate0(args->geometry, args->primID, args->u[i], args->v[i],
                        RTC_BUFFER_TYPE_VERTEX_ATTRIBUTE, 1, n, 3);
        vec3 dir(n[0], n[1], n[2]);
        const float len = glm::length(dir);
        dir = len > 0.0f ? dir / len : vec3(args->Ng_x[i], args->Ng_y[i], args->Ng_z[i]);
        const vec3 p(args->P_x[i], args->P_y[i], args->P_z[i]);
        const float d = (sd->height_at(args->primID, p, vec2(uv[0], uv[1])) - m) * D;
        args->P_x[i] += dir.x * d;
        args->P_y[i] += dir.y * d;
        args->P_z[i] += dir.z * d;
    }
}

/// Copies `data` into a new Embree buffer. Vertex data gets one zeroed element after the last:
/// Embree reads whole SIMD lanes (16 bytes) even of 8-byte uv attributes, and garbage there trips
/// its assertions on the subdivision 1-ring. (Face, index and level buffers keep their counts.)
template <class T>
void copy_buffer(RTCGeometry geom, RTCBufferType type, unsigned slot, RTCFormat format,
                 const std::vector<T>& data) {
    const bool vertex_data =
        type == RTC_BUFFER_TYPE_VERTEX || type == RTC_BUFFER_TYPE_VERTEX_ATTRIBUTE;
    const size_t count = data.size() + (vertex_data ? 1 : 0);
    auto* dst = static_cast<unsigned char*>(
        rtcSetNewGeometryBuffer(geom, type, slot, format, sizeof(T), count));
    if (!dst) return;
    std::memcpy(dst, data.data(), data.size() * sizeof(T));
    if (vertex_data) std::memset(dst + data.size() * sizeof(T), 0, sizeof(T));
}

/// Embree's memory monitor: the bytes it holds (allocations minus frees), and the peak.
bool memory_monitor(void* user, ssize_t bytes, bool /*post*/) {
    auto* m = static_cast<std::pair<std::atomic<int64_t>, std::atomic<int64_t>>*>(user);
    const int64_t now = m->first.fetch_add(int64_t(bytes)) + int64_t(bytes);
    int64_t peak = m->second.load();
    while (now > peak && !m->second.compare_exchange_weak(peak, now)) {
    }
    return true;
}

}  // namespace

struct Accel::Impl {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    std::vector<RTCGeometry> subdiv;  ///< per mesh: its subdivision geometry (retained), or null
    const Scene* source = nullptr;
    std::string last_error;
    std::pair<std::atomic<int64_t>, std::atomic<int64_t>> memory{0, 0};  // current, peak
    void check(const char* what) {
        if (!last_error.empty()) {
            const std::string msg = std::string(what) + ": " + last_error;
            last_error.clear();
            throw std::runtime_error(msg);
        }
    }
};

Accel::Accel(const Scene& scene) : m_impl(std::make_unique<Impl>()) {
    const auto start = std::chrono::steady_clock::now();
    m_impl->device = rtcNewDevice("threads=0");
    if (!m_impl->device)
        throw std::runtime_error("cannot create the Embree device (error " +
                                 std::to_string(int(rtcGetDeviceError(nullptr))) + ")");
    rtcSetDeviceErrorFunction(m_impl->device, device_error, &m_impl->last_error);
    rtcSetDeviceMemoryMonitorFunction(m_impl->device, memory_monitor, &m_impl->memory);
    m_impl->source = &scene;
    m_impl->scene = rtcNewScene(m_impl->device);
    // Displaced surfaces (and high-poly ground truths, Mesh::displaced) must be closed for
    // every ray: Embree's robust mode stops rays from slipping through shared edges (without
    // it, 1 to 3 of 200 000 rays from inside a displaced cube escape). It costs a few percent,
    // so only then.
    const bool robust = std::any_of(scene.meshes.begin(), scene.meshes.end(),
                                    [](const Mesh& m) { return m.displaced; });
    rtcSetSceneFlags(m_impl->scene, robust ? RTC_SCENE_FLAG_ROBUST : RTC_SCENE_FLAG_NONE);
    // HIGH (spatial splits) pays off on ordinary meshes; on millions of small, evenly sized
    // micro-triangles MEDIUM builds in 0.4 s instead of 0.6 s (2 M) and renders as fast.
    rtcSetSceneBuildQuality(m_impl->scene,
                            robust ? RTC_BUILD_QUALITY_MEDIUM : RTC_BUILD_QUALITY_HIGH);
    m_impl->subdiv.assign(scene.meshes.size(), nullptr);
    for (size_t i = 0; i < scene.meshes.size(); ++i) {
        const Mesh& mesh = scene.meshes[i];
        if (mesh.subdiv) {
            add_subdiv_geometry(scene, i);
            continue;
        }
        const bool grid = !mesh.grids.empty();
        if (grid) m_has_grids = true;
        RTCGeometry geom = rtcNewGeometry(
            m_impl->device, grid ? RTC_GEOMETRY_TYPE_GRID : RTC_GEOMETRY_TYPE_TRIANGLE);
        if (mesh.padded) {
            // The scene outlives the Accel and its last vertex is padding: Embree reads the
            // positions in place (the displaced grids' largest array, not copied twice).
            rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                       mesh.positions.data(), 0, sizeof(vec3),
                                       mesh.positions.size() - 1);
            m_impl->check("vertex buffer");
        } else {
            // Embree-owned buffers: Embree may read 4 bytes past the last vertex, which a shared
            // std::vector<vec3> does not allow, so positions and indices are copied once.
            auto* vertices = static_cast<float*>(
                rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                        3 * sizeof(float), mesh.positions.size()));
            m_impl->check("vertex buffer");
            for (size_t v = 0; v < mesh.positions.size(); ++v) {
                vertices[3 * v + 0] = mesh.positions[v].x;
                vertices[3 * v + 1] = mesh.positions[v].y;
                vertices[3 * v + 2] = mesh.positions[v].z;
            }
        }
        if (grid) {
            // Grids reference the vertex buffer directly (no index buffer, no copies inside
            // Embree): the memory-compact form of a displaced surface.
            auto* grids = static_cast<RTCGrid*>(
                rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_GRID, 0, RTC_FORMAT_GRID,
                                        sizeof(RTCGrid), mesh.grids.size()));
            m_impl->check("grid buffer");
            for (size_t g = 0; g < mesh.grids.size(); ++g) {
                grids[g].startVertexID = mesh.grids[g].first_vertex;
                grids[g].stride = mesh.grids[g].width;
                grids[g].width = uint16_t(mesh.grids[g].width);
                grids[g].height = uint16_t(mesh.grids[g].height);
            }
            rtcSetGeometryUserData(geom, const_cast<Scene*>(&scene));
        } else {
            auto* indices = static_cast<uint32_t*>(
                rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                        3 * sizeof(uint32_t), mesh.triangle_count()));
            m_impl->check("index buffer");
            std::copy(mesh.indices.begin(), mesh.indices.end(), indices);
        }
        const Material& material = scene.materials.at(size_t(mesh.material));
        if (material.alpha_mode != AlphaMode::Opaque) {
            rtcSetGeometryIntersectFilterFunction(geom, alpha_filter);
            rtcSetGeometryOccludedFilterFunction(geom, alpha_filter);
            m_has_alpha = true;
        }
        rtcCommitGeometry(geom);
        rtcAttachGeometryByID(m_impl->scene, geom, unsigned(i));
        rtcReleaseGeometry(geom);
        m_impl->check("geometry");
    }
    rtcCommitScene(m_impl->scene);
    m_impl->check("building the BVH");
    // Packet queries at the width this CPU and Embree build trace natively (AVX-512: 16,
    // AVX: 8), else one ray at a time. Never with alpha geometry, whose filter takes one ray
    // (and one ray key) per call, nor with displaced subdivision surfaces: Embree's packet
    // traversal of those finds points that differ from its single-ray ones by up to 3e-4 of
    // the image (21 % of the values of Displacement.PacketQueriesTraceTheSameImage), and the
    // ground truth must not depend on how its rays were grouped.
    if (!m_has_alpha && !m_has_subdiv) {
        if (rtcGetDeviceProperty(m_impl->device, RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED))
            m_packet_width = 16;
        else if (rtcGetDeviceProperty(m_impl->device, RTC_DEVICE_PROPERTY_NATIVE_RAY8_SUPPORTED))
            m_packet_width = 8;
    }
    m_build_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    m_bytes = size_t(std::max<int64_t>(0, m_impl->memory.first.load()));
    m_peak_bytes = size_t(std::max<int64_t>(0, m_impl->memory.second.load()));
}

void Accel::add_subdiv_geometry(const Scene& scene, size_t i) {
    const Mesh& mesh = scene.meshes[i];
    const SubdivDisplacement& sd = *mesh.subdiv;
    RTCGeometry geom = rtcNewGeometry(m_impl->device, RTC_GEOMETRY_TYPE_SUBDIVISION);
    m_impl->check("subdivision geometry");
    const std::vector<uint32_t> faces(mesh.triangle_count(), 3u);
    copy_buffer(geom, RTC_BUFFER_TYPE_FACE, 0, RTC_FORMAT_UINT, faces);
    // Topology 0: welded vertices (one surface across uv seams); topology 1: the mesh's own
    // indices, for the face-varying uvs.
    rtcSetGeometryTopologyCount(geom, 2);
    copy_buffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT, sd.welded);
    copy_buffer(geom, RTC_BUFFER_TYPE_INDEX, 1, RTC_FORMAT_UINT, mesh.indices);
    copy_buffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, mesh.positions);
    copy_buffer(geom, RTC_BUFFER_TYPE_LEVEL, 0, RTC_FORMAT_FLOAT, sd.edge_levels);
    rtcSetGeometryVertexAttributeCount(geom, 2);
    copy_buffer(geom, RTC_BUFFER_TYPE_VERTEX_ATTRIBUTE, 0, RTC_FORMAT_FLOAT2, sd.uvs);
    copy_buffer(geom, RTC_BUFFER_TYPE_VERTEX_ATTRIBUTE, 1, RTC_FORMAT_FLOAT3, sd.welded_normals);
    rtcSetGeometryVertexAttributeTopology(geom, 0, 1);
    rtcSetGeometryVertexAttributeTopology(geom, 1, 0);
    // Pinned: the base stays the triangle mesh (no Catmull-Clark rounding), uvs linear.
    rtcSetGeometrySubdivisionMode(geom, 0, RTC_SUBDIVISION_MODE_PIN_ALL);
    rtcSetGeometrySubdivisionMode(geom, 1, RTC_SUBDIVISION_MODE_PIN_ALL);
    rtcSetGeometryUserData(geom, const_cast<SubdivDisplacement*>(&sd));
    rtcSetGeometryDisplacementFunction(geom, displace_subdiv);
    m_impl->check("subdivision buffers");
    rtcCommitGeometry(geom);
    rtcAttachGeometryByID(m_impl->scene, geom, unsigned(i));
    m_impl->subdiv[i] = geom;  // kept for rtcInterpolate at hits; released with the Accel
    m_has_subdiv = true;
    m_impl->check("subdivision geometry");
}

Accel::~Accel() {
    for (RTCGeometry g : m_impl->subdiv)
        if (g) rtcReleaseGeometry(g);
    if (m_impl->scene) rtcReleaseScene(m_impl->scene);
    if (m_impl->device) rtcReleaseDevice(m_impl->device);
}

namespace {

/// Hit from Embree's closest-hit fields: grid hits as their triangle, subdivision hits with
/// the interpolated uv and base normal.
void fill_hit(const Scene& scene, const std::vector<RTCGeometry>& subdiv, bool has_grids,
              bool has_subdiv, float t, uint32_t geom_id, uint32_t prim_id, float u, float v,
              const vec3& ng, Hit& hit) {
    hit.t = t;
    hit.mesh = geom_id;
    hit.prim = prim_id;
    hit.barycentric = vec2(u, v);
    if (has_grids && !scene.meshes[geom_id].grids.empty())
        grid_hit_to_triangle(scene.meshes[geom_id], prim_id, u, v, hit.prim, hit.barycentric);
    hit.n_geometric = ng;
    hit.patch = false;
    if (has_subdiv && subdiv[geom_id]) {
        RTCGeometry geom = subdiv[geom_id];
        float uv[2], n[3];
        rtcInterpolate0(geom, prim_id, u, v, RTC_BUFFER_TYPE_VERTEX_ATTRIBUTE, 0, uv, 2);
        rtcInterpolate0(geom, prim_id, u, v, RTC_BUFFER_TYPE_VERTEX_ATTRIBUTE, 1, n, 3);
        hit.patch = true;
        hit.patch_uv = vec2(uv[0], uv[1]);
        const vec3 nv(n[0], n[1], n[2]);
        const float len = glm::length(nv);
        hit.patch_normal = len > 0.0f ? nv / len : vec3(0.0f);
    }
}

/// Embree's packet of K rays from the first `count` (later lanes invalid, copies of the first).
template <int K>
void fill_packet(const Ray* rays, int count, int* valid, RTCRayNt<K>& r) {
    for (int i = 0; i < K; ++i) {
        const Ray& ray = rays[i < count ? i : 0];
        valid[i] = i < count ? -1 : 0;
        r.org_x[i] = ray.origin.x;
        r.org_y[i] = ray.origin.y;
        r.org_z[i] = ray.origin.z;
        r.dir_x[i] = ray.dir.x;
        r.dir_y[i] = ray.dir.y;
        r.dir_z[i] = ray.dir.z;
        r.tnear[i] = ray.tmin;
        r.tfar[i] = ray.tmax;
        r.time[i] = 0.0f;
        r.mask[i] = 0xFFFFFFFFu;
        r.id[i] = unsigned(i);
        r.flags[i] = 0;
    }
}

/// The context of a packet query: coherent rays, and no alpha filter (packets are only made
/// for scenes without alpha geometry; the filter callback reads this as a FilterContext).
FilterContext packet_context() {
    FilterContext ctx;
    rtcInitIntersectContext(&ctx.context);
    ctx.context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    ctx.filter = nullptr;
    ctx.ray_key = 0;
    return ctx;
}

// Embree's packet queries by width (RTCRayHitNt<K> has the layout of RTCRayHit8/16).
void intersect_packet(const int* valid, RTCScene scene, RTCIntersectContext* context,
                      RTCRayHitNt<16>& rh) {
    rtcIntersect16(valid, scene, context, reinterpret_cast<RTCRayHit16*>(&rh));
}
void intersect_packet(const int* valid, RTCScene scene, RTCIntersectContext* context,
                      RTCRayHitNt<8>& rh) {
    rtcIntersect8(valid, scene, context, reinterpret_cast<RTCRayHit8*>(&rh));
}
void occluded_packet(const int* valid, RTCScene scene, RTCIntersectContext* context,
                     RTCRayNt<16>& r) {
    rtcOccluded16(valid, scene, context, reinterpret_cast<RTCRay16*>(&r));
}
void occluded_packet(const int* valid, RTCScene scene, RTCIntersectContext* context,
                     RTCRayNt<8>& r) {
    rtcOccluded8(valid, scene, context, reinterpret_cast<RTCRay8*>(&r));
}

}  // namespace

bool Accel::intersect(const Ray& ray, Hit& hit, uint32_t ray_key) const {
    FilterContext ctx;
    rtcInitIntersectContext(&ctx.context);
    ctx.filter = m_filter;
    ctx.ray_key = ray_key;
    RTCRayHit rh;
    rh.ray.org_x = ray.origin.x;
    rh.ray.org_y = ray.origin.y;
    rh.ray.org_z = ray.origin.z;
    rh.ray.dir_x = ray.dir.x;
    rh.ray.dir_y = ray.dir.y;
    rh.ray.dir_z = ray.dir.z;
    rh.ray.tnear = ray.tmin;
    rh.ray.tfar = ray.tmax;
    rh.ray.time = 0.0f;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(m_impl->scene, &ctx.context, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
    fill_hit(*m_impl->source, m_impl->subdiv, m_has_grids, m_has_subdiv, rh.ray.tfar, rh.hit.geomID,
             rh.hit.primID, rh.hit.u, rh.hit.v, vec3(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z), hit);
    return true;
}

template <int K>
void Accel::intersect_packet_of(const Ray* rays, int count, Hit* hits, bool* found) const {
    FilterContext ctx = packet_context();
    alignas(64) int valid[K];
    alignas(64) RTCRayHitNt<K> rh;
    fill_packet<K>(rays, count, valid, rh.ray);
    for (int i = 0; i < K; ++i) {
        rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
    }
    intersect_packet(valid, m_impl->scene, &ctx.context, rh);
    for (int i = 0; i < count; ++i) {
        found[i] = rh.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID;
        if (!found[i]) continue;
        fill_hit(*m_impl->source, m_impl->subdiv, m_has_grids, m_has_subdiv, rh.ray.tfar[i],
                 rh.hit.geomID[i], rh.hit.primID[i], rh.hit.u[i], rh.hit.v[i],
                 vec3(rh.hit.Ng_x[i], rh.hit.Ng_y[i], rh.hit.Ng_z[i]), hits[i]);
    }
}

template <int K>
void Accel::occluded_packet_of(const Ray* rays, int count, bool* blocked) const {
    FilterContext ctx = packet_context();
    alignas(64) int valid[K];
    alignas(64) RTCRayNt<K> r;
    fill_packet<K>(rays, count, valid, r);
    occluded_packet(valid, m_impl->scene, &ctx.context, r);
    for (int i = 0; i < count; ++i) blocked[i] = r.tfar[i] < 0.0f;
}

void Accel::intersect_coherent(const Ray* rays, const uint32_t* keys, int count, Hit* hits,
                               bool* found) const {
    for (int first = 0; first < count; first += m_packet_width) {
        const int n = std::min(m_packet_width, count - first);
        if (n == 1) {
            found[first] = intersect(rays[first], hits[first], keys[first]);
        } else if (m_packet_width == 16) {
            intersect_packet_of<16>(rays + first, n, hits + first, found + first);
        } else {
            intersect_packet_of<8>(rays + first, n, hits + first, found + first);
        }
    }
}

void Accel::occluded_coherent(const Ray* rays, const uint32_t* keys, int count,
                              bool* blocked) const {
    for (int first = 0; first < count; first += m_packet_width) {
        const int n = std::min(m_packet_width, count - first);
        if (n == 1) {
            blocked[first] = occluded(rays[first], keys[first]);
        } else if (m_packet_width == 16) {
            occluded_packet_of<16>(rays + first, n, blocked + first);
        } else {
            occluded_packet_of<8>(rays + first, n, blocked + first);
        }
    }
}

void Accel::limit_packet_width(int width) {
    if (width < m_packet_width) m_packet_width = width >= 16 ? 16 : width >= 8 ? 8 : 1;
}

bool Accel::occluded(const Ray& ray, uint32_t ray_key) const {
    FilterContext ctx;
    rtcInitIntersectContext(&ctx.context);
    ctx.filter = m_filter;
    ctx.ray_key = ray_key;
    RTCRay r;
    r.org_x = ray.origin.x;
    r.org_y = ray.origin.y;
    r.org_z = ray.origin.z;
    r.dir_x = ray.dir.x;
    r.dir_y = ray.dir.y;
    r.dir_z = ray.dir.z;
    r.tnear = ray.tmin;
    r.tfar = ray.tmax;
    r.time = 0.0f;
    r.mask = 0xFFFFFFFFu;
    r.id = 0;
    r.flags = 0;
    rtcOccluded1(m_impl->scene, &ctx.context, &r);
    return r.tfar < 0.0f;
}

}  // namespace relief
