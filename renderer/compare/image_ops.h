// renderer/compare/image_ops.h: the small float-image type the comparison metrics work on,
// and the filters they share (separable and small 2D convolutions with clamped borders).
#pragma once

#include <cstddef>
#include <vector>

namespace relief {

/// A width x height image of `channels` interleaved floats.
struct FloatImage {
    int width = 0, height = 0, channels = 1;
    std::vector<float> data;

    FloatImage() = default;
    FloatImage(int w, int h, int c, float fill = 0.0f)
        : width(w), height(h), channels(c), data(size_t(w) * h * c, fill) {}
    size_t pixels() const { return size_t(width) * height; }
    float& at(int x, int y, int c = 0) { return data[(size_t(y) * width + x) * channels + c]; }
    float at(int x, int y, int c = 0) const { return data[(size_t(y) * width + x) * channels + c]; }
};

/// Convolves every channel with the separable kernel k(x) k(y) (odd length, centred), with
/// clamp-to-edge borders.
FloatImage convolve_separable(const FloatImage& image, const std::vector<float>& kernel);

/// Convolves every channel with kx along x and then ky along y (odd lengths, centred),
/// clamp-to-edge: the separable kernel kx(i) ky(j).
FloatImage convolve_xy(const FloatImage& image, const std::vector<float>& kx,
                       const std::vector<float>& ky);

/// A normalised 1D Gaussian of standard deviation `sigma` with 2 * radius + 1 taps.
std::vector<float> gaussian_kernel(float sigma, int radius);

}  // namespace relief
