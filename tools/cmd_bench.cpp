// tools/cmd_bench.cpp: `relief bench SCENE` - the path tracer's ray throughput next to raw
// Embree traversal of the very same rays, measured in the same run.
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <iostream>

#include "renderer/accel/accel.h"
#include "renderer/integrators/render.h"
#include "renderer/scene/detail_mode.h"
#include "renderer/scene/load.h"
#include "renderer/util/progress.h"
#include "tools/commands.h"
#include "tools/render_options.h"

namespace relief::tools {

namespace {

/// Traces every recorded ray once (closest hit or occlusion, as recorded); returns seconds.
double trace_raw(const Accel& accel, const std::vector<std::vector<RecordedRay>>& rays, int threads,
                 uint64_t& checksum) {
    std::atomic<uint64_t> hits{0};
    tbb::task_arena arena(threads > 0 ? threads : tbb::this_task_arena::max_concurrency());
    const auto start = std::chrono::steady_clock::now();
    arena.execute([&] {
        tbb::parallel_for(size_t(0), rays.size(), [&](size_t tile) {
            uint64_t local = 0;
            Hit hit;
            for (const RecordedRay& r : rays[tile])
                local += r.shadow ? accel.occluded(r.ray) : accel.intersect(r.ray, hit);
            hits += local;
        });
    });
    checksum = hits;
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

Runner add_bench_command(CLI::App& app) {
    auto opts = std::make_shared<RenderCliOptions>();
    auto repeats = std::make_shared<int>(3);
    CLI::App* cmd = app.add_subcommand(
        "bench", "Rays/s of the full path tracer next to raw Embree traversal of the same rays");
    cmd->add_option("scene", opts->scene, "Scene file or glTF asset")->required();
    cmd->add_option("--repeats", *repeats, "Timed repetitions (the best is reported)")
        ->check(CLI::Range(1, 100));
    add_render_options(*cmd, *opts);
    return [opts, repeats]() {
        Scene scene = load_scene(opts->scene);
        apply_render_options(*opts, scene.settings);
        const std::string displacement = prepare_detail(scene);
        Accel accel(scene);
        RenderOptions ro;
        ro.threads = opts->threads;

        // 1. The full path tracer, timed (best of N, each run identical by determinism).
        double best_render = 1e30;
        RenderStats stats;
        for (int i = 0; i < *repeats; ++i) {
            render(scene, accel, scene.settings, ro, stats);
            best_render = std::min(best_render, stats.seconds);
            if (!opts->quiet)
                std::fprintf(stderr, "bench: path tracer run %d: %s\n", i + 1,
                             format_seconds(stats.seconds).c_str());
        }
        // 2. The same render once more, recording every ray (not timed).
        std::vector<std::vector<RecordedRay>> recorded;
        RenderOptions record_opts = ro;
        record_opts.record = &recorded;
        RenderStats record_stats;
        render(scene, accel, scene.settings, record_opts, record_stats);
        size_t count = 0;
        for (const auto& tile : recorded) count += tile.size();
        // 3. Raw Embree traversal of exactly those rays.
        double best_raw = 1e30;
        uint64_t checksum = 0;
        for (int i = 0; i < *repeats; ++i)
            best_raw = std::min(best_raw, trace_raw(accel, recorded, opts->threads, checksum));

        const double total_rays = double(stats.rays + stats.shadow_rays);
        const double pt_rate = total_rays / best_render;
        const double raw_rate = double(count) / best_raw;
        std::printf("scene            %s (%s triangles)\n", scene.source.c_str(),
                    format_count(double(scene.triangle_count())).c_str());
        if (!displacement.empty()) std::printf("detail           %s\n", displacement.c_str());
        std::printf("image            %dx%d, %d spp, max depth %d, %d threads\n",
                    scene.settings.width, scene.settings.height, scene.settings.spp,
                    scene.settings.max_depth,
                    ro.threads > 0 ? ro.threads : tbb::this_task_arena::max_concurrency());
        std::printf("rays             %s (%s closest-hit, %s shadow)\n",
                    format_count(total_rays).c_str(), format_count(double(stats.rays)).c_str(),
                    format_count(double(stats.shadow_rays)).c_str());
        std::printf("path tracer      %.3f s  %s rays/s\n", best_render,
                    format_count(pt_rate).c_str());
        std::printf("raw Embree       %.3f s  %s rays/s  (same %zu rays, %llu hits)\n", best_raw,
                    format_count(raw_rate).c_str(), count, (unsigned long long)checksum);
        std::printf("ratio            %.1f%% of raw traversal\n", 100.0 * pt_rate / raw_rate);
        return 0;
    };
}

}  // namespace relief::tools
