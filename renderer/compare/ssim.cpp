// renderer/compare/ssim.cpp: SSIM (Wang et al. 2004, equation 13, with the paper's window and
// constants).
#include "renderer/compare/ssim.h"

namespace relief {

FloatImage ssim_map(const FloatImage& reference, const FloatImage& test) {
    constexpr float kC1 = 0.01f * 0.01f, kC2 = 0.03f * 0.03f;
    const int w = reference.width, h = reference.height, nc = reference.channels;
    // The five local statistics of every channel, filtered in one pass each.
    FloatImage stats(w, h, 5 * nc);
    for (size_t p = 0; p < reference.pixels(); ++p)
        for (int c = 0; c < nc; ++c) {
            // Centred on 0.5: variances are shift-invariant, and the products of centred values
            // lose far less to cancellation in E[x^2] - E[x]^2.
            const float x = reference.data[p * nc + c] - 0.5f, y = test.data[p * nc + c] - 0.5f;
            float* s = &stats.data[p * 5 * nc + 5 * c];
            s[0] = x;
            s[1] = y;
            s[2] = x * x;
            s[3] = y * y;
            s[4] = x * y;
        }
    const FloatImage m = convolve_separable(stats, gaussian_kernel(1.5f, 5));
    FloatImage out(w, h, 1);
    for (size_t p = 0; p < out.pixels(); ++p) {
        float sum = 0.0f;
        for (int c = 0; c < nc; ++c) {
            const float* s = &m.data[p * 5 * nc + 5 * c];
            const float vx = s[2] - s[0] * s[0], vy = s[3] - s[1] * s[1], cxy = s[4] - s[0] * s[1];
            const float mx = s[0] + 0.5f, my = s[1] + 0.5f;
            sum += ((2.0f * mx * my + kC1) * (2.0f * cxy + kC2)) /
                   ((mx * mx + my * my + kC1) * (vx + vy + kC2));
        }
        out.data[p] = sum / float(nc);
    }
    return out;
}

}  // namespace relief
