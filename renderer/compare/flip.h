// renderer/compare/flip.h: FLIP, the perceptual difference of a test image flipped against a
// reference, implemented from the papers:
//   Andersson, Nilsson, Akenine-Moller, Oskarsson, Astrom, Fairchild, "FLIP: A Difference
//   Evaluator for Alternating Images", HPG 2020 (LDR-FLIP), and
//   Andersson, Nilsson, Shirley, Akenine-Moller, "Visualizing Errors in Rendered High Dynamic
//   Range Images", Eurographics 2021 short paper (HDR-FLIP).
// The error map is in [0, 1]: 0 where the images cannot be told apart, 1 at the largest
// colour difference the model knows (pure green against pure blue).
#pragma once

#include <limits>

#include "renderer/compare/image_ops.h"

namespace relief {

struct FlipParameters {
    /// Pixels per degree of visual angle: a 0.7 m wide 3840-pixel monitor seen from 0.7 m,
    /// the papers' default (about 67 px/deg).
    float pixels_per_degree = 67.0206f;
    /// HDR-FLIP exposure range in stops; NaN = from the reference (start maps its largest
    /// luminance, stop its median, to 0.85 after tonemapping), at least 2 exposures.
    float start_exposure = std::numeric_limits<float>::quiet_NaN();
    float stop_exposure = std::numeric_limits<float>::quiet_NaN();
    int exposures = 0;  ///< 0 = max(2, ceil(stop - start))
};

/// Pixels per degree for a viewer `distance` metres from a monitor `monitor_width` metres wide
/// showing `resolution_x` pixels across.
float flip_pixels_per_degree(float distance, float resolution_x, float monitor_width);

/// LDR-FLIP error map (1 channel) of two linear RGB images with values in [0, 1] (values
/// outside are clamped), same size. Borders are clamped to the edge.
FloatImage flip_ldr(const FloatImage& reference, const FloatImage& test,
                    const FlipParameters& parameters = {});

/// HDR-FLIP: the per-pixel maximum of LDR-FLIP over a range of exposures of two linear HDR RGB
/// images, each exposure tonemapped with the ACES fit of Narkowicz (2015) after a 0.6
/// pre-scale, as the paper does. `used` (optional) receives the exposure range taken.
FloatImage flip_hdr(const FloatImage& reference, const FloatImage& test,
                    const FlipParameters& parameters = {}, float* used_start = nullptr,
                    float* used_stop = nullptr, int* used_count = nullptr);

/// The tonemap HDR-FLIP applies (per channel, input already exposed), without clamping.
float flip_aces_tonemap(float x);

}  // namespace relief
