// renderer/compare/metrics.cpp
#include "renderer/compare/metrics.h"

namespace relief {

const std::vector<MetricInfo>& compare_metrics() {
    static const std::vector<MetricInfo> kMetrics = {
        {"pixels", "pixels", MetricScope::Regions, true, "pixels in the region"},
        {"rmse", "RMSE", MetricScope::Regions, false, "root mean square error of linear RGB"},
        {"relmse", "relMSE", MetricScope::Regions, false,
         "mean of (t - r)^2 / (r^2 + 0.01) over linear RGB (relief diff's definition)"},
        {"psnr", "PSNR", MetricScope::Regions, true, "20 log10(1 / RMSE) of the sRGB display"},
        {"ssim", "SSIM", MetricScope::Regions, true, "mean SSIM of the sRGB display"},
        {"flip", "FLIP", MetricScope::Regions, false, "mean LDR-FLIP of the display"},
        {"hdr_flip", "HDR-FLIP", MetricScope::Regions, false, "mean HDR-FLIP of linear RGB"},
        {"normal_angle", "normal &#176;", MetricScope::Regions, false,
         "mean angle in degrees between the `normal` layers where both cover the pixel"},
        {"iou", "coverage IoU", MetricScope::Outline, true,
         "intersection over union of the coverages"},
        {"differing_pixels", "differing px", MetricScope::Outline, false,
         "pixels covered in one render only"},
        {"max_distance", "outline distance px", MetricScope::Outline, false,
         "largest distance from one outline to the other, pixels"},
        {"mean_distance", "mean outline distance px", MetricScope::Outline, false,
         "mean distance between the outlines, pixels"},
        {"render_seconds", "render s", MetricScope::Render, false, "render time"},
        {"build_seconds", "build s", MetricScope::Render, false, "displacement and BVH build time"},
    };
    return kMetrics;
}

const MetricInfo* find_compare_metric(const std::string& name) {
    for (const MetricInfo& m : compare_metrics())
        if (name == m.name) return &m;
    return nullptr;
}

std::string compare_metric_names() {
    std::string names;
    for (const MetricInfo& m : compare_metrics())
        if (std::string(m.name) != "pixels")
            names += (names.empty() ? "" : ", ") + std::string(m.name);
    return names;
}

}  // namespace relief
