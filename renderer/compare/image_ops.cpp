// renderer/compare/image_ops.cpp
#include "renderer/compare/image_ops.h"

#include <algorithm>
#include <cmath>

namespace relief {

FloatImage convolve_xy(const FloatImage& image, const std::vector<float>& kx,
                       const std::vector<float>& ky) {
    const int rx = int(kx.size()) / 2, ry = int(ky.size()) / 2;
    const int w = image.width, h = image.height, nc = image.channels;
    FloatImage tmp(w, h, nc), out(w, h, nc);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < nc; ++c) {
                float s = 0.0f;
                for (int k = -rx; k <= rx; ++k)
                    s += kx[size_t(k + rx)] * image.at(std::clamp(x + k, 0, w - 1), y, c);
                tmp.at(x, y, c) = s;
            }
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < nc; ++c) {
                float s = 0.0f;
                for (int k = -ry; k <= ry; ++k)
                    s += ky[size_t(k + ry)] * tmp.at(x, std::clamp(y + k, 0, h - 1), c);
                out.at(x, y, c) = s;
            }
    return out;
}

FloatImage convolve_separable(const FloatImage& image, const std::vector<float>& kernel) {
    return convolve_xy(image, kernel, kernel);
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
