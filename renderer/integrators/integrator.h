// renderer/integrators/integrator.h: what the three integrators share, and their entry points.
#pragma once

#include <cstdint>
#include <vector>

#include "renderer/accel/accel.h"
#include "renderer/film/film.h"
#include "renderer/integrators/camera_ray.h"
#include "renderer/integrators/lights.h"
#include "renderer/integrators/surface.h"
#include "renderer/math/sampler.h"
#include "renderer/shading/shading_point.h"

namespace relief {

/// Read-only state of one render, shared by all threads.
struct IntegratorContext {
    const Scene& scene;
    const Accel& accel;
    const LightSet& lights;
    const RenderSettings& settings;
};

/// A traced ray, recorded for the raw-traversal benchmark.
struct RecordedRay {
    Ray ray;
    bool shadow = false;
    /// On the first ray of a packet query (Accel::*_coherent): the packet's size; 0 otherwise
    /// (rays traced one by one, and the packet's other rays).
    uint8_t packet = 0;
};

/// Per-thread counters (no sharing in the hot loop).
struct ThreadState {
    uint64_t rays = 0;
    uint64_t shadow_rays = 0;
    uint64_t vertices = 0;                       ///< scattering vertices shaded (begin_vertex)
    std::vector<RecordedRay>* record = nullptr;  ///< bench only
    TriangleSetup triangle;  ///< the last triangle shaded (make_shading_point's cache)
};

/// Closest surface the ray sees. Back faces of single-sided materials are culled as glTF
/// requires (the ray continues through them); alpha coverage is the Accel filter's job.
bool find_surface(const IntegratorContext& ctx, Ray ray, uint32_t ray_key, ThreadState& ts,
                  Hit& hit);
/// The closest surface that is there (find_surface, then past hits a parallax technique
/// discarded at its uv border), shaded into `sp` with the detail stack; false when the ray
/// escapes. `differentials` are the camera ray's, or null for secondary rays.
bool find_shading_point(const IntegratorContext& ctx, Ray ray, const CameraRay* differentials,
                        uint32_t ray_key, ThreadState& ts, Hit& hit, ShadingPoint& sp);
/// True when the segment is blocked.
bool is_occluded(const IntegratorContext& ctx, const Ray& ray, uint32_t ray_key, ThreadState& ts);

/// Unidirectional path tracing with next-event estimation and MIS (Veach 1997) for all lights,
/// one sample: trace_paths (path.cpp) with one lane, every ray on its own (`--no-packets`).
void trace_path(const IntegratorContext& ctx, const CameraRay& camera_ray, PixelSampler& sampler,
                ThreadState& ts, SampleRecord& out);
/// The same algorithm for up to Accel::kPacketSize samples of one pixel, in lockstep, with the
/// result trace_path gives each of them:
/// their camera rays are one packet query, and so are the first vertices' shadow rays towards
/// each light whose shadow rays travel together (LightSet::coherent_shadows); the rest of each
/// path is traced one ray at a time. Writes every field of out[i] that Film::add reads (the
/// radiance and coverage, and the AOVs where the camera ray hits), so `out` may hold the last
/// packet's records.
void trace_path_packet(const IntegratorContext& ctx, const CameraRay* camera_rays,
                       PixelSampler* samplers, int count, ThreadState& ts, SampleRecord* out);
/// The seed article's fragment shader: albedo * (max(N.L, 0) * 0.8 + 0.2), primary hit only.
void trace_raster(const IntegratorContext& ctx, const CameraRay& camera_ray, uint32_t sample_key,
                  ThreadState& ts, SampleRecord& out);
/// First-hit attributes only (no lighting; beauty = 0, coverage set).
void trace_aov(const IntegratorContext& ctx, const CameraRay& camera_ray, uint32_t sample_key,
               ThreadState& ts, SampleRecord& out);

/// Fills the AOV fields of `out` from the first visible shading point; `distance` is the camera
/// distance of the base hit (the technique's depth offset is added to it).
void record_aovs(const ShadingPoint& sp, float distance, const Color& albedo, SampleRecord& out);

}  // namespace relief
