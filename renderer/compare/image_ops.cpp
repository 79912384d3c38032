// renderer/compare/image_ops.cpp
#include "renderer/compare/image_ops.h"

#include <algorithm>
#include <cmath>

namespace relief {

FloatImage convolve_separable(const FloatImage& image, const std::vector<float>& kernel) {
    const int r = int(kernel.size()) / 2, w = image.width, h = image.height, nc = image.channels;
    FloatImage tmp(w, h, nc), out(w, h, nc);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < nc; ++c) {
                float s = 0.0f;
                for (int k = -r; k <= r; ++k)
                    s += kernel[size_t(k + r)] * image.at(std::clamp(x + k, 0, w - 1), y, c);
                tmp.at(x, y, c) = s;
            }
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < nc; ++c) {
                float s = 0.0f;
                for (int k = -r; k <= r; ++k)
                    s += kernel[size_t(k + r)] * tmp.at(x, std::clamp(y + k, 0, h - 1), c);
                out.at(x, y, c) = s;
            }
    return out;
}

FloatImage convolve_2d(const FloatImage& image, int channel, const std::vector<float>& kernel,
                       int radius) {
    const int w = image.width, h = image.height, n = 2 * radius + 1;
    FloatImage out(w, h, 1);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float s = 0.0f;
            for (int j = -radius; j <= radius; ++j) {
                const int yy = std::clamp(y + j, 0, h - 1);
                const float* row = &kernel[size_t(j + radius) * n];
                for (int i = -radius; i <= radius; ++i)
                    s += row[i + radius] * image.at(std::clamp(x + i, 0, w - 1), yy, channel);
            }
            out.at(x, y) = s;
        }
    return out;
}

std::vector<float> gaussian_kernel(float sigma, int radius) {
    std::vector<float> k(size_t(2 * radius + 1));
    double sum = 0.0;
    for (int i = -radius; i <= radius; ++i) {
        const double v = std::exp(-double(i) * i / (2.0 * double(sigma) * sigma));
        k[size_t(i + radius)] = float(v);
        sum += v;
    }
    for (float& v : k) v = float(v / sum);
    return k;
}

}  // namespace relief
