// renderer/film/height_maps.cpp
#include "renderer/film/height_maps.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numbers>

#include "renderer/math/fft.h"
#include "renderer/util/error.h"

namespace relief {

namespace {

/// Counts finished units of work (rows, columns) and reports the fraction done.
class WorkCounter {
  public:
    WorkCounter(const std::function<void(double)>& report, size_t total)
        : m_report(report), m_total(double(std::max<size_t>(total, 1))) {}
    void add(size_t units) {
        const size_t done = m_done.fetch_add(units) + units;
        if (m_report) m_report(std::min(1.0, double(done) / m_total));
    }

  private:
    const std::function<void(double)>& m_report;
    double m_total;
    std::atomic<size_t> m_done{0};
};

/// Texel index i on an axis of n texels under the wrap mode.
int wrap_index(int i, int n, HeightWrap wrap) {
    if (wrap == HeightWrap::Clamp) return std::clamp(i, 0, n - 1);
    i %= n;
    return i < 0 ? i + n : i;
}

/// Runs body(begin, end) over [0, n) in parallel chunks and counts them on `counter`.
template <typename Body>
void parallel_rows(int n, WorkCounter& counter, const Body& body) {
    tbb::parallel_for(tbb::blocked_range<int>(0, n, 16), [&](const tbb::blocked_range<int>& r) {
        for (int i = r.begin(); i < r.end(); ++i) body(i);
        counter.add(size_t(r.size()));
    });
}

}  // namespace

HeightScale HeightScale::from_units(double depth, double extent_u, double extent_v, int width,
                                    int height) {
    return {depth * double(width) / extent_u, depth * double(height) / extent_v};
}

HeightScale HeightScale::from_strength(double strength) { return {2.0 * strength, 2.0 * strength}; }

std::vector<float> height_to_normal(const float* heights, int width, int height,
                                    const HeightToNormalParams& p) {
    // Cross weights of the smoothing across the difference: central uses only the middle line.
    double w_side = 0.0, w_mid = 1.0, norm = 2.0;
    if (p.filter == SlopeFilter::Sobel) w_side = 1.0, w_mid = 2.0, norm = 8.0;
    if (p.filter == SlopeFilter::Scharr) w_side = 3.0, w_mid = 10.0, norm = 32.0;
    const double inv_norm = 1.0 / norm;
    const double y_sign = p.y == NormalY::Gl ? 1.0 : -1.0;
    std::vector<float> normals(size_t(width) * size_t(height) * 3);
    WorkCounter counter(p.progress, size_t(height));
    parallel_rows(height, counter, [&](int j) {
        const int jm = wrap_index(j - 1, height, p.wrap), jp = wrap_index(j + 1, height, p.wrap);
        const float* row_m = heights + size_t(jm) * width;
        const float* row_0 = heights + size_t(j) * width;
        const float* row_p = heights + size_t(jp) * width;
        for (int i = 0; i < width; ++i) {
            const int im = wrap_index(i - 1, width, p.wrap), ip = wrap_index(i + 1, width, p.wrap);
            // Slopes per texel along +i (right) and +j (down).
            double s_i = double(row_0[ip]) - double(row_0[im]);
            double s_j = double(row_p[i]) - double(row_m[i]);
            if (w_side != 0.0) {
                s_i = w_mid * s_i + w_side * ((double(row_m[ip]) - double(row_m[im])) +
                                              (double(row_p[ip]) - double(row_p[im])));
                s_j = w_mid * s_j + w_side * ((double(row_p[im]) - double(row_m[im])) +
                                              (double(row_p[ip]) - double(row_m[ip])));
            }
            s_i *= inv_norm;
            s_j *= inv_norm;
            // n = (-dz/dX, -dz/dY, 1) with X = +i, Y = -j (up the image).
            const double nx = -p.scale.per_texel_u * s_i;
            const double ny = y_sign * (p.scale.per_texel_v * s_j);
            const double len = std::sqrt(nx * nx + ny * ny + 1.0);
            float* out = &normals[(size_t(j) * width + i) * 3];
            out[0] = float(nx / len);
            out[1] = float(ny / len);
            out[2] = float(1.0 / len);
        }
    });
    return normals;
}

HeightField normal_to_height(const float* normals, int width, int height,
                             const NormalToHeightParams& p) {
    const size_t w = size_t(width), h = size_t(height), n = w * h;
    const double y_sign = p.y == NormalY::Gl ? 1.0 : -1.0;
    // Progress units: slopes (h rows), 4 transform passes (2h + 2w), residual (h rows).
    WorkCounter counter(p.progress, 4 * h + 2 * w);

    // Slopes per texel in height units, g = (dh/di, dh/dj).
    std::vector<double> gi(n), gj(n);
    parallel_rows(height, counter, [&](int j) {
        for (size_t i = 0; i < w; ++i) {
            const float* nv = &normals[(size_t(j) * w + i) * 3];
            const double nz = std::max(double(nv[2]), 0.01);
            gi[size_t(j) * w + i] = -double(nv[0]) / nz / p.scale.per_texel_u;
            gj[size_t(j) * w + i] = y_sign * double(nv[1]) / nz / p.scale.per_texel_v;
        }
    });
    const bool periodic = p.wrap == HeightWrap::Repeat;
    // The target difference across the edge from texel a to texel b (its right or lower
    // neighbour): the two texels' slopes averaged onto the half-texel edge.
    auto edge_x = [&](size_t i, size_t j) {  // edge (i, j) -> (i + 1, j); 0 when absent
        if (i + 1 >= w && !periodic) return 0.0;
        const size_t ip = (i + 1) % w;
        return 0.5 * (gi[j * w + i] + gi[j * w + ip]);
    };
    auto edge_y = [&](size_t i, size_t j) {
        if (j + 1 >= h && !periodic) return 0.0;
        const size_t jp = (j + 1) % h;
        return 0.5 * (gj[j * w + i] + gj[jp * w + i]);
    };
    // div(g): outgoing minus incoming edge differences; with Neumann borders, absent edges
    // contribute nothing (their residuals are not part of the least-squares problem).
    std::vector<double> div(n);
    tbb::parallel_for(size_t(0), h, [&](size_t j) {
        for (size_t i = 0; i < w; ++i) {
            double d = edge_x(i, j) + edge_y(i, j);
            if (i > 0 || periodic) d -= edge_x((i + w - 1) % w, j);
            if (j > 0 || periodic) d -= edge_y(i, (j + h - 1) % h);
            div[j * w + i] = d;
        }
    });

    std::vector<double> result(n);
    if (periodic) {
        // FFT: the 5-point Laplacian's eigenvalues on exp(2 pi i (k x / W + l y / H)) are
        // 2 cos(2 pi k / W) - 2 + 2 cos(2 pi l / H) - 2.
        std::vector<complexd> a(div.begin(), div.end());
        const Fft fft_u(w), fft_v(h);
        auto columns = [&](bool inverse) {
            parallel_rows(width, counter, [&](int i) {
                std::vector<complexd> col(h);
                for (size_t j = 0; j < h; ++j) col[j] = a[j * w + size_t(i)];
                inverse ? fft_v.inverse(col.data()) : fft_v.forward(col.data());
                for (size_t j = 0; j < h; ++j) a[j * w + size_t(i)] = col[j];
            });
        };
        parallel_rows(height, counter, [&](int j) { fft_u.forward(&a[size_t(j) * w]); });
        columns(false);
        for (size_t l = 0; l < h; ++l)
            for (size_t k = 0; k < w; ++k) {
                const double lambda =
                    2.0 * std::cos(2.0 * std::numbers::pi * double(k) / double(w)) - 2.0 +
                    2.0 * std::cos(2.0 * std::numbers::pi * double(l) / double(h)) - 2.0;
                a[l * w + k] = (k == 0 && l == 0) ? complexd(0.0) : a[l * w + k] / lambda;
            }
        columns(true);
        parallel_rows(height, counter, [&](int j) { fft_u.inverse(&a[size_t(j) * w]); });
        for (size_t t = 0; t < n; ++t) result[t] = a[t].real();
    } else {
        // DCT-II: the Neumann 5-point Laplacian's eigenvalues on cos(pi k (2x + 1) / 2W) ...
        // are 2 cos(pi k / W) - 2 + 2 cos(pi l / H) - 2.
        result = div;
        const Dct dct_u(w), dct_v(h);
        parallel_rows(height, counter, [&](int j) { dct_u.forward(&result[size_t(j) * w]); });
        parallel_rows(width, counter, [&](int i) { dct_v.forward(&result[size_t(i)], w); });
        for (size_t l = 0; l < h; ++l)
            for (size_t k = 0; k < w; ++k) {
                const double lambda =
                    2.0 * std::cos(std::numbers::pi * double(k) / double(w)) - 2.0 +
                    2.0 * std::cos(std::numbers::pi * double(l) / double(h)) - 2.0;
                double& c = result[l * w + k];
                c = (k == 0 && l == 0) ? 0.0 : c / lambda;
            }
        parallel_rows(width, counter, [&](int i) { dct_v.inverse(&result[size_t(i)], w); });
        parallel_rows(height, counter, [&](int j) { dct_u.inverse(&result[size_t(j) * w]); });
    }

    HeightField out;
    const auto [lo, hi] = std::minmax_element(result.begin(), result.end());
    const double low = *lo;
    out.range = *hi - *lo;
    out.heights.resize(n);
    for (size_t t = 0; t < n; ++t) out.heights[t] = float(result[t] - low);
    // Residual of the least-squares fit over every edge that is part of the problem.
    double sum = 0.0;
    size_t edges = 0;
    for (size_t j = 0; j < h; ++j)
        for (size_t i = 0; i < w; ++i) {
            if (i + 1 < w || periodic) {
                const double r = result[j * w + (i + 1) % w] - result[j * w + i] - edge_x(i, j);
                sum += r * r, ++edges;
            }
            if (j + 1 < h || periodic) {
                const double r = result[((j + 1) % h) * w + i] - result[j * w + i] - edge_y(i, j);
                sum += r * r, ++edges;
            }
        }
    out.residual_rms = edges ? std::sqrt(sum / double(edges)) : 0.0;
    counter.add(h);
    return out;
}

SlopeFilter parse_slope_filter(const std::string& name) {
    if (name == "central") return SlopeFilter::Central;
    if (name == "sobel") return SlopeFilter::Sobel;
    if (name == "scharr") return SlopeFilter::Scharr;
    throw InputError("unknown filter \"" + name + "\"; valid: central, sobel, scharr");
}

HeightWrap parse_height_wrap(const std::string& name) {
    if (name == "repeat") return HeightWrap::Repeat;
    if (name == "clamp") return HeightWrap::Clamp;
    throw InputError("unknown wrap \"" + name + "\"; valid: repeat, clamp");
}

NormalY parse_normal_y(const std::string& name) {
    if (name == "gl") return NormalY::Gl;
    if (name == "dx") return NormalY::Dx;
    throw InputError("unknown y convention \"" + name + "\"; valid: gl, dx");
}

}  // namespace relief
