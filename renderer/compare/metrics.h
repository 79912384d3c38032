// renderer/compare/metrics.h: the metrics of `relief compare`, defined once: names, labels,
// where they are measured and which way is better. The thresholds of --fail-above /
// --fail-below (tools/cmd_compare.cpp), the ranking of modes (metric_higher_is_better) and the
// report's columns (report.cpp) read this table; relMSE's one formula is relmse_term
// (renderer/film/image_diff.h).
#pragma once

#include <string>
#include <vector>

namespace relief {

/// Where a metric is measured: over image regions (all, interior, silhouette), on the outline
/// only, or per render (times).
enum class MetricScope { Regions, Outline, Render };

struct MetricInfo {
    const char* name;   ///< as in metrics.csv / metrics.json and on the command line
    const char* label;  ///< for tables and plots ("relMSE")
    MetricScope scope;
    bool higher_is_better;  ///< psnr, ssim, iou; the others are errors or costs
    const char* doc;        ///< one line: what it measures
};

/// Every metric, in the order metrics.csv writes them.
const std::vector<MetricInfo>& compare_metrics();

/// The metric of that name, or nullptr.
const MetricInfo* find_compare_metric(const std::string& name);

/// The metric names, comma-separated (for messages).
std::string compare_metric_names();

}  // namespace relief
