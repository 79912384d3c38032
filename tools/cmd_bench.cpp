// tools/cmd_bench.cpp: `relief bench SCENE` - the path tracer's ray throughput next to raw
// Embree traversal of the very same rays, measured in the same run.
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <vector>

#include "renderer/accel/accel.h"
#include "renderer/integrators/render.h"
#include "renderer/scene/detail_mode.h"
#include "renderer/scene/load.h"
#include "renderer/util/progress.h"
#include "tools/commands.h"
#include "tools/render_options.h"

namespace relief::tools {

namespace {

/// Traces every recorded ray once (closest hit or occlusion, as recorded), one query per ray,
/// or (`packets`) in the packet queries the path tracer made; returns seconds.
double trace_raw(const Accel& accel, const std::vector<std::vector<RecordedRay>>& rays, int threads,
                 bool packets, uint64_t& checksum) {
    std::atomic<uint64_t> hits{0};
    tbb::task_arena arena(threads);  // resolved by resolve_threads: at least 1
    const auto start = std::chrono::steady_clock::now();
    arena.execute([&] {
        tbb::parallel_for(size_t(0), rays.size(), [&](size_t tile) {
            uint64_t local = 0;
            Hit hit;
            const std::vector<RecordedRay>& list = rays[tile];
            constexpr int N = Accel::kPacketSize;
            Ray packet[N];
            const uint32_t keys[N] = {};
            Hit packet_hits[N];
            bool results[N];
            for (size_t i = 0; i < list.size();) {
                const RecordedRay& r = list[i];
                if (packets && r.packet > 1) {
                    const int n = std::min<int>(r.packet, N);
                    for (int j = 0; j < n; ++j) packet[j] = list[i + size_t(j)].ray;
                    if (r.shadow)
                        accel.occluded_coherent(packet, keys, n, results);
                    else
                        accel.intersect_coherent(packet, keys, n, packet_hits, results);
                    for (int j = 0; j < n; ++j) local += results[j];
                    i += size_t(n);
                    continue;
                }
                local += r.shadow ? accel.occluded(r.ray) : accel.intersect(r.ray, hit);
                ++i;
            }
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
    auto no_packets = std::make_shared<bool>(false);
    CLI::App* cmd = app.add_subcommand(
        "bench", "Rays/s of the full path tracer next to raw Embree traversal of the same rays");
    add_asset_root_option(cmd);
    cmd->add_option("scene", opts->scene, "Scene file or glTF asset")->required();
    cmd->add_option("--repeats", *repeats,
                    "Timed rounds of path tracer and raw traversal (the best of each is reported)")
        ->check(CLI::Range(1, 100));
    cmd->add_flag(
        "--no-packets", *no_packets,
        "Trace every ray on its own (no packet queries for camera and first shadow rays)");
    add_render_options(*cmd, *opts);
    return [opts, repeats, no_packets]() {
        Scene scene = load_scene(opts->scene);
        apply_render_options(*opts, scene.settings);
        const std::string displacement = prepare_detail(scene);
        Accel accel(scene);
        RenderOptions ro;
        opts->threads = resolve_threads(opts->threads, false);
        ro.threads = opts->threads;
        ro.packets = !*no_packets;

        // 1. The path tracer once, recording every ray (not timed).
        std::vector<std::vector<RecordedRay>> recorded;
        RenderOptions record_opts = ro;
        record_opts.record = &recorded;
        RenderStats record_stats;
        render(scene, accel, scene.settings, record_opts, record_stats);
        size_t count = 0, in_packets = 0;
        for (const auto& tile : recorded) {
            count += tile.size();
            for (const RecordedRay& r : tile) in_packets += r.packet > 1 ? r.packet : 0;
        }
        // The path tracer's rays/s over raw traversal's, for the same rays (every render
        // traces the recorded ones, by determinism).
        const double total_rays = double(record_stats.rays + record_stats.shadow_rays);
        const auto ratio = [&](double render_seconds, double raw_seconds) {
            return (total_rays / render_seconds) / (double(count) / raw_seconds);
        };
        // 2. N rounds, each timing the full path tracer (every run identical by determinism),
        // then raw Embree traversal of exactly the recorded rays: one query per ray, and in
        // the packet queries the path tracer made (when it made any). A round's three runs
        // follow one another, so its ratio sees one state of the machine; the best time of
        // each kind and the spread of the rounds' ratios are reported.
        double best_render = 1e30, best_raw = 1e30, best_packets = 1e30;
        std::vector<double> round_ratios;
        RenderStats stats;
        uint64_t checksum = 0, packet_checksum = 0;
        for (int i = 0; i < *repeats; ++i) {
            render(scene, accel, scene.settings, ro, stats);
            const double raw = trace_raw(accel, recorded, opts->threads, false, checksum);
            best_render = std::min(best_render, stats.seconds);
            best_raw = std::min(best_raw, raw);
            if (in_packets)
                best_packets = std::min(
                    best_packets, trace_raw(accel, recorded, opts->threads, true, packet_checksum));
            round_ratios.push_back(ratio(stats.seconds, raw));
            if (!opts->quiet)
                std::fprintf(stderr, "bench: round %d: path tracer %s, raw one by one %s\n", i + 1,
                             format_seconds(stats.seconds).c_str(), format_seconds(raw).c_str());
        }
        std::sort(round_ratios.begin(), round_ratios.end());

        const double pt_rate = total_rays / best_render;
        const double raw_rate = double(count) / best_raw;
        std::printf("scene            %s (%s triangles)\n", scene.source.c_str(),
                    format_count(double(scene.triangle_count())).c_str());
        if (!displacement.empty()) std::printf("detail           %s\n", displacement.c_str());
        std::printf("image            %dx%d, %d spp, max depth %d, %d threads\n",
                    scene.settings.width, scene.settings.height, scene.settings.spp,
                    scene.settings.max_depth, ro.threads);
        std::printf("rays             %s (%s closest-hit, %s shadow; %s in packet queries)\n",
                    format_count(total_rays).c_str(), format_count(double(stats.rays)).c_str(),
                    format_count(double(stats.shadow_rays)).c_str(),
                    format_count(double(in_packets)).c_str());
        std::printf("path tracer      %.3f s  %s rays/s\n", best_render,
                    format_count(pt_rate).c_str());
        std::printf("raw Embree       %.3f s  %s rays/s  (same %zu rays one by one, %llu hits)\n",
                    best_raw, format_count(raw_rate).c_str(), count, (unsigned long long)checksum);
        if (in_packets) {
            const double packet_rate = double(count) / best_packets;
            std::printf(
                "raw, as packets  %.3f s  %s rays/s  (the path tracer's packets, %llu hits)\n",
                best_packets, format_count(packet_rate).c_str(),
                (unsigned long long)packet_checksum);
            std::printf(
                "ratio            %.1f%% of raw traversal one by one, %.1f%% of it in packets\n",
                100.0 * ratio(best_render, best_raw), 100.0 * ratio(best_render, best_packets));
        } else {
            std::printf("ratio            %.1f%% of raw traversal\n",
                        100.0 * ratio(best_render, best_raw));
        }
        if (const size_t n = round_ratios.size(); n > 1) {
            const double median = 0.5 * (round_ratios[(n - 1) / 2] + round_ratios[n / 2]);
            std::printf("ratio by round   median %.1f%%, %.1f-%.1f%% over %zu rounds\n",
                        100.0 * median, 100.0 * round_ratios.front(), 100.0 * round_ratios.back(),
                        n);
        }
        return 0;
    };
}

}  // namespace relief::tools
