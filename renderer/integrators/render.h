// renderer/integrators/render.h: rendering a scene into a Film, in parallel over tiles.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "renderer/accel/accel.h"
#include "renderer/film/film.h"
#include "renderer/integrators/integrator.h"

namespace relief {

/// What a render did, for the summary line and the EXR header.
struct RenderStats {
    double seconds = 0.0;        ///< rendering only (not loading or BVH build)
    double build_seconds = 0.0;  ///< BVH build
    size_t bvh_bytes = 0;        ///< Embree's memory after the build (its memory monitor)
    std::string displacement;    ///< DisplacementStats::summary() of the scene, if displaced
    uint64_t samples = 0;
    uint64_t rays = 0;             ///< closest-hit rays
    uint64_t shadow_rays = 0;      ///< occlusion rays
    uint64_t vertices = 0;         ///< path integrator: scattering vertices shaded
    uint64_t texture_lookups = 0;  ///< TextureStore lookups (not the ones a hit repeats)
    uint64_t height_lookups = 0;   ///< height field evaluations (bump, parallax, ...)
    /// Their estimated time summed over the threads, from one lookup in kTimedEvery.
    uint64_t texture_lookup_ns = 0, height_lookup_ns = 0;
    uint64_t bad_samples = 0;    ///< NaN/Inf radiance samples (discarded)
    int bad_x = -1, bad_y = -1;  ///< first pixel with a bad sample
    std::string camera;
};

/// Options that do not change the image.
struct RenderOptions {
    int threads = 0;  ///< 0 = all cores
    /// Called with the completed fraction, from whichever thread finished a tile (serialised).
    std::function<void(double)> progress;
    /// When set, every ray traced is appended here (bench); one vector per tile, in tile order.
    std::vector<std::vector<RecordedRay>>* record = nullptr;
    /// Path integrator: trace each pixel's camera rays, and its first vertices' shadow rays
    /// to coherent lights, as packet queries (trace_path_packet). Off: one ray at a time, for
    /// benchmarks; the image is the same up to Embree's rounding.
    bool packets = true;
    /// Render only rows [row_begin, row_end) of the image (row_end -1: to the bottom): one band
    /// of `relief render --tile I/N`. Every pixel is computed as in the whole image (its
    /// samples depend on the seed and the pixel only), so bands merge into the same pixels.
    int row_begin = 0, row_end = -1;
    /// Take only samples [sample_begin, sample_end) of each pixel's settings.spp (sample_end
    /// -1: to the last): one part of `relief render --spp-range`. The samples are the ones the
    /// whole render takes, and the film's exact sums (PixelSums) add up across parts to the
    /// whole render's pixels, bit for bit.
    int sample_begin = 0, sample_end = -1;
    /// Keep the exact sums in the film (Film::keeps_sums), for writing a part of the samples.
    bool keep_sums = false;
    /// render_bands: rows per band (0: the whole row range in one band).
    int band_rows = 0;
};

/// The rows [begin, end) of band `index` of `count` equal horizontal bands of an image
/// `height` rows tall (the first rows go to the first bands when it does not divide).
std::pair<int, int> tile_rows(int index, int count, int height);

/// Picks the camera named (or numbered) in settings.camera; a framing camera when the scene
/// has none. Throws InputError naming the cameras that exist when the name is unknown.
Camera select_camera(const Scene& scene, const RenderSettings& settings);

/// OpenEXR's camera matrices (film.h) of `camera` rendering a width x height image, as
/// PinholeCamera projects it.
ExrCameraMatrices exr_camera_matrices(const Camera& camera, int width, int height);

/// Renders the scene with the settings' integrator. Deterministic: the same settings give a
/// bit-identical film for any thread count. Installs the material alpha filter on `accel`
/// for the duration of the call. Refuses (InputError) a film this machine cannot hold.
Film render(const Scene& scene, Accel& accel, const RenderSettings& settings,
            const RenderOptions& options, RenderStats& stats);

/// render() in bands of options.band_rows rows, top to bottom, each band's film handed to
/// `band_done` when it is finished; the next band reuses its memory, so that memory holds one
/// band and an image of any size renders (16384 x 16384 in bands of 64 rows holds 0.1 GB of
/// film). The pixels are the ones render() gives. band_done may swap the film with another made
/// like the first band (BackgroundBandWriter does), or take it (move from it) after the last.
void render_bands(const Scene& scene, Accel& accel, const RenderSettings& settings,
                  const RenderOptions& options, RenderStats& stats,
                  const std::function<void(Film&)>& band_done);

}  // namespace relief
