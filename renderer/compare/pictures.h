// renderer/compare/pictures.h: the pictures a comparison writes: display images, error heat
// maps with a colour bar, and silhouette masks.
#pragma once

#include <string>

#include "renderer/compare/image_ops.h"
#include "renderer/compare/silhouette.h"

namespace relief {

/// The display transform of previews and of the display metrics (PSNR, SSIM, LDR-FLIP):
/// linear radiance times 2^exposure, clamped to [0, 1]. (The sRGB encoding comes after, in
/// the PNG, and inside SSIM's input; FLIP takes the linear values.)
FloatImage display_linear(const FloatImage& rgb, float exposure);
/// display_linear, then the sRGB transfer function: what the PNG preview shows.
FloatImage display_srgb(const FloatImage& rgb, float exposure);

/// The colour of `t` in [0, 1] on the heat-map scale: black through purple, red and orange
/// to pale yellow, monotonic in lightness so that it reads in greyscale too.
void heat_colour(float t, unsigned char rgb[3]);

/// Writes `error` (1 channel, values in [0, `scale_max`]) as a heat-map PNG with a colour bar
/// and its labels ("0", the middle, `scale_max`, and `title`) under the image.
void write_heatmap(const std::string& path, const FloatImage& error, float scale_max,
                   const std::string& title);

/// Writes the silhouette picture: grey where both images cover the pixel (lighter inside the
/// band), red where only the reference does, cyan where only the test does, dark yellow for
/// the band over background, black elsewhere.
void write_silhouette_picture(const std::string& path, const SilhouetteAnalysis& a);

}  // namespace relief
