// renderer/integrators/render.cpp: the tile loop and camera selection (the pixel filter and
// the camera samples are in camera_ray.h).
#include "renderer/integrators/render.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <optional>
#include <stdexcept>

#include "renderer/shading/plugin.h"
#include "renderer/util/error.h"
#include "renderer/util/lookups.h"
#include "renderer/util/memory.h"

namespace relief {

namespace {

constexpr int kTileSize = 16;

/// glTF alpha coverage at a hit: MASK compares with the cutoff, BLEND is stochastic
/// (accepted with probability alpha, decided by a hash of the ray and the triangle).
class MaterialAlphaFilter final : public AnyHitFilter {
  public:
    explicit MaterialAlphaFilter(const Scene& scene) : m_scene(scene) {}
    bool accept(uint32_t mesh_index, uint32_t prim, vec2 barycentric,
                uint32_t ray_key) const override {
        const Mesh& mesh = m_scene.meshes[mesh_index];
        const Material& material = m_scene.materials[size_t(mesh.material)];
        if (material.alpha_mode == AlphaMode::Opaque) return true;
        ShadingPoint sp;
        sp.mesh = &mesh;
        sp.material = &material;
        sp.textures = m_scene.textures.get();
        sp.prim = prim;
        sp.barycentric = barycentric;
        const float b1 = barycentric.x, b2 = barycentric.y, b0 = 1.0f - b1 - b2;
        const glm::uvec3 idx = mesh.triangle(prim);
        sp.uv_count = int(std::min<size_t>(mesh.uvs.size(), kMaxUvSets));
        for (int s = 0; s < kMaxUvSets; ++s) sp.uv[s] = sp.duv_dx[s] = sp.duv_dy[s] = vec2(0.0f);
        for (int s = 0; s < sp.uv_count; ++s) {
            const auto& uv = mesh.uvs[size_t(s)];
            sp.uv[s] = b0 * uv[idx[0]] + b1 * uv[idx[1]] + b2 * uv[idx[2]];
        }
        BsdfInstance bsdf;
        material.bsdf->setup(sp, bsdf);
        if (material.alpha_mode == AlphaMode::Mask) return bsdf.opacity >= material.alpha_cutoff;
        const uint32_t h = hash_combine(hash_combine(ray_key, mesh_index), prim);
        return u32_to_unit_float(h) < bsdf.opacity;
    }

  private:
    const Scene& m_scene;
};

}  // namespace

Camera select_camera(const Scene& scene, const RenderSettings& settings) {
    const float aspect = float(settings.width) / float(settings.height);
    if (scene.cameras.empty()) {
        if (!settings.camera.empty() && settings.camera != "framing" && settings.camera != "0")
            throw InputError(scene.source + ": --camera " + settings.camera +
                             ": the scene has no cameras (only the automatic \"framing\" one)");
        return make_framing_camera(scene, aspect);
    }
    if (settings.camera.empty())
        return scene.cameras.front().framing ? make_framing_camera(scene, aspect)
                                             : scene.cameras.front();
    if (settings.camera == "framing") return make_framing_camera(scene, aspect);
    for (const Camera& c : scene.cameras)
        if (c.name == settings.camera) return c;
    char* end = nullptr;
    const long index = std::strtol(settings.camera.c_str(), &end, 10);
    if (end && *end == '\0' && index >= 0 && size_t(index) < scene.cameras.size())
        return scene.cameras[size_t(index)];
    std::string names;
    for (size_t i = 0; i < scene.cameras.size(); ++i)
        names += (i ? ", " : "") + std::to_string(i) + " \"" + scene.cameras[i].name + "\"";
    throw InputError(scene.source + ": --camera " + settings.camera +
                     ": no such camera; the scene has " + names + " (and \"framing\")");
}

ExrCameraMatrices exr_camera_matrices(const Camera& camera, int width, int height) {
    const mat3 rot(camera.camera_to_world);
    const vec3 right = glm::normalize(rot[0]), up = glm::normalize(rot[1]);
    const vec3 forward = -glm::normalize(rot[2]);
    const vec3 origin(camera.camera_to_world[3]);
    ExrCameraMatrices m;
    // Rows right, up, forward (glm indexes [column][row]).
    for (int c = 0; c < 3; ++c) {
        m.world_to_camera[c][0] = right[c];
        m.world_to_camera[c][1] = up[c];
        m.world_to_camera[c][2] = forward[c];
    }
    m.world_to_camera[3] =
        vec4(-glm::dot(right, origin), -glm::dot(up, origin), -glm::dot(forward, origin), 1.0f);
    // A camera-space point (x, y, z) lands at x_ndc = 0.5 + 0.5 x / (z tan_h) and
    // y_ndc = 0.5 - 0.5 y / (z tan_v); with w = z both are linear in (x, y, z).
    const float tan_v = std::tan(0.5f * camera.yfov);
    const float tan_h = tan_v * float(width) / float(height);
    mat4 ndc(0.0f);
    ndc[0][0] = 0.5f / tan_h;
    ndc[1][1] = -0.5f / tan_v;
    ndc[2][0] = 0.5f;
    ndc[2][1] = 0.5f;
    ndc[2][2] = 1.0f;
    ndc[2][3] = 1.0f;  // w = z
    m.world_to_ndc = ndc * m.world_to_camera;
    return m;
}

std::pair<int, int> tile_rows(int index, int count, int height) {
    const auto start = [&](int i) { return int(int64_t(height) * i / count); };
    return {start(index), start(index + 1)};
}

Film render(const Scene& scene, Accel& accel, const RenderSettings& settings,
            const RenderOptions& options, RenderStats& stats) {
    RenderOptions one_band = options;
    one_band.band_rows = 0;
    std::optional<Film> film;
    render_bands(scene, accel, settings, one_band, stats, [&](Film& f) { film = std::move(f); });
    return std::move(*film);
}

void render_bands(const Scene& scene, Accel& accel, const RenderSettings& settings,
                  const RenderOptions& options, RenderStats& stats,
                  const std::function<void(Film&)>& band_done) {
    if (options.sample_begin % PixelSums::kBlock != 0 ||
        (options.sample_end >= 0 && options.sample_end % PixelSums::kBlock != 0 &&
         options.sample_end != settings.spp))
        throw std::invalid_argument("render: a sample range must be whole blocks of samples");
    const Camera camera = select_camera(scene, settings);
    const PinholeCamera pinhole(camera, settings.width, settings.height,
                                footprint_scale(settings.texture_filter, settings.spp));
    const LightSet lights(scene);
    const MaterialAlphaFilter alpha(scene);
    accel.set_filter(&alpha);
    const IntegratorContext ctx{scene, accel, lights, settings};

    const int row_begin = std::clamp(options.row_begin, 0, settings.height);
    const int row_end = options.row_end < 0
                            ? settings.height
                            : std::clamp(options.row_end, row_begin, settings.height);
    const int band_rows = options.band_rows > 0 ? options.band_rows : row_end - row_begin;
    const int sample_begin = std::clamp(options.sample_begin, 0, settings.spp);
    const int sample_end = options.sample_end < 0
                               ? settings.spp
                               : std::clamp(options.sample_end, sample_begin, settings.spp);
    const int samples = sample_end - sample_begin;

    // Refuse a film this machine cannot hold before allocating it (16384 x 16384 in one band
    // needs about 50 GB), rather than be killed, or fail with bad_alloc, in the middle of it.
    const double needed = Film::bytes_needed(
        settings.width, std::min(band_rows, row_end - row_begin), options.keep_sums);
    const double memory = physical_memory_bytes();
    if (memory > 0.0 && needed > 0.8 * memory) {
        char text[240];
        std::snprintf(text, sizeof text,
                      ": a %dx%d film needs about %.1f GB, more than 80%% of this machine's "
                      "%.1f GB of memory; render it smaller, or in bands (relief render "
                      "streams images of over 0.5 GB in bands)",
                      settings.width, std::min(band_rows, row_end - row_begin), needed / 1e9,
                      memory / 1e9);
        accel.set_filter(nullptr);
        throw InputError(scene.source + text);
    }
    const int tiles_x = (settings.width + kTileSize - 1) / kTileSize;

    std::atomic<uint64_t> rays{0}, shadow_rays{0}, vertices{0}, texture_lookups{0},
        height_lookups{0}, texture_ns{0}, height_ns{0}, bad{0};
    // Progress counts pixels: a tile reports after each 2^16 samples and when it is done, so
    // that a render of few tiles and many samples per pixel still shows progress.
    std::atomic<uint64_t> pixels_done{0};
    const uint64_t pixel_count = uint64_t(settings.width) * uint64_t(row_end - row_begin);
    constexpr uint64_t kReportSamples = 1 << 16;
    std::mutex report_mutex;
    int bad_x = -1, bad_y = -1;
    const PixelFilter filter(settings.filter, settings.filter_radius);
    const SamplerKind sampler_kind = settings.sobol ? SamplerKind::Sobol : SamplerKind::Independent;
    // Tiles are numbered over the whole image (tile rows of kTileSize from row 0), so that
    // `record` holds the same rays in the same places whatever the bands.
    const int tiles_y = (settings.height + kTileSize - 1) / kTileSize;
    if (options.record) options.record->assign(size_t(tiles_x) * size_t(tiles_y), {});
    // The film of one band, made (and its memory touched) before the clock starts.
    int band_begin = row_begin, band_end = std::min(row_begin + band_rows, row_end);
    Film film(settings.width, settings.height, RowRange{band_begin, band_end}, options.keep_sums);

    const auto start = std::chrono::steady_clock::now();
    auto render_tile = [&](int tile) {
        ThreadState ts;
        const LookupCounts lookups_before = t_lookups;
        if (options.record) ts.record = &(*options.record)[size_t(tile)];
        const int x0 = (tile % tiles_x) * kTileSize;
        const int y0 = std::max((tile / tiles_x) * kTileSize, band_begin);
        const int x1 = std::min(x0 + kTileSize, settings.width);
        const int y1 =
            std::min({(tile / tiles_x) * kTileSize + kTileSize, settings.height, band_end});
        if (y0 >= y1) return;  // outside the band
        uint64_t tile_bad = 0;
        int first_bad_x = -1, first_bad_y = -1;
        // A NaN or infinite sample is counted and added as black.
        auto check_sample = [&](int x, int y, SampleRecord& rec) {
            if (!is_finite(rec.radiance)) {
                if (tile_bad++ == 0) first_bad_x = x, first_bad_y = y;
                rec.radiance = Color(0.0f);
            }
        };
        // A packet's samplers, camera rays and records, for all of the tile's pixels: start_
        // camera_samples and trace_path_packet write what they read (constructing them per pixel
        // would clear 2.7 KB each time).
        constexpr int N = Accel::kPacketSize;
        PixelSampler samplers[N];
        CameraRay crs[N];
        SampleRecord recs[N];
        static_assert(N % PixelSums::kBlock == 0, "a packet is whole blocks of samples");
        SampleRecord block[PixelSums::kBlock];  // one pixel's block, one sample at a time
        uint64_t unreported_pixels = 0;         // finished since this tile's last progress report
        auto report_progress = [&] {
            std::lock_guard<std::mutex> lock(report_mutex);  // reports in order: never backwards
            const uint64_t done = pixels_done += unreported_pixels;
            unreported_pixels = 0;
            if (options.progress) options.progress(double(done) / double(pixel_count));
        };
        auto pixel_finished = [&] {
            if (++unreported_pixels * uint64_t(samples) >= kReportSamples) report_progress();
        };
        for (int y = y0; y < y1; ++y)
            // (pixel_finished in the increment: it runs after a `continue` too.)
            for (int x = x0; x < x1; ++x, pixel_finished()) {
                const uint32_t pixel_key =
                    PixelSampler::pixel_key(settings.seed, uint32_t(x), uint32_t(y));
                PixelSums sums;
                if (settings.integrator == IntegratorKind::Path && options.packets) {
                    // The pixel's samples in packets (trace_path_packet).
                    static_assert(N <= PixelSampler::kBatch);
                    for (int s0 = sample_begin; s0 < sample_end; s0 += N) {
                        const int count = std::min(N, sample_end - s0);
                        start_camera_samples(pinhole, filter, sampler_kind, pixel_key, x, y,
                                             uint32_t(s0), count, uint32_t(settings.spp), samplers,
                                             crs);
                        trace_path_packet(ctx, crs, samplers, count, ts, recs);
                        for (int i = 0; i < count; ++i) check_sample(x, y, recs[i]);
                        sums.add(recs, count);  // (sample_begin and N are whole blocks)
                    }
                    film.set(x, y, sums);
                    continue;
                }
                for (int s = sample_begin; s < sample_end; ++s) {
                    PixelSampler sampler;
                    const CameraRay cr =
                        start_camera_sample(pinhole, filter, sampler_kind, pixel_key, x, y,
                                            uint32_t(s), uint32_t(settings.spp), sampler);
                    SampleRecord rec;
                    switch (settings.integrator) {
                        case IntegratorKind::Path:
                            trace_path(ctx, cr, sampler, ts, rec);
                            break;
                        case IntegratorKind::Raster:
                            trace_raster(ctx, cr, sampler.key(), ts, rec);
                            break;
                        case IntegratorKind::Aov:
                            trace_aov(ctx, cr, sampler.key(), ts, rec);
                            break;
                    }
                    check_sample(x, y, rec);
                    block[(s - sample_begin) % PixelSums::kBlock] = rec;
                    if ((s - sample_begin + 1) % PixelSums::kBlock == 0 || s + 1 == sample_end)
                        sums.add_block(block, (s - sample_begin) % PixelSums::kBlock + 1);
                }
                film.set(x, y, sums);
            }
        rays += ts.rays;
        shadow_rays += ts.shadow_rays;
        vertices += ts.vertices;
        texture_lookups += t_lookups.texture - lookups_before.texture;
        height_lookups += t_lookups.height - lookups_before.height;
        texture_ns += t_lookups.texture_ns - lookups_before.texture_ns;
        height_ns += t_lookups.height_ns - lookups_before.height_ns;
        bad += tile_bad;
        {
            std::lock_guard<std::mutex> lock(report_mutex);
            if (tile_bad && bad_x < 0) bad_x = first_bad_x, bad_y = first_bad_y;
        }
        if (unreported_pixels) report_progress();
    };

    const int threads =
        options.threads > 0 ? options.threads : tbb::this_task_arena::max_concurrency();
    tbb::task_arena arena(threads);
    const auto end = [&] { accel.set_filter(nullptr); };
    std::chrono::steady_clock::duration outside{0};
    try {
        for (band_begin = row_begin;; band_begin = band_end) {
            band_end = std::min(band_begin + band_rows, row_end);
            film.set_rows({band_begin, band_end});
            const int first_tile = (band_begin / kTileSize) * tiles_x;
            const int last_tile =
                ((std::max(band_end, band_begin + 1) - 1) / kTileSize + 1) * tiles_x;
            arena.execute([&] {
                tbb::parallel_for(tbb::blocked_range<int>(first_tile, last_tile, 1),
                                  [&](const tbb::blocked_range<int>& r) {
                                      for (int t = r.begin(); t != r.end(); ++t) render_tile(t);
                                  });
            });
            if (settings.background == Background::Black) film.make_opaque();
            const auto handed = std::chrono::steady_clock::now();
            band_done(film);
            outside += std::chrono::steady_clock::now() - handed;  // writing is not rendering
            if (band_end >= row_end) break;
        }
    } catch (...) {
        end();
        throw;
    }
    end();

    stats.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start - outside).count();
    stats.build_seconds = accel.build_seconds();
    stats.bvh_bytes = accel.bytes();
    stats.samples = pixel_count * uint64_t(samples);
    stats.rays = rays;
    stats.shadow_rays = shadow_rays;
    stats.vertices = vertices;
    stats.texture_lookups = texture_lookups;
    stats.height_lookups = height_lookups;
    stats.texture_lookup_ns = texture_ns;
    stats.height_lookup_ns = height_ns;
    stats.bad_samples = bad;
    stats.bad_x = bad_x;
    stats.bad_y = bad_y;
    stats.camera = camera.name;
}

}  // namespace relief
