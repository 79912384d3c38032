// renderer/accel/accel.h: ray queries against the scene. The only interface to Embree; the
// implementation (accel.cpp) is the only file in Relief that includes Embree.
#pragma once

#include <memory>

#include "renderer/scene/scene.h"

namespace relief {

struct Ray {
    vec3 origin{0.0f};
    vec3 dir{0.0f, 0.0f, -1.0f};  ///< need not be unit; t is in units of |dir|
    float tmin = 0.0f;
    float tmax = kInfinity;
};

/// The closest hit of a ray.
struct Hit {
    float t = kInfinity;
    uint32_t mesh = 0;       ///< index into Scene::meshes
    uint32_t prim = 0;       ///< triangle index within the mesh
    vec2 barycentric{0.0f};  ///< (b1, b2) of vertices 1 and 2
    vec3 n_geometric{0.0f};  ///< unnormalised cross(p1 - p0, p2 - p0)
    /// On Embree's subdivision surfaces (Mesh::subdiv): prim is the base triangle, and these are
    /// the texture uv and unit smooth base normal interpolated at the hit.
    bool patch = false;
    vec2 patch_uv{0.0f};
    vec3 patch_normal{0.0f};
};

/// Decides whether a hit on an alpha-tested surface counts (stochastic coverage). Called only
/// for meshes whose material is not opaque. Must be thread-safe.
class AnyHitFilter {
  public:
    virtual ~AnyHitFilter() = default;
    virtual bool accept(uint32_t mesh, uint32_t prim, vec2 barycentric, uint32_t ray_key) const = 0;
};

/// A built Embree scene over all meshes of a Scene.
class Accel {
  public:
    /// Builds the BVH (the scene must outlive the Accel: grid hits read its meshes). Embree
    /// device errors become InputError/runtime_error with its message.
    explicit Accel(const Scene& scene);
    ~Accel();
    Accel(const Accel&) = delete;
    Accel& operator=(const Accel&) = delete;

    /// Closest hit; false when the ray escapes. `ray_key` seeds the stochastic alpha test.
    bool intersect(const Ray& ray, Hit& hit, uint32_t ray_key = 0) const;
    /// True when anything blocks the segment [tmin, tmax].
    bool occluded(const Ray& ray, uint32_t ray_key = 0) const;

    /// The most rays a coherent query takes.
    static constexpr int kPacketSize = 16;
    /// Closest hits of up to kPacketSize rays that travel together (the samples of one pixel,
    /// shadow rays to a sun from nearby points): Embree packet queries of packet_width() rays,
    /// which walk the BVH once for all of them. found[i] and hits[i] as intersect() gives
    /// them; `keys` are the rays' alpha keys (used when the rays go one by one).
    void intersect_coherent(const Ray* rays, const uint32_t* keys, int count, Hit* hits,
                            bool* found) const;
    /// occluded() for up to kPacketSize rays that travel together, in packet queries.
    void occluded_coherent(const Ray* rays, const uint32_t* keys, int count, bool* blocked) const;
    /// The rays per packet query: 16 or 8, what this CPU and Embree build trace natively
    /// (RTC_DEVICE_PROPERTY_NATIVE_RAY16/8_SUPPORTED); 1 (one ray at a time) without, on
    /// scenes with alpha geometry (the filter takes one ray and its key per call) and on
    /// scenes with displaced subdivision surfaces (Embree's packet and single-ray hits on
    /// those differ).
    int packet_width() const { return m_packet_width; }
    /// Narrows packet_width() to at most `width` (8 or 1), e.g. to test the narrower paths.
    void limit_packet_width(int width);

    /// Sets the alpha filter (the integrator's); nullptr = all hits count.
    void set_filter(const AnyHitFilter* filter) { m_filter = filter; }
    bool has_alpha_geometry() const { return m_has_alpha; }

    /// Build time in seconds and Embree's memory (its memory monitor: held after the build, and
    /// the peak during it), for reports.
    double build_seconds() const { return m_build_seconds; }
    size_t bytes() const { return m_bytes; }
    size_t peak_bytes() const { return m_peak_bytes; }

  private:
    /// Mesh i as Embree subdivision geometry with the displacement callback (Mesh::subdiv).
    void add_subdiv_geometry(const Scene& scene, size_t i);
    /// One packet query of K (16 or 8) lanes for `count` <= K rays.
    template <int K>
    void intersect_packet_of(const Ray* rays, int count, Hit* hits, bool* found) const;
    template <int K>
    void occluded_packet_of(const Ray* rays, int count, bool* blocked) const;
    struct Impl;
    std::unique_ptr<Impl> m_impl;
    const AnyHitFilter* m_filter = nullptr;
    bool m_has_alpha = false;
    bool m_has_grids = false;
    bool m_has_subdiv = false;
    int m_packet_width = 1;  ///< 16, 8 or 1 (never 0: the coherent queries step by it)
    double m_build_seconds = 0.0;
    size_t m_bytes = 0, m_peak_bytes = 0;
};

}  // namespace relief
