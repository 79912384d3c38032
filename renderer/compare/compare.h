// renderer/compare/compare.h: `relief compare`: one scene rendered in every detail mode over a
// camera sweep, each render measured against the reference mode inside the object and on its
// silhouette. The work is split into units (mode x camera) that write their EXR atomically,
// so an interrupted run resumes where it stopped.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "renderer/compare/sweep.h"
#include "renderer/film/image_diff.h"

namespace relief {

/// Epsilon of relMSE: `relief diff`'s (image_diff.h, relmse_term).
inline constexpr double kCompareRelMseEpsilon = kRelMseEpsilon;

struct CompareOptions {
    std::string scene;
    std::string out_dir;
    std::vector<std::string> modes{"none", "normal", "bump", "parallax", "pom", "displacement"};
    std::string reference = "displacement";
    /// A high-poly glTF that stands for every mesh of the scene in the reference render
    /// (--reference-mesh); objects of a scene file can name their own (`reference`).
    std::string reference_mesh;
    std::vector<float> elevations{90, 60, 30, 15, 5};
    std::vector<float> azimuths{0};  ///< degrees, offsets from the base camera's azimuth
    std::string camera;              ///< base camera (its target and distance); "" = first
    std::optional<int> spp, width, height;
    std::optional<uint32_t> seed;
    float band_width = 3.0f;  ///< silhouette band: pixels within this distance of an outline
    /// The reference is tessellated for this many times the image's resolution (micro-edges
    /// of about 1/K px, down to the height's texels); its check compares against K/2.
    float reference_oversample = 2.0f;
    int threads = 0;
    bool quiet = false;
    /// Render only the work items (units in order, then the reference check's two renders)
    /// that assign_shards gives shard shard_index of shard_count, and stop: no metrics, no
    /// report. For job arrays.
    int shard_index = 0, shard_count = 1;
    /// Render nothing: every unit must be complete (from shards); then metrics and report.
    bool merge_only = false;
    /// > 0: render nothing, measure nothing; list (CompareResult::missing_shards) the shards
    /// I of this many whose work items are not all complete (what a resubmission must run).
    int missing_shards_of = 0;
    /// Called with (units done + fraction of the current one) / units, and a line per unit.
    std::function<void(double)> progress;
    std::function<void(const std::string&)> log;
};

/// One row of metrics.csv / metrics.json.
struct MetricRow {
    std::string mode, camera;
    float elevation = 0.0f, azimuth = 0.0f;
    std::string region;  ///< "all", "interior" or "silhouette"
    std::string metric;
    double value = 0.0;
};

/// One rendered image of the comparison.
struct CompareUnit {
    std::string mode;
    SweepCamera camera;
    std::string exr, png;             ///< relative to the output folder
    std::string heatmap, silhouette;  ///< "" for the reference mode
    double render_seconds = 0.0;      ///< as recorded when it was rendered
    double build_seconds = 0.0;       ///< its geometry: tessellation and BVH build
    bool resumed = false;             ///< found complete from an earlier run
    std::string displacement;         ///< DisplacementStats::summary(), if displaced
    std::string convergence;          ///< reference only: the convergence check's verdict
    bool converged = true;
};

/// The measured convergence of the reference at its most grazing camera: the same render
/// tessellated for half the resolution (micro-edges of ~2 px instead of ~1) and with another
/// seed. Converged when coarsening changes the image less than the seed does.
struct ReferenceCheck {
    bool done = false;
    std::string camera;
    double coarse_relmse = 0.0;          ///< fine against coarse tessellation, same seed
    double seed_relmse = 0.0;            ///< fine against fine, another seed (Monte Carlo noise)
    size_t coarse_differing_pixels = 0;  ///< coverage differences, fine against coarse
    bool converged = false;
    std::string summary() const;
};

struct CompareResult {
    CompareOptions options;
    std::string scene_source;
    int width = 0, height = 0, spp = 0;
    uint32_t seed = 0;
    float exposure = 0.0f;
    std::vector<SweepCamera> cameras;
    std::vector<std::string> modes;  ///< the compared modes (the reference excluded)
    std::vector<CompareUnit> units;  ///< reference units first, then modes x cameras
    std::vector<MetricRow> rows;
    ReferenceCheck reference_check;
    /// The high-poly meshes of the reference render (files), empty when it is the reference
    /// mode's own geometry.
    std::vector<std::string> reference_meshes;
    /// How the report names the reference: the mode, or the high-poly mesh(es).
    std::string reference_label() const;
    size_t rendered = 0, resumed = 0;  ///< work items rendered now, found complete
    std::vector<int> missing_shards;   ///< with missing_shards_of: the unfinished shards
    bool measured = false;             ///< metrics and report written (not a shard)
    double seconds = 0.0;
    const CompareUnit* unit(const std::string& mode, const std::string& camera) const;
    /// The mean of a metric over every camera of a mode (NaN when there is no such row).
    double mean(const std::string& mode, const std::string& region,
                const std::string& metric) const;
    /// The value of a row, or nullopt.
    std::optional<double> value(const std::string& mode, const std::string& camera,
                                const std::string& region, const std::string& metric) const;
};

/// Runs the comparison and writes everything into options.out_dir: renders/, heatmaps/,
/// silhouettes/, metrics.csv, metrics.json and report.html. InputError on bad input.
CompareResult run_compare(const CompareOptions& options);

/// The estimated cost of rendering a work item of `mode` (a DetailVariant's text) when the
/// scene's bounding box covers `coverage` (0 to 1) of the image, relative to the mode none
/// covering the image: the per-mode times relief compare measured on its four scenes
/// (docs/compare.md, "Cost-balanced shards"), background pixels costing a quarter of a
/// surface's. The reference of true displacement (and its checks) also pays for tessellating
/// `oversample` times finer.
double estimated_unit_cost(const std::string& mode, bool reference, float oversample,
                           float coverage);

/// The fraction of a width x height image of `camera` that the box [lo, hi] covers (its
/// projected corners' rectangle, clipped to the image; 1 when a corner is behind the camera).
float box_coverage(const Camera& camera, int width, int height, vec3 lo, vec3 hi);

/// Shards for work items of the given costs: the costliest first, each to the shard with the
/// least cost so far (the lowest index on ties), so that no shard gets much more than the
/// mean. Deterministic: every shard of a job computes the same assignment.
std::vector<int> assign_shards(const std::vector<double>& costs, int shard_count);

/// Why a rendered unit (its layered EXR and PNG preview) cannot be reused, or "" when it is
/// whole: every channel compare reads is present and every pixel decodes, and the PNG ends
/// with its IEND chunk. A resumed run checks each unit it would reuse.
std::string check_compare_unit(const std::string& exr, const std::string& png);

/// The metrics where larger is better (psnr, ssim, iou; metrics.h); the others are errors.
bool metric_higher_is_better(const std::string& metric);

}  // namespace relief
