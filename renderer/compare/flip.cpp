// renderer/compare/flip.cpp: LDR-FLIP and HDR-FLIP (see flip.h for the papers).
//
// LDR-FLIP has two pipelines that meet at the end:
//  - colour: both images go to the opponent space YyCxCz (a linearised CIELAB), each channel
//    is low-passed with a contrast sensitivity function of the viewing distance, the result
//    goes back to RGB (clamped), to CIELAB with the Hunt adjustment (a, b scaled by 0.01 L),
//    and the HyAB distance |dL| + |d(a, b)| is compressed (power 0.7) and remapped so that
//    the largest possible difference is 1 (HPG 2020, section 4);
//  - features: edges and points of the achromatic channel, found with first and second
//    derivatives of a Gaussian whose width is set by the eye's resolution; the feature
//    difference is the larger of the two magnitude differences (section 5).
// The final error is colour_error ^ (1 - feature_error), so a lost or moved edge raises even
// a small colour difference.
#include "renderer/compare/flip.h"

#include <algorithm>
#include <cmath>

namespace relief {

namespace {

constexpr float kPi = 3.14159265358979f;

// Colour pipeline constants (HPG 2020, section 4).
constexpr float kQc = 0.7f;   // compression exponent of the HyAB distance
constexpr float kPc = 0.4f;   // the remap's knee, as a fraction of the largest distance ...
constexpr float kPt = 0.95f;  // ... and the error value at the knee
// Feature pipeline constants (section 5).
constexpr float kQf = 0.5f;    // compression exponent of the feature difference
constexpr float kGw = 0.082f;  // width of the feature filters, degrees of visual angle
constexpr float kWhite[3] = {0.950428545f, 1.0f, 1.088900371f};  // XYZ of linear RGB (1,1,1)

// Contrast sensitivity as a sum of two Gaussians in the spatial domain:
// a1 sqrt(pi/b1) exp(-pi^2 x^2 / b1) + a2 sqrt(pi/b2) exp(-pi^2 x^2 / b2), x in degrees,
// one per opponent channel (achromatic, red-green, blue-yellow), from the paper's fit.
struct Csf {
    float a1, b1, a2, b2;
};
constexpr Csf kCsf[3] = {
    {1.0f, 0.0047f, 0.0f, 1e-5f},
    {1.0f, 0.0053f, 0.0f, 1e-5f},
    {34.1f, 0.04f, 13.5f, 0.025f},
};

void rgb_to_xyz(const float* rgb, float* xyz) {
    xyz[0] = 0.4124564f * rgb[0] + 0.3575761f * rgb[1] + 0.1804375f * rgb[2];
    xyz[1] = 0.2126729f * rgb[0] + 0.7151522f * rgb[1] + 0.0721750f * rgb[2];
    xyz[2] = 0.0193339f * rgb[0] + 0.1191920f * rgb[1] + 0.9503041f * rgb[2];
}

void xyz_to_rgb(const float* xyz, float* rgb) {
    rgb[0] = 3.2404542f * xyz[0] - 1.5371385f * xyz[1] - 0.4985314f * xyz[2];
    rgb[1] = -0.9692660f * xyz[0] + 1.8760108f * xyz[1] + 0.0415560f * xyz[2];
    rgb[2] = 0.0556434f * xyz[0] - 0.2040259f * xyz[1] + 1.0572252f * xyz[2];
}

void xyz_to_ycxcz(const float* xyz, float* o) {
    const float x = xyz[0] / kWhite[0], y = xyz[1] / kWhite[1], z = xyz[2] / kWhite[2];
    o[0] = 116.0f * y - 16.0f;
    o[1] = 500.0f * (x - y);
    o[2] = 200.0f * (y - z);
}

void ycxcz_to_xyz(const float* c, float* xyz) {
    const float y = (c[0] + 16.0f) / 116.0f;
    xyz[0] = (c[1] / 500.0f + y) * kWhite[0];
    xyz[1] = y * kWhite[1];
    xyz[2] = (y - c[2] / 200.0f) * kWhite[2];
}

/// XYZ of pixel p of a linear RGB image, its values clamped to [0, 1] first.
void clamped_xyz(const FloatImage& rgb, size_t p, float* xyz) {
    float c[3];
    for (int k = 0; k < 3; ++k) c[k] = std::clamp(rgb.data[p * 3 + k], 0.0f, 1.0f);
    rgb_to_xyz(c, xyz);
}

float lab_f(float t) {
    constexpr float d = 6.0f / 29.0f;
    return t > d * d * d ? std::cbrt(t) : t / (3.0f * d * d) + 4.0f / 29.0f;
}

/// CIELAB of linear RGB, with the Hunt adjustment (chroma scaled by 0.01 L).
void rgb_to_hunt_lab(const float* rgb, float* lab) {
    float xyz[3];
    rgb_to_xyz(rgb, xyz);
    const float fx = lab_f(xyz[0] / kWhite[0]), fy = lab_f(xyz[1] / kWhite[1]),
                fz = lab_f(xyz[2] / kWhite[2]);
    const float l = 116.0f * fy - 16.0f;
    lab[0] = l;
    lab[1] = 0.01f * l * 500.0f * (fx - fy);
    lab[2] = 0.01f * l * 200.0f * (fy - fz);
}

float hyab(const float* a, const float* b) {
    const float da = a[1] - b[1], db = a[2] - b[2];
    return std::abs(a[0] - b[0]) + std::sqrt(da * da + db * db);
}

/// The largest compressed HyAB distance, between green and blue (the paper's choice).
float max_colour_distance() {
    const float green[3] = {0, 1, 0}, blue[3] = {0, 0, 1};
    float lg[3], lb[3];
    rgb_to_hunt_lab(green, lg);
    rgb_to_hunt_lab(blue, lb);
    return std::pow(hyab(lg, lb), kQc);
}

/// The CSF-filtered image in Hunt-adjusted CIELAB (3 channels).
FloatImage filtered_hunt_lab(const FloatImage& rgb, float ppd) {
    const int w = rgb.width, h = rgb.height;
    FloatImage opp(w, h, 3);
    for (size_t p = 0; p < rgb.pixels(); ++p) {
        float xyz[3];
        clamped_xyz(rgb, p, xyz);
        xyz_to_ycxcz(xyz, &opp.data[p * 3]);
    }
    // The kernel radius covers three standard deviations of the widest Gaussian
    // (sigma = sqrt(b / (2 pi^2)) degrees).
    float b_max = 0.0f;
    for (const Csf& f : kCsf) b_max = std::max({b_max, f.b1, f.b2});
    const int radius = int(std::ceil(3.0f * std::sqrt(b_max / (2.0f * kPi * kPi)) * ppd));
    FloatImage filtered(w, h, 3);
    for (int ch = 0; ch < 3; ++ch) {
        // Each Gaussian term is separable; the sum of the two is normalised as a whole.
        const Csf& f = kCsf[ch];
        std::vector<float> g1(size_t(2 * radius + 1)), g2(g1.size());
        double s1 = 0.0, s2 = 0.0;
        for (int i = -radius; i <= radius; ++i) {
            const float x = float(i) / ppd;
            g1[size_t(i + radius)] = std::exp(-kPi * kPi * x * x / f.b1);
            g2[size_t(i + radius)] = std::exp(-kPi * kPi * x * x / f.b2);
            s1 += g1[size_t(i + radius)];
            s2 += g2[size_t(i + radius)];
        }
        const double w1 = f.a1 * std::sqrt(kPi / f.b1) * s1 * s1;  // 2D sum of term 1
        const double w2 = f.a2 * std::sqrt(kPi / f.b2) * s2 * s2;
        for (float& v : g1) v = float(v / s1);
        for (float& v : g2) v = float(v / s2);
        FloatImage one(w, h, 1);
        for (size_t p = 0; p < opp.pixels(); ++p) one.data[p] = opp.data[p * 3 + ch];
        const FloatImage f1 = convolve_separable(one, g1);
        FloatImage f2;
        if (w2 > 0.0) f2 = convolve_separable(one, g2);
        for (size_t p = 0; p < opp.pixels(); ++p)
            filtered.data[p * 3 + ch] =
                float((w1 * f1.data[p] + (w2 > 0.0 ? w2 * f2.data[p] : 0.0)) / (w1 + w2));
    }
    for (size_t p = 0; p < filtered.pixels(); ++p) {
        float xyz[3], c[3];
        ycxcz_to_xyz(&filtered.data[p * 3], xyz);
        xyz_to_rgb(xyz, c);
        for (float& v : c) v = std::clamp(v, 0.0f, 1.0f);
        rgb_to_hunt_lab(c, &filtered.data[p * 3]);
    }
    return filtered;
}

/// Normalises a derivative kernel so its positive weights sum to 1 and its negative ones to
/// -1 (the paper's normalisation, which makes the response independent of the filter width).
void normalise_signed(std::vector<float>& k) {
    double pos = 0.0, neg = 0.0;
    for (float v : k) (v > 0.0f ? pos : neg) += v;
    for (float& v : k) {
        if (v > 0.0f && pos > 0.0) v = float(v / pos);
        if (v < 0.0f && neg < 0.0) v = float(v / -neg);
    }
}

struct FeatureMaps {
    FloatImage edge, point;  ///< gradient magnitudes of the first and second derivatives
};

FeatureMaps features(const FloatImage& rgb, float ppd) {
    const int w = rgb.width, h = rgb.height;
    // Achromatic channel normalised to [0, 1]: (Yy + 16) / 116 = Y / Y_white.
    FloatImage y(w, h, 1);
    for (size_t p = 0; p < rgb.pixels(); ++p) {
        float xyz[3];
        clamped_xyz(rgb, p, xyz);
        y.data[p] = xyz[1] / kWhite[1];
    }
    // The derivative-of-Gaussian filters are separable: the derivative along one axis times
    // a Gaussian along the other. Normalising the 1D parts (the derivative's positive and
    // negative weights to +1 and -1, the Gaussian to 1) normalises the 2D kernel the same way.
    const float sigma = 0.5f * kGw * ppd;
    const int r = int(std::ceil(3.0f * sigma));
    std::vector<float> d1(size_t(2 * r + 1)), d2(d1.size());
    for (int i = -r; i <= r; ++i) {
        const float g = std::exp(-float(i * i) / (2.0f * sigma * sigma));
        d1[size_t(i + r)] = -float(i) * g;                                // d/dx
        d2[size_t(i + r)] = (float(i * i) / (sigma * sigma) - 1.0f) * g;  // d2/dx2
    }
    normalise_signed(d1);
    normalise_signed(d2);
    const std::vector<float> g = gaussian_kernel(sigma, r);
    const FloatImage gx = convolve_xy(y, d1, g), gy = convolve_xy(y, g, d1);
    const FloatImage hx = convolve_xy(y, d2, g), hy = convolve_xy(y, g, d2);
    FeatureMaps m{FloatImage(w, h, 1), FloatImage(w, h, 1)};
    for (size_t p = 0; p < y.pixels(); ++p) {
        m.edge.data[p] = std::hypot(gx.data[p], gy.data[p]);
        m.point.data[p] = std::hypot(hx.data[p], hy.data[p]);
    }
    return m;
}

}  // namespace

float flip_pixels_per_degree(float distance, float resolution_x, float monitor_width) {
    return distance * (resolution_x / monitor_width) * (kPi / 180.0f);
}

FloatImage flip_ldr(const FloatImage& reference, const FloatImage& test,
                    const FlipParameters& parameters) {
    const float ppd = parameters.pixels_per_degree;
    const FloatImage lab_r = filtered_hunt_lab(reference, ppd);
    const FloatImage lab_t = filtered_hunt_lab(test, ppd);
    const FeatureMaps fr = features(reference, ppd), ft = features(test, ppd);
    const float cmax = max_colour_distance();
    FloatImage out(reference.width, reference.height, 1);
    for (size_t p = 0; p < out.pixels(); ++p) {
        const float d = std::pow(hyab(&lab_r.data[p * 3], &lab_t.data[p * 3]), kQc);
        const float colour = d < kPc * cmax
                                 ? kPt / (kPc * cmax) * d
                                 : kPt + (d - kPc * cmax) / (cmax - kPc * cmax) * (1.0f - kPt);
        const float feature = std::pow(std::max(std::abs(fr.edge.data[p] - ft.edge.data[p]),
                                                std::abs(fr.point.data[p] - ft.point.data[p])) /
                                           std::sqrt(2.0f),
                                       kQf);
        out.data[p] = std::clamp(std::pow(colour, 1.0f - std::min(feature, 1.0f)), 0.0f, 1.0f);
    }
    return out;
}

float flip_aces_tonemap(float x) {
    // Narkowicz's fit x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14) of x' = 0.6 x.
    const float k0 = 0.6f * 0.6f * 2.51f, k1 = 0.6f * 0.03f, k3 = 0.6f * 0.6f * 2.43f,
                k4 = 0.6f * 0.59f, k5 = 0.14f;
    return (k0 * x * x + k1 * x) / (k3 * x * x + k4 * x + k5);
}

FloatImage flip_hdr(const FloatImage& reference, const FloatImage& test,
                    const FlipParameters& parameters, float* used_start, float* used_stop,
                    int* used_count) {
    float start = parameters.start_exposure, stop = parameters.stop_exposure;
    if (std::isnan(start) || std::isnan(stop)) {
        // The exposure at which the tonemap reaches 0.85 for luminance L is log2(x85 / L),
        // with x85 the positive root of (k0 - t k3) x^2 + (k1 - t k4) x - t k5 = 0.
        const double t = 0.85, k0 = 0.36 * 2.51, k1 = 0.6 * 0.03, k3 = 0.36 * 2.43, k4 = 0.6 * 0.59,
                     k5 = 0.14;
        const double a = k0 - t * k3, b = k1 - t * k4, c = -t * k5;
        const double x85 = (-b + std::sqrt(b * b - 4.0 * a * c)) / (2.0 * a);
        std::vector<float> lum(reference.pixels());
        for (size_t p = 0; p < lum.size(); ++p) {
            float xyz[3], rgb[3];
            for (int k = 0; k < 3; ++k) rgb[k] = std::max(reference.data[p * 3 + k], 0.0f);
            rgb_to_xyz(rgb, xyz);
            lum[p] = xyz[1];
        }
        const float y_max = lum.empty() ? 0.0f : *std::max_element(lum.begin(), lum.end());
        std::nth_element(lum.begin(), lum.begin() + lum.size() / 2, lum.end());
        float y_median = lum.empty() ? 0.0f : lum[lum.size() / 2];
        // A black reference has no exposure range of its own: take the unit one.
        const float floor = 1e-6f;
        const float hi = std::max(y_max, floor), med = std::clamp(y_median, floor, hi);
        if (std::isnan(start)) start = float(std::log2(x85 / hi));
        if (std::isnan(stop)) stop = float(std::log2(x85 / med));
        stop = std::max(stop, start);
    }
    int count =
        parameters.exposures > 0 ? parameters.exposures : std::max(2, int(std::ceil(stop - start)));
    if (used_start) *used_start = start;
    if (used_stop) *used_stop = stop;
    if (used_count) *used_count = count;
    FloatImage out(reference.width, reference.height, 1, 0.0f);
    FloatImage r(reference.width, reference.height, 3), s(reference.width, reference.height, 3);
    for (int e = 0; e < count; ++e) {
        const float exposure =
            count > 1 ? start + (stop - start) * float(e) / float(count - 1) : start;
        const float scale = std::exp2(exposure);
        for (size_t i = 0; i < r.data.size(); ++i) {
            r.data[i] = std::clamp(flip_aces_tonemap(reference.data[i] * scale), 0.0f, 1.0f);
            s.data[i] = std::clamp(flip_aces_tonemap(test.data[i] * scale), 0.0f, 1.0f);
        }
        const FloatImage m = flip_ldr(r, s, parameters);
        for (size_t p = 0; p < out.pixels(); ++p) out.data[p] = std::max(out.data[p], m.data[p]);
    }
    return out;
}

}  // namespace relief
