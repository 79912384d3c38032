// tools/render_options.cpp
#include "tools/render_options.h"

#include <tbb/task_arena.h>

#include <cmath>
#include <cstdio>

#include "renderer/integrators/render.h"
#include "renderer/scene/detail_mode.h"
#include "renderer/scene/displace.h"
#include "renderer/util/error.h"
#include "renderer/util/memory.h"
#include "renderer/util/progress.h"

namespace relief::tools {

void add_render_options(CLI::App& cmd, RenderCliOptions& o) {
    cmd.add_option("--spp", o.spp, "Samples per pixel")->check(CLI::Range(1, 1 << 20));
    cmd.add_option("--width", o.width, "Image width in pixels")->check(CLI::Range(1, 16384));
    cmd.add_option("--height", o.height, "Image height in pixels")->check(CLI::Range(1, 16384));
    cmd.add_option("--seed", o.seed, "Random seed (same seed, same image)");
    cmd.add_option("--threads", o.threads, "Worker threads (0 = all cores)")
        ->check(CLI::Range(0, 1024));
    cmd.add_option("--camera", o.camera, "Camera name or index (\"framing\" = automatic)");
    cmd.add_option("--integrator", o.integrator, "path, raster or aov")
        ->check(CLI::IsMember({"path", "raster", "aov"}));
    cmd.add_option("--detail", o.detail,
                   "Detail mode for every material: none, normal, bump, parallax, pom, "
                   "displacement (default: as authored), optionally with fixes: MODE+OPTION..., "
                   "options leave|flip|bend|microfacet, chiang|conty|noterminator, "
                   "point|footprint, toksvig|lean|unfiltered");
    cmd.add_option("--max-depth", o.max_depth,
                   "Maximum scattering events per path (0: what camera rays see, no lighting)")
        ->check(CLI::Range(0, 1024));
    cmd.add_option("--filter", o.filter, "Pixel filter: box or gaussian")
        ->check(CLI::IsMember({"box", "gaussian"}));
    cmd.add_option("--sampler", o.sampler, "sobol (low discrepancy) or independent")
        ->check(CLI::IsMember({"sobol", "independent"}));
    cmd.add_option("--normal-policy", o.normal_policy,
                   "Shading normals facing away from the viewer: leave, flip, bend (Cycles' "
                   "fix) or microfacet (Schuessler et al. 2017)")
        ->check(CLI::IsMember(normal_policy_names()));
    cmd.add_option("--texture-filter", o.texture_filter,
                   "Texture lookups: footprint (ray differentials that shrink with spp, "
                   "MIP-mapped) or point (bilinear, no MIP)")
        ->check(CLI::IsMember(texture_filter_names()));
    cmd.add_option("--background", o.background,
                   "What camera rays that miss show: env (the environment; A = coverage), black "
                   "(A = 1) or transparent (premultiplied RGBA, A = coverage)")
        ->check(CLI::IsMember(background_names()));
    cmd.add_option("--exposure", o.exposure, "PNG preview exposure in stops")
        ->check(CLI::Range(-64.0, 64.0));  // as the scene file's render.exposure
    cmd.add_flag("--float", o.full_float, "Write 32-bit float EXR channels (default: half)");
    cmd.add_flag("-q,--quiet", o.quiet, "No progress and no summary");
}

int resolve_threads(int requested, bool quiet) {
    const int available = tbb::this_task_arena::max_concurrency();
    if (requested <= 0) return available;
    if (requested <= available) return requested;
    if (!quiet)
        std::fprintf(stderr,
                     "relief: note: --threads %d is more than the %d this machine runs at once; "
                     "using %d\n",
                     requested, available, available);
    return available;
}

void apply_render_options(const RenderCliOptions& o, RenderSettings& s) {
    if (o.spp) s.spp = *o.spp;
    if (o.width) s.width = *o.width;
    if (o.height) s.height = *o.height;
    if (o.seed) s.seed = *o.seed;
    if (o.max_depth) s.max_depth = *o.max_depth;
    if (o.camera) s.camera = *o.camera;
    if (o.detail) s.detail = *o.detail;
    if (o.exposure && !std::isfinite(*o.exposure))  // CLI11's range check lets NaN through
        throw InputError("--exposure must be a finite number of stops in [-64, 64]");
    if (o.exposure) s.exposure = *o.exposure;
    if (o.full_float) s.half_float = false;
    if (o.filter) s.filter = *o.filter == "box" ? FilterKind::Box : FilterKind::Gaussian;
    if (o.sampler) s.sobol = *o.sampler == "sobol";
    if (o.normal_policy) parse_normal_policy(*o.normal_policy, s.normal_policy);
    if (o.texture_filter) parse_texture_filter(*o.texture_filter, s.texture_filter);
    if (o.background) parse_background(*o.background, s.background);
    if (o.integrator) {
        s.integrator = *o.integrator == "raster" ? IntegratorKind::Raster
                       : *o.integrator == "aov"  ? IntegratorKind::Aov
                                                 : IntegratorKind::Path;
    }
}

static const char* integrator_name(IntegratorKind k) {
    switch (k) {
        case IntegratorKind::Path:
            return "path";
        case IntegratorKind::Raster:
            return "raster";
        case IntegratorKind::Aov:
            return "aov";
    }
    return "?";
}

std::map<std::string, std::string> render_metadata(const Scene& scene, const RenderStats& stats) {
    const RenderSettings& s = scene.settings;
    char seconds[32];
    std::snprintf(seconds, sizeof seconds, "%.3f", stats.seconds);
    return {
        {"relief:scene", scene.source},
        {"relief:detail", s.detail.empty() ? "as-authored" : s.detail},
        {"relief:integrator", integrator_name(s.integrator)},
        {"relief:spp", std::to_string(s.spp)},
        {"relief:seed", std::to_string(s.seed)},
        {"relief:resolution", std::to_string(s.width) + "x" + std::to_string(s.height)},
        {"relief:max_depth", std::to_string(s.max_depth)},
        {"relief:normal_policy", normal_policy_name(s.normal_policy)},
        {"relief:texture_filter", texture_filter_name(s.texture_filter)},
        {"relief:background", background_name(s.background)},
        {"relief:half", s.half_float ? "1" : "0"},
        {"relief:camera", stats.camera},
        {"relief:render_seconds", seconds},
        {"relief:bvh_bytes", std::to_string(stats.bvh_bytes)},
        {"relief:displacement", stats.displacement.empty() ? "none" : stats.displacement},
        {"relief:version", RELIEF_VERSION},
        {"Software", std::string("Relief ") + RELIEF_VERSION},
    };
}

std::string prepare_detail(Scene& scene) {
    for (const std::string& note : apply_detail_mode(scene, scene.settings.detail))
        std::fprintf(stderr, "relief: note: %s\n", note.c_str());
    const Camera camera = select_camera(scene, scene.settings);
    return displace_scene(scene, camera, scene.settings.width, scene.settings.height).summary();
}

void print_summary(const Scene& scene, const RenderStats& stats, const std::string& exr,
                   const std::string& png) {
    const double rays = double(stats.rays + stats.shadow_rays);
    std::fprintf(stderr,
                 "rendered %s in %s (BVH %s, %s triangles): %s samples, %s rays, %s rays/s\n",
                 scene.source.c_str(), format_seconds(stats.seconds).c_str(),
                 format_seconds(stats.build_seconds).c_str(),
                 format_count(double(scene.triangle_count())).c_str(),
                 format_count(double(stats.samples)).c_str(), format_count(rays).c_str(),
                 format_count(stats.seconds > 0 ? rays / stats.seconds : 0.0).c_str());
    if (!stats.displacement.empty())
        std::fprintf(stderr, "%s; BVH %s, %.1f MiB (Embree)\n", stats.displacement.c_str(),
                     format_seconds(stats.build_seconds).c_str(),
                     double(stats.bvh_bytes) / (1024.0 * 1024.0));
    std::fprintf(stderr, "wrote %s%s%s (peak memory %.2f GB)\n", exr.c_str(),
                 png.empty() ? "" : " and ", png.c_str(), peak_memory_bytes() / 1e9);
}

}  // namespace relief::tools
