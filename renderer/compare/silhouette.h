// renderer/compare/silhouette.h: where a technique's outline differs from the reference's.
// Coverage (the beauty alpha) thresholded at 0.5 gives a mask per image; its boundary is the
// set of covered pixels with an uncovered 4-neighbour inside the image (the image border is
// not a silhouette). Distances are Euclidean, in pixels, between pixel centres.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace relief {

/// A binary image, row-major.
struct Mask {
    int width = 0, height = 0;
    std::vector<uint8_t> v;
    Mask() = default;
    Mask(int w, int h) : width(w), height(h), v(size_t(w) * h, 0) {}
    bool operator()(int x, int y) const { return v[size_t(y) * width + x] != 0; }
    size_t count() const;
};

/// coverage[p] > threshold.
Mask coverage_mask(const std::vector<float>& coverage, int width, int height,
                   float threshold = 0.5f);
/// Covered pixels with at least one uncovered 4-neighbour.
Mask boundary(const Mask& mask);
/// Euclidean distance (pixels) from every pixel to the nearest set pixel of `mask`; +inf
/// everywhere when the mask is empty. Exact, linear time: Felzenszwalb and Huttenlocher,
/// "Distance Transforms of Sampled Functions", Theory of Computing 8, 2012, section 2.
std::vector<float> distance_transform(const Mask& mask);

/// The regions the comparison reports, and the outline measures.
struct SilhouetteAnalysis {
    Mask reference, test;  ///< coverage masks
    Mask band;             ///< within band_width px of either boundary: "silhouette"
    Mask interior;         ///< covered in both and outside the band
    float band_width = 0.0f;
    double iou = 1.0;             ///< |R and T| / |R or T| (1 when both are empty)
    size_t differing_pixels = 0;  ///< |R xor T|
    double max_distance = 0.0;    ///< symmetric Hausdorff distance of the two boundaries
    double mean_distance = 0.0;   ///< mean over both boundaries of the distance to the other
};

/// Analyses two coverage images. When exactly one boundary is empty the distances are the
/// image diagonal (the outline is entirely missing or entirely new).
SilhouetteAnalysis analyse_silhouettes(const std::vector<float>& reference_coverage,
                                       const std::vector<float>& test_coverage, int width,
                                       int height, float band_width);

}  // namespace relief
