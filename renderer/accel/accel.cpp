// renderer/accel/accel.cpp: Embree 3 triangle scene, one geometry per Mesh (world space).
#include "renderer/accel/accel.h"

#include <embree3/rtcore.h>

#include <chrono>
#include <stdexcept>
#include <string>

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

void alpha_filter(const RTCFilterFunctionNArguments* args) {
    const auto* ctx = reinterpret_cast<const FilterContext*>(args->context);
    if (!ctx->filter) return;
    // Single rays only (rtcIntersect1/rtcOccluded1): N == 1.
    RTCHit hit = rtcGetHitFromHitN(args->hit, args->N, 0);
    const uint32_t mesh = hit.geomID;
    if (!ctx->filter->accept(mesh, hit.primID, vec2(hit.u, hit.v), ctx->ray_key))
        args->valid[0] = 0;
}

}  // namespace

struct Accel::Impl {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    std::string last_error;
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
    m_impl->scene = rtcNewScene(m_impl->device);
    rtcSetSceneBuildQuality(m_impl->scene, RTC_BUILD_QUALITY_HIGH);
    rtcSetSceneFlags(m_impl->scene, RTC_SCENE_FLAG_NONE);
    for (size_t i = 0; i < scene.meshes.size(); ++i) {
        const Mesh& mesh = scene.meshes[i];
        RTCGeometry geom = rtcNewGeometry(m_impl->device, RTC_GEOMETRY_TYPE_TRIANGLE);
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
        auto* indices = static_cast<uint32_t*>(
            rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                    3 * sizeof(uint32_t), mesh.triangle_count()));
        m_impl->check("index buffer");
        std::copy(mesh.indices.begin(), mesh.indices.end(), indices);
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
    m_build_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

Accel::~Accel() {
    if (m_impl->scene) rtcReleaseScene(m_impl->scene);
    if (m_impl->device) rtcReleaseDevice(m_impl->device);
}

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
    hit.t = rh.ray.tfar;
    hit.mesh = rh.hit.geomID;
    hit.prim = rh.hit.primID;
    hit.barycentric = vec2(rh.hit.u, rh.hit.v);
    hit.n_geometric = vec3(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
    return true;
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
