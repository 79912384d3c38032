// renderer/compare/ssim.h: the structural similarity index of Wang, Bovik, Sheikh and
// Simoncelli, "Image Quality Assessment: From Error Visibility to Structural Similarity",
// IEEE TIP 13(4), 2004: local means, variances and covariance under an 11 x 11 Gaussian
// window (sigma 1.5), C1 = (0.01 L)^2, C2 = (0.03 L)^2 with dynamic range L = 1.
#pragma once

#include "renderer/compare/image_ops.h"

namespace relief {

/// The SSIM map (1 channel) of two display-referred images with values in [0, 1] (any number
/// of channels, same size): SSIM per channel, averaged over channels. Borders are clamped to
/// the edge so that every pixel has a value (regions can then be averaged). 1 = identical.
FloatImage ssim_map(const FloatImage& reference, const FloatImage& test);

}  // namespace relief
