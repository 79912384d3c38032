// tools/cmd_bench.cpp: `relief bench SCENE` - the path tracer's ray throughput next to raw
// Embree traversal of the very same rays, measured in the same run.
#include <sys/wait.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <iostream>
#include <set>
#include <string>
#include <vector>

#include "renderer/accel/accel.h"
#include "renderer/integrators/render.h"
#include "renderer/scene/detail_mode.h"
#include "renderer/scene/load.h"
#include "renderer/util/atomic_file.h"
#include "renderer/util/error.h"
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

/// One scene's bench: the path tracer's best time over `repeats` rounds and raw traversal of
/// the same rays, one by one and in the path tracer's packets.
struct BenchResult {
    std::string displacement;
    RenderStats stats;
    size_t count = 0, in_packets = 0;
    double total_rays = 0.0;
    double best_render = 1e30, best_raw = 1e30, best_packets = 1e30;
    std::vector<double> round_ratios;
    uint64_t checksum = 0, packet_checksum = 0;
    /// The path tracer's rays/s over raw traversal's, for the same rays.
    double ratio(double render_seconds, double raw_seconds) const {
        return (total_rays / render_seconds) / (double(count) / raw_seconds);
    }
    /// Whether the scene looked anything up; the lookups' mean time (one in kTimedEvery is
    /// timed), and their share of the last round's render time over `threads` threads.
    bool looked_up() const { return stats.texture_lookups + stats.height_lookups > 0; }
    double lookup_ns() const {
        const uint64_t n = stats.texture_lookups + stats.height_lookups;
        return n ? double(stats.texture_lookup_ns + stats.height_lookup_ns) / double(n) : 0.0;
    }
    double lookup_share(int threads) const {
        return double(stats.texture_lookup_ns + stats.height_lookup_ns) * 1e-9 /
               (stats.seconds * double(threads));
    }
    /// Texture and height lookups per scattering vertex.
    double lookups_per_vertex() const {
        return stats.vertices
                   ? double(stats.texture_lookups + stats.height_lookups) / double(stats.vertices)
                   : 0.0;
    }
};

/// `after_round`, when given, runs after each round (the suite's peer renderers, so that they
/// alternate with Relief's rounds and see the same states of the machine).
BenchResult measure(Scene& scene, const RenderOptions& ro, int repeats, bool quiet,
                    const std::function<void()>& after_round = {}) {
    BenchResult b;
    b.displacement = prepare_detail(scene);
    Accel accel(scene);
    // 1. The path tracer once, recording every ray (not timed).
    std::vector<std::vector<RecordedRay>> recorded;
    RenderOptions record_opts = ro;
    record_opts.record = &recorded;
    RenderStats record_stats;
    render(scene, accel, scene.settings, record_opts, record_stats);
    for (const auto& tile : recorded) {
        b.count += tile.size();
        for (const RecordedRay& r : tile) b.in_packets += r.packet > 1 ? r.packet : 0;
    }
    // (Every render traces the recorded rays, by determinism.)
    b.total_rays = double(record_stats.rays + record_stats.shadow_rays);
    // 2. N rounds, each timing the full path tracer (every run identical by determinism),
    // then raw Embree traversal of exactly the recorded rays: one query per ray, and in the
    // packet queries the path tracer made (when it made any). A round's three runs follow one
    // another, so its ratio sees one state of the machine; the best time of each kind and
    // the spread of the rounds' ratios are reported.
    for (int i = 0; i < repeats; ++i) {
        render(scene, accel, scene.settings, ro, b.stats);
        const double raw = trace_raw(accel, recorded, ro.threads, false, b.checksum);
        b.best_render = std::min(b.best_render, b.stats.seconds);
        b.best_raw = std::min(b.best_raw, raw);
        if (b.in_packets)
            b.best_packets = std::min(
                b.best_packets, trace_raw(accel, recorded, ro.threads, true, b.packet_checksum));
        b.round_ratios.push_back(b.ratio(b.stats.seconds, raw));
        if (after_round) after_round();
        if (!quiet)
            std::fprintf(stderr, "bench: round %d: path tracer %s, raw one by one %s\n", i + 1,
                         format_seconds(b.stats.seconds).c_str(), format_seconds(raw).c_str());
    }
    std::sort(b.round_ratios.begin(), b.round_ratios.end());
    return b;
}

void print_result(const Scene& scene, const BenchResult& b, int threads) {
    const RenderStats& stats = b.stats;
    const double pt_rate = b.total_rays / b.best_render;
    const double raw_rate = double(b.count) / b.best_raw;
    std::printf("scene            %s (%s triangles)\n", scene.source.c_str(),
                format_count(double(scene.triangle_count())).c_str());
    if (!b.displacement.empty()) std::printf("detail           %s\n", b.displacement.c_str());
    std::printf("image            %dx%d, %d spp, max depth %d, %d threads\n", scene.settings.width,
                scene.settings.height, scene.settings.spp, scene.settings.max_depth, threads);
    std::printf("rays             %s (%s closest-hit, %s shadow; %s in packet queries)\n",
                format_count(b.total_rays).c_str(), format_count(double(stats.rays)).c_str(),
                format_count(double(stats.shadow_rays)).c_str(),
                format_count(double(b.in_packets)).c_str());
    std::printf("lookups          %.2f per vertex (%s texture, %s height over %s vertices)\n",
                b.lookups_per_vertex(), format_count(double(stats.texture_lookups)).c_str(),
                format_count(double(stats.height_lookups)).c_str(),
                format_count(double(stats.vertices)).c_str());
    if (b.looked_up())
        std::printf("lookup cost      %.0f ns each, %.0f%% of the render's thread time\n",
                    b.lookup_ns(), 100.0 * b.lookup_share(threads));
    std::printf("path tracer      %.3f s  %s rays/s\n", b.best_render,
                format_count(pt_rate).c_str());
    std::printf("raw Embree       %.3f s  %s rays/s  (same %zu rays one by one, %llu hits)\n",
                b.best_raw, format_count(raw_rate).c_str(), b.count,
                (unsigned long long)b.checksum);
    if (b.in_packets) {
        const double packet_rate = double(b.count) / b.best_packets;
        std::printf("raw, as packets  %.3f s  %s rays/s  (the path tracer's packets, %llu hits)\n",
                    b.best_packets, format_count(packet_rate).c_str(),
                    (unsigned long long)b.packet_checksum);
        std::printf(
            "ratio            %.1f%% of raw traversal one by one, %.1f%% of it in packets\n",
            100.0 * b.ratio(b.best_render, b.best_raw),
            100.0 * b.ratio(b.best_render, b.best_packets));
    } else {
        std::printf("ratio            %.1f%% of raw traversal\n",
                    100.0 * b.ratio(b.best_render, b.best_raw));
    }
    if (const size_t n = b.round_ratios.size(); n > 1) {
        const double median = 0.5 * (b.round_ratios[(n - 1) / 2] + b.round_ratios[n / 2]);
        std::printf("ratio by round   median %.1f%%, %.1f-%.1f%% over %zu rounds\n", 100.0 * median,
                    100.0 * b.round_ratios.front(), 100.0 * b.round_ratios.back(), n);
    }
}

/// What a peer renderer's run printed: Cycles' sampling time (between its "Sample 0/N" and
/// "Sample N/N" progress lines, which carry the elapsed time: the sampling without scene sync,
/// BVH build and image loading), or Embree's tutorial's seconds per frame; < 0 when it failed.
double run_peer(const std::string& command, bool cycles) {
    FILE* pipe = popen((command + " 2>&1").c_str(), "r");
    if (!pipe) return -1.0;
    std::string output;
    char buffer[4096];
    while (size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) output.append(buffer, n);
    if (const int status = pclose(pipe); status != 0) {
        // The peer's column stays "-"; say why once per command, with the end of its output.
        static std::set<std::string> reported;
        if (reported.insert(command).second) {
            const size_t from = output.size() > 600 ? output.size() - 600 : 0;
            const int code = WIFEXITED(status) ? WEXITSTATUS(status) : status;
            std::fprintf(stderr, "bench --suite: a peer failed (exit %d): %s\n...%s\n", code,
                         command.c_str(), output.substr(from).c_str());
        }
        return -1.0;
    }
    if (!cycles) {  // the tutorial: BENCHMARK_RENDER_MAX <frames per second>
        const size_t at = output.rfind("BENCHMARK_RENDER_MAX ");
        if (at == std::string::npos) return -1.0;
        const double fps = std::atof(output.c_str() + at + 21);
        return fps > 0.0 ? 1.0 / fps : -1.0;
    }
    double start = -1.0, end = -1.0;
    size_t line_start = 0;
    while (line_start < output.size()) {
        size_t line_end = output.find('\n', line_start);
        if (line_end == std::string::npos) line_end = output.size();
        const std::string line = output.substr(line_start, line_end - line_start);
        line_start = line_end + 1;
        const size_t t = line.find("| Time:"), sample = line.find("| Sample ");
        if (t == std::string::npos || sample == std::string::npos) continue;
        int minutes = 0;
        double seconds = 0.0;
        if (std::sscanf(line.c_str() + t + 7, "%d:%lf", &minutes, &seconds) != 2) continue;
        int done = 0, total = 0;
        if (std::sscanf(line.c_str() + sample + 9, "%d/%d", &done, &total) != 2) continue;
        const double elapsed = 60.0 * minutes + seconds;
        if (done == 0) start = elapsed;
        if (done == total && total > 0) end = elapsed;
    }
    return start >= 0.0 && end > start ? end - start : -1.0;
}

bool on_path(const char* program) {
    return std::system((std::string("command -v ") + program + " >/dev/null 2>&1").c_str()) == 0;
}

/// `relief bench --suite`: Relief's subject scenes, each mode measured as `relief bench`
/// measures one scene, with Cycles' and Embree's tutorial path tracer on the same scene beside
/// it when they are installed, in one table.
int run_suite(const RenderCliOptions& opts, int repeats, bool peers) {
    const std::string root = RELIEF_SOURCE_DIR;
    struct Entry {
        const char* scene;  ///< under scenes/bench
        const char* mode;   ///< --detail
        const char* peer;   ///< how Cycles renders it: detail, gltf, flat or dense; "" none
    };
    const Entry entries[] = {
        {"bricks_detail.json", "none", "detail"},
        {"bricks_detail.json", "normal", "detail"},
        {"bricks_detail.json", "bump", "detail"},
        {"bricks_detail.json", "pom", ""},
        {"bricks_detail.json", "displacement", "detail"},
        {"gltf_mirror.json", "", "gltf"},
        {"flat.json", "", "flat"},
        {"dense.json", "", "dense"},
    };
    const bool blender = peers && on_path("blender");
    const bool tutorial = peers && on_path("pathtracer");
    const int threads = resolve_threads(opts.threads, false);
    const std::string tmp = make_temp_folder("relief-suite");
    std::printf("relief bench --suite: %d threads, best of %d; Cycles %s, Embree's tutorial %s\n\n",
                threads, repeats, blender ? "beside" : "not run (no blender)",
                tutorial ? "beside flat and dense" : "not run (no pathtracer)");
    std::printf(
        "| scene | mode | Relief s | rays/s | of raw traversal | lookups/vertex | lookup ns "
        "| lookups' share | Cycles s | Relief faster by | Embree tutorial s |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
    std::fflush(stdout);
    const auto seconds_or_dash = [](double s) {
        char text[32];
        if (s < 0.0) return std::string("-");
        std::snprintf(text, sizeof text, "%.3f", s);
        return std::string(text);
    };
    for (const Entry& e : entries) {
        const std::string dir = root + "/scenes/bench";
        const std::string path = dir + "/" + e.scene;
        const std::string mode = *e.mode ? e.mode : "as authored";
        Scene scene;
        try {
            scene = load_scene(path);
        } catch (const InputError& error) {
            std::printf("| %s | %s | skipped: %s | | | | | | | | |\n", e.scene, mode.c_str(),
                        error.what());
            std::fflush(stdout);
            continue;
        }
        RenderCliOptions scene_opts = opts;
        if (*e.mode) scene_opts.detail = e.mode;
        apply_render_options(scene_opts, scene.settings);
        RenderOptions ro;
        ro.threads = threads;
        if (!opts.quiet) std::fprintf(stderr, "bench --suite: %s, %s\n", e.scene, mode.c_str());
        double cycles = -1.0, embree = -1.0;
        const std::string peers_dir = root + "/scripts/peers/";
        const std::string spp = std::to_string(scene.settings.spp), th = std::to_string(threads);
        const std::string peer = e.peer;
        // Blender running a peer script from `folder`, with its arguments.
        const auto blender_command = [&](const std::string& folder, const char* script,
                                         const std::string& args) {
            return "cd '" + folder + "' && blender -b --factory-startup --python-exit-code 1 -P '" +
                   peers_dir + script + "' -- " + args;
        };
        const std::string out = " '" + tmp + "/cycles.exr' ";
        std::string command;
        if (peer == "detail")
            command = blender_command(dir, "cycles_detail.py",
                                      std::string(e.scene) + " " + e.mode + " " +
                                          scene.cameras[0].name + out + spp + " " + th + " 1");
        else if (peer == "gltf")
            command = blender_command(dir, "cycles_gltf_bench.py",
                                      std::string(e.scene) + out + spp + " " + th + " 1");
        else if (!peer.empty())
            command = blender_command(root, "cycles_bench.py", peer + " " + th);
        // Embree's tutorial on flat and dense: the same plane (1 or 1000 x 1000 quads) and
        // sphere, camera, sun and ambient light, spp and depth, as compare_speed.sh runs it.
        std::string tutorial_command;
        if (peer == "flat" || peer == "dense") {
            const std::string res = peer == "dense" ? "1000" : "1";
            tutorial_command =
                "pathtracer --triangle-plane -4 0 -4 8 0 0 0 0 8 " + res + " " + res +
                " --triangle-sphere 0 1 0 1 45 --directionallight -1 -1 -1 3 3 3 "
                "--ambientlight 0.5 0.5 0.5 --vp 0 2 5 --vi 0 0.5 0 --vu 0 1 0 --fov 40 --size " +
                std::to_string(scene.settings.width) + " " + std::to_string(scene.settings.height) +
                " --spp " + spp + " --max-path-length " + std::to_string(scene.settings.max_depth) +
                " --threads " + th + " --benchmark 1 2 -o '" + tmp + "/embree.ppm'";
        }
        // The peers after each of Relief's rounds: the best of each, side by side.
        const auto run_peers = [&] {
            if (blender && !command.empty()) {
                const double c = run_peer(command, true);
                if (c > 0.0 && (cycles < 0.0 || c < cycles)) cycles = c;
            }
            if (tutorial && !tutorial_command.empty()) {
                const double t = run_peer(tutorial_command, false);
                if (t > 0.0 && (embree < 0.0 || t < embree)) embree = t;
            }
        };
        const BenchResult b = measure(scene, ro, repeats, true, run_peers);
        char faster[32] = "-";
        if (cycles > 0.0) std::snprintf(faster, sizeof faster, "%.2fx", cycles / b.best_render);
        char lookup_ns[32] = "-", lookup_share[32] = "-";
        if (b.looked_up()) {
            std::snprintf(lookup_ns, sizeof lookup_ns, "%.0f", b.lookup_ns());
            std::snprintf(lookup_share, sizeof lookup_share, "%.0f%%",
                          100.0 * b.lookup_share(threads));
        }
        std::printf("| %s | %s | %.3f | %s | %.1f%% | %.2f | %s | %s | %s | %s | %s |\n", e.scene,
                    mode.c_str(), b.best_render, format_count(b.total_rays / b.best_render).c_str(),
                    100.0 * b.ratio(b.best_render, b.best_raw), b.lookups_per_vertex(), lookup_ns,
                    lookup_share, seconds_or_dash(cycles).c_str(), faster,
                    seconds_or_dash(embree).c_str());
        std::fflush(stdout);
    }
    std::error_code ec;
    std::filesystem::remove_all(tmp, ec);
    return 0;
}

}  // namespace

Runner add_bench_command(CLI::App& app) {
    auto opts = std::make_shared<RenderCliOptions>();
    auto repeats = std::make_shared<int>(3);
    auto no_packets = std::make_shared<bool>(false);
    CLI::App* cmd = app.add_subcommand(
        "bench", "Rays/s of the full path tracer next to raw Embree traversal of the same rays");
    add_asset_root_option(cmd);
    auto suite = std::make_shared<bool>(false);
    auto no_peers = std::make_shared<bool>(false);
    cmd->add_option("scene", opts->scene, "Scene file or glTF asset (not with --suite)");
    cmd->add_flag("--suite", *suite,
                  "Run Relief's subject scenes (the brick plane in every detail mode, a glTF "
                  "asset, flat, dense) into one table, with Blender Cycles and Embree's tutorial "
                  "path tracer beside them when installed");
    cmd->add_flag("--no-peers", *no_peers, "With --suite: do not run Cycles or Embree's tutorial");
    cmd->add_option("--repeats", *repeats,
                    "Timed rounds of path tracer and raw traversal (the best of each is reported)")
        ->check(CLI::Range(1, 100));
    cmd->add_flag(
        "--no-packets", *no_packets,
        "Trace every ray on its own (no packet queries for camera and first shadow rays)");
    add_render_options(*cmd, *opts);
    return [opts, repeats, no_packets, suite, no_peers]() {
        if (*suite) {
            if (!opts->scene.empty())
                throw InputError("bench: --suite runs its own scenes; give no scene with it");
            return run_suite(*opts, *repeats, !*no_peers);
        }
        if (opts->scene.empty()) throw InputError("bench: a scene file, or --suite");
        Scene scene = load_scene(opts->scene);
        apply_render_options(*opts, scene.settings);
        RenderOptions ro;
        opts->threads = resolve_threads(opts->threads, false);
        ro.threads = opts->threads;
        ro.packets = !*no_packets;
        const BenchResult b = measure(scene, ro, *repeats, opts->quiet);
        print_result(scene, b, ro.threads);
        return 0;
    };
}

}  // namespace relief::tools
