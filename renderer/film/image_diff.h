// renderer/film/image_diff.h: metrics between two images over chosen layers (relief diff).
#pragma once

#include <string>
#include <vector>

namespace relief {

/// Epsilon of relMSE = mean((a - b)^2 / (b^2 + eps)) (Rousselle et al. 2011); b is the reference.
inline constexpr double kRelMseEpsilon = 1e-2;

/// One value's term of relMSE, (t - r)^2 / (r^2 + epsilon): the one definition that relief
/// diff, relief compare's metrics and its reference check share.
inline double relmse_term(double test, double reference) {
    const double d = test - reference;
    return d * d / (reference * reference + kRelMseEpsilon);
}

struct DiffMetrics {
    double rmse = 0.0;
    double relmse = 0.0;
    double psnr = 0.0;  ///< 20 log10(1 / RMSE): MAX = 1 (display-referred white)
    double max_error = 0.0;
    int max_x = 0, max_y = 0;
    std::string max_channel;
    size_t values = 0;  ///< pixels x channels compared
};

/// A loaded image with named channels ("R", "normal.X", ...).
struct ImageData {
    std::string path;
    int width = 0, height = 0;
    std::vector<std::string> channels;
    std::vector<float> pixels;  ///< interleaved
    int channel_index(const std::string& name) const;
};

/// Reads any image OIIO can read (EXR layers keep their channel names). InputError on failure,
/// and, from the header alone, before any pixel is decoded, when a side exceeds max_side or
/// width * height exceeds max_pixels (the data window or the display window).
ImageData read_image(const std::string& path, int max_side = 65536,
                     long long max_pixels = 1LL << 28);

/// The channel names a layer selection means in `image`: "beauty" = R,G,B; a layer name such
/// as "normal" = every "normal.*" channel; a full channel name is itself. InputError if absent.
/// Each channel appears once, in the order first named.
std::vector<std::string> resolve_layers(const ImageData& image,
                                        const std::vector<std::string>& layers);

/// Compares `test` with `reference` over `channels` (both must have them, same size).
/// Writes |test - reference| per channel into `error_image` (width x height x channels).
DiffMetrics compare_images(const ImageData& test, const ImageData& reference,
                           const std::vector<std::string>& channels,
                           std::vector<float>* error_image);

}  // namespace relief
