// tools/cmd_compare.cpp: `relief compare SCENE -o DIR`: every detail mode over a camera sweep,
// measured against the reference mode; metrics, pictures and report.html.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <tuple>

#include "renderer/compare/compare.h"
#include "renderer/compare/metrics.h"
#include "renderer/util/error.h"
#include "renderer/util/progress.h"
#include "tools/commands.h"
#include "tools/render_options.h"

namespace relief::tools {

namespace {

/// A threshold of --fail-above / --fail-below: "metric=value" or "metric@region=value"
/// (region "all" when omitted).
struct Threshold {
    std::string metric, region = "all";
    double value = 0.0;
    bool above = true;  ///< fail when a value is above (else below)
};

Threshold parse_threshold(const std::string& text, bool above) {
    const char* option = above ? "--fail-above" : "--fail-below";
    const size_t eq = text.find('=');
    if (eq == std::string::npos || eq == 0)
        throw InputError(std::string(option) + " " + text +
                         ": expected metric=value or metric@region=value");
    Threshold t;
    t.above = above;
    t.metric = text.substr(0, eq);
    const size_t at = t.metric.find('@');
    if (at != std::string::npos) {
        t.region = t.metric.substr(at + 1);
        t.metric = t.metric.substr(0, at);
    }
    const MetricInfo* metric = find_compare_metric(t.metric);
    if (!metric || t.metric == "pixels")
        throw InputError(std::string(option) + " " + text + ": unknown metric \"" + t.metric +
                         "\" (" + compare_metric_names() + ")");
    if (t.region != "all" && t.region != "interior" && t.region != "silhouette")
        throw InputError(std::string(option) + " " + text + ": unknown region \"" + t.region +
                         "\" (all, interior, silhouette)");
    try {
        size_t used = 0;
        t.value = std::stod(text.substr(eq + 1), &used);
        if (used != text.size() - eq - 1) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
        throw InputError(std::string(option) + " " + text + ": the value is not a number");
    }
    if (!std::isfinite(t.value))  // a NaN threshold never fails
        throw InputError(std::string(option) + " " + text + ": the value must be finite");
    return t;
}

}  // namespace

Runner add_compare_command(CLI::App& app) {
    struct Options {
        CompareOptions compare;
        std::string size, shard;
        std::vector<std::string> fail_above, fail_below;
    };
    auto o = std::make_shared<Options>();
    CompareOptions& co = o->compare;
    CLI::App* cmd = app.add_subcommand(
        "compare",
        "Render a scene in every detail mode over a camera sweep and measure each against the "
        "reference (true displacement): images, heat maps, silhouettes, metrics, report.html");
    add_asset_root_option(cmd);
    cmd->add_option("scene", co.scene, "Scene file (.json) or glTF")->required();
    cmd->add_option("-o,--output", co.out_dir, "Output folder (created; a rerun resumes)")
        ->required();
    cmd->add_option("--modes", co.modes, "Modes to compare")->delimiter(',')->capture_default_str();
    cmd->add_option("--reference", co.reference, "The mode the others are measured against")
        ->capture_default_str();
    cmd->add_option("--reference-mesh", co.reference_mesh,
                    "A high-poly glTF (.gltf/.glb) that replaces the scene's meshes in the "
                    "reference render: the sculpt their maps were baked from (relief bake)");
    cmd->add_option("--elevations", co.elevations,
                    "Camera elevations in degrees above the target's horizon (90 = top view)")
        ->delimiter(',')
        ->capture_default_str();
    cmd->add_option("--azimuths", co.azimuths,
                    "Azimuth offsets in degrees from the scene camera's azimuth")
        ->delimiter(',')
        ->capture_default_str();
    cmd->add_option("--camera", co.camera,
                    "Scene camera whose target and distance the sweep orbits (default: first)");
    cmd->add_option("--spp", co.spp, "Samples per pixel (default: the scene's)")
        ->check(CLI::Range(1, 1 << 20));
    cmd->add_option("--size", o->size, "Image size WxH (default: the scene's)");
    cmd->add_option("--seed", co.seed, "Random seed, the same for every mode");
    cmd->add_option("--band", co.band_width,
                    "Silhouette band half-width in pixels (pixels this close to an outline)")
        ->check(CLI::Range(0.5f, 100.0f))
        ->capture_default_str();
    cmd->add_option("--reference-oversample", co.reference_oversample,
                    "Tessellate the reference for K times the image resolution (micro-edges "
                    "of about 1/K px, and at least one per visible height texel)")
        ->check(CLI::Range(1.0f, 16.0f))
        ->capture_default_str();
    cmd->add_option("--threads", co.threads, "Worker threads (0 = all cores)")
        ->check(CLI::Range(0, 1024));
    cmd->add_option("--fail-above", o->fail_above,
                    "metric[@region]=value: exit 1 if any mode's value exceeds it (any camera)");
    cmd->add_option("--fail-below", o->fail_below,
                    "metric[@region]=value: exit 1 if any mode's value is below it (psnr, ssim, "
                    "iou)");
    cmd->add_option("--shard", o->shard,
                    "I/N: render only every N-th unit starting at I (a job array task), no "
                    "metrics or report");
    cmd->add_flag("--merge-only", co.merge_only,
                  "Render nothing: measure and report units that shards rendered (exit 2 if "
                  "any is missing)");
    cmd->add_option("--missing-shards", co.missing_shards_of,
                    "N: render nothing; print the shards I of N (comma-separated, empty when "
                    "none) whose units are not all complete: what a resubmission must run")
        ->check(CLI::Range(1, 1 << 20));
    cmd->add_flag("-q,--quiet", co.quiet, "No progress or summary");
    return [o]() {
        CompareOptions c = o->compare;
        if (c.out_dir.empty())  // "" would scatter the report's files in the working folder
            throw InputError("-o: the output folder must not be empty");
        if (!o->size.empty()) {
            int w = 0, h = 0;
            char extra = 0;
            if (std::sscanf(o->size.c_str(), "%dx%d%c", &w, &h, &extra) != 2 || w < 1 || h < 1 ||
                w > 16384 || h > 16384)
                throw InputError("--size " + o->size + ": expected WxH, e.g. 256x256");
            c.width = w;
            c.height = h;
        }
        if (!o->shard.empty())
            std::tie(c.shard_index, c.shard_count) = parse_part("--shard", o->shard);
        std::vector<Threshold> thresholds;
        for (const std::string& t : o->fail_above) thresholds.push_back(parse_threshold(t, true));
        for (const std::string& t : o->fail_below) thresholds.push_back(parse_threshold(t, false));
        c.threads = resolve_threads(c.threads, c.quiet);
        Progress progress("compare", c.quiet);
        c.progress = [&progress](double f) { progress.update(f); };
        const bool quiet = c.quiet;
        // On a terminal each line first clears the progress bar it interrupts.
        const char* clear = isatty(fileno(stderr)) ? "\r\033[K" : "";
        c.log = [quiet, clear](const std::string& line) {
            if (!quiet || line.rfind("warning", 0) == 0)
                std::fprintf(stderr, "%srelief compare: %s\n", clear, line.c_str());
        };
        const CompareResult r = run_compare(c);
        progress.finish();
        if (c.missing_shards_of > 0) {
            std::string list;
            for (int s : r.missing_shards) list += (list.empty() ? "" : ",") + std::to_string(s);
            std::printf("%s\n", list.c_str());
            return 0;
        }
        if (!r.measured) {
            if (!c.quiet)
                std::printf("shard %d/%d: rendered %zu, found %zu complete\n", c.shard_index,
                            c.shard_count, r.rendered, r.resumed);
            return 0;
        }

        if (!c.quiet) {
            std::printf("%-14s %12s %12s %12s %10s %10s\n", "mode", "int. relMSE", "int. FLIP",
                        "sil. FLIP", "IoU", "outline px");
            for (const std::string& m : r.modes) {
                auto mean = [&](const char* region, const char* metric) {
                    const double v = r.mean(m, region, metric);
                    return std::isnan(v) ? 0.0 : v;
                };
                std::printf("%-14s %12.5g %12.4f %12.4f %10.4f %10.2f\n", m.c_str(),
                            mean("interior", "relmse"), mean("interior", "flip"),
                            mean("silhouette", "flip"), mean("silhouette", "iou"),
                            mean("silhouette", "max_distance"));
            }
            if (r.reference_check.done && !r.reference_check.converged)
                std::fprintf(stderr,
                             "relief compare: warning: the reference is not converged; try "
                             "--reference-oversample %g\n",
                             double(2.0f * c.reference_oversample));
            for (const CompareUnit& u : r.units)
                if (u.mode == c.reference && !u.converged)
                    std::fprintf(stderr, "relief compare: warning: reference %s: %s\n",
                                 u.camera.name.c_str(), u.convergence.c_str());
            if (r.reference_check.done)
                std::printf("reference: %s\n", r.reference_check.summary().c_str());
            std::printf("report: %s\n",
                        (std::filesystem::path(c.out_dir) / "report.html").string().c_str());
        }
        int status = 0;
        for (const Threshold& t : thresholds)
            for (const MetricRow& row : r.rows) {
                if (row.metric != t.metric || row.region != t.region || row.mode == c.reference)
                    continue;
                if (t.above ? row.value > t.value : row.value < t.value) {
                    std::fprintf(stderr, "relief compare: FAIL: %s %s %s@%s = %.6g, %s %.6g\n",
                                 row.mode.c_str(), row.camera.c_str(), t.metric.c_str(),
                                 t.region.c_str(), row.value, t.above ? "above" : "below", t.value);
                    status = 1;
                }
            }
        return status;
    };
}

}  // namespace relief::tools
