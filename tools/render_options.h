// tools/render_options.h: command-line render options shared by `render` and `bench`.
#pragma once

#include <CLI/CLI.hpp>
#include <map>
#include <optional>
#include <string>

#include "renderer/integrators/render.h"
#include "renderer/scene/scene.h"

namespace relief::tools {

/// Options that override the scene file's render settings when given.
struct RenderCliOptions {
    std::string scene;
    std::optional<int> spp, width, height, max_depth, threads_opt;
    std::optional<uint32_t> seed;
    std::optional<std::string> camera, integrator, detail, filter, sampler, normal_policy,
        texture_filter, background;
    std::optional<float> exposure;
    bool full_float = false;
    bool quiet = false;
    int threads = 0;
};

void add_render_options(CLI::App& cmd, RenderCliOptions& opts);
/// Applies the given options over `settings`; InputError on bad values.
void apply_render_options(const RenderCliOptions& opts, RenderSettings& settings);
/// The worker threads for `--threads requested` (0: every core): at most the threads this
/// machine runs at once, which TBB would cap the render to anyway, with a warning of its own.
/// A request above that is noted on stderr (unless `quiet`).
int resolve_threads(int requested, bool quiet);
/// EXR header attributes recording what made the image.
std::map<std::string, std::string> render_metadata(const Scene& scene, const RenderStats& stats);
/// Applies --detail (its notes go to stderr) and builds the displaced geometry of the
/// `displacement` technique for the render camera; returns DisplacementStats::summary().
std::string prepare_detail(Scene& scene);
/// The final summary line: time, samples, rays, rays/s.
void print_summary(const Scene& scene, const RenderStats& stats, const std::string& exr,
                   const std::string& png);

}  // namespace relief::tools
