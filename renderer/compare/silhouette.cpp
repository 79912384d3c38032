// renderer/compare/silhouette.cpp
#include "renderer/compare/silhouette.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace relief {

size_t Mask::count() const { return size_t(std::count(v.begin(), v.end(), uint8_t(1))); }

Mask coverage_mask(const std::vector<float>& coverage, int width, int height, float threshold) {
    Mask m(width, height);
    for (size_t i = 0; i < m.v.size(); ++i) m.v[i] = coverage[i] > threshold ? 1 : 0;
    return m;
}

Mask boundary(const Mask& mask) {
    Mask b(mask.width, mask.height);
    const int w = mask.width, h = mask.height;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            if (!mask(x, y)) continue;
            const bool edge = (x > 0 && !mask(x - 1, y)) || (x + 1 < w && !mask(x + 1, y)) ||
                              (y > 0 && !mask(x, y - 1)) || (y + 1 < h && !mask(x, y + 1));
            b.v[size_t(y) * w + x] = edge ? 1 : 0;
        }
    return b;
}

namespace {

/// One-dimensional squared distance transform of f (the lower envelope of the parabolas
/// (q - p)^2 + f(p)), in place over n samples with stride.
void edt_1d(float* f, int n, size_t stride, std::vector<float>& d, std::vector<int>& v,
            std::vector<float>& z) {
    constexpr float kInf = std::numeric_limits<float>::infinity();
    int k = 0, first = -1;
    for (int q = 0; q < n; ++q)
        if (f[q * stride] < kInf) {
            first = q;
            break;
        }
    if (first < 0) return;  // no finite sample: the row stays infinite
    v[0] = first;
    z[0] = -kInf;
    z[1] = kInf;
    for (int q = first + 1; q < n; ++q) {
        const float fq = f[q * stride];
        if (!(fq < kInf)) continue;
        // z[0] = -inf, so the loop stops at k = 0 at the latest.
        float s;
        for (;;) {
            const int p = v[size_t(k)];
            s = ((fq + float(q) * q) - (f[p * stride] + float(p) * p)) / (2.0f * float(q - p));
            if (s > z[size_t(k)]) break;
            --k;
        }
        ++k;
        v[size_t(k)] = q;
        z[size_t(k)] = s;
        z[size_t(k) + 1] = kInf;
    }
    k = 0;
    for (int q = 0; q < n; ++q) {
        while (z[size_t(k) + 1] < float(q)) ++k;
        const int p = v[size_t(k)];
        d[size_t(q)] = float(q - p) * float(q - p) + f[p * stride];
    }
    for (int q = 0; q < n; ++q) f[q * stride] = d[size_t(q)];
}

}  // namespace

std::vector<float> distance_transform(const Mask& mask) {
    constexpr float kInf = std::numeric_limits<float>::infinity();
    const int w = mask.width, h = mask.height;
    std::vector<float> f(mask.v.size());
    for (size_t i = 0; i < f.size(); ++i) f[i] = mask.v[i] ? 0.0f : kInf;
    const int n = std::max(w, h);
    std::vector<float> d(static_cast<size_t>(n)), z(static_cast<size_t>(n) + 1);
    std::vector<int> v(static_cast<size_t>(n));
    for (int x = 0; x < w; ++x) edt_1d(&f[size_t(x)], h, size_t(w), d, v, z);
    for (int y = 0; y < h; ++y) edt_1d(&f[size_t(y) * w], w, 1, d, v, z);
    for (float& x : f) x = std::sqrt(x);
    return f;
}

SilhouetteAnalysis analyse_silhouettes(const std::vector<float>& reference_coverage,
                                       const std::vector<float>& test_coverage, int width,
                                       int height, float band_width) {
    SilhouetteAnalysis a;
    a.band_width = band_width;
    a.reference = coverage_mask(reference_coverage, width, height);
    a.test = coverage_mask(test_coverage, width, height);
    const Mask br = boundary(a.reference), bt = boundary(a.test);
    const std::vector<float> dr = distance_transform(br), dt = distance_transform(bt);
    a.band = Mask(width, height);
    a.interior = Mask(width, height);
    size_t both = 0, either = 0;
    for (size_t i = 0; i < a.band.v.size(); ++i) {
        const bool r = a.reference.v[i], t = a.test.v[i];
        both += r && t;
        either += r || t;
        a.differing_pixels += r != t;
        a.band.v[i] = std::min(dr[i], dt[i]) <= band_width ? 1 : 0;
        a.interior.v[i] = r && t && !a.band.v[i] ? 1 : 0;
    }
    a.iou = either ? double(both) / double(either) : 1.0;
    const size_t nr = br.count(), nt = bt.count();
    if (nr == 0 && nt == 0) return a;
    if (nr == 0 || nt == 0) {
        a.max_distance = a.mean_distance = std::hypot(double(width), double(height));
        return a;
    }
    double sum = 0.0;
    for (size_t i = 0; i < br.v.size(); ++i) {
        if (br.v[i]) {
            a.max_distance = std::max(a.max_distance, double(dt[i]));
            sum += dt[i];
        }
        if (bt.v[i]) {
            a.max_distance = std::max(a.max_distance, double(dr[i]));
            sum += dr[i];
        }
    }
    a.mean_distance = sum / double(nr + nt);
    return a;
}

}  // namespace relief
