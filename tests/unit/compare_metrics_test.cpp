// Tests of the comparison metrics: FLIP (properties stated in the HPG 2020 and EGSR 2021
// papers), SSIM (Wang et al. 2004), the distance transform and the silhouette analysis.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "renderer/compare/flip.h"
#include "renderer/compare/silhouette.h"
#include "renderer/compare/ssim.h"

using namespace relief;

namespace {

FloatImage flat(int w, int h, float r, float g, float b) {
    FloatImage im(w, h, 3);
    for (size_t p = 0; p < im.pixels(); ++p) {
        im.data[p * 3 + 0] = r;
        im.data[p * 3 + 1] = g;
        im.data[p * 3 + 2] = b;
    }
    return im;
}

/// A vertical step edge: `lo` left of column `edge`, `hi` from it on.
FloatImage step(int w, int h, int edge, float lo, float hi) {
    FloatImage im(w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c) im.at(x, y, c) = x < edge ? lo : hi;
    return im;
}

double mean(const FloatImage& m) {
    double s = 0.0;
    for (float v : m.data) s += v;
    return s / double(m.data.size());
}

}  // namespace

TEST(Flip, IdenticalImagesGiveZero) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    FloatImage a(48, 40, 3);
    for (float& v : a.data) v = u(rng);
    const FloatImage m = flip_ldr(a, a);
    for (float v : m.data) ASSERT_EQ(v, 0.0f);
    FloatImage hdr = a;
    for (float& v : hdr.data) v *= 20.0f;
    const FloatImage mh = flip_hdr(hdr, hdr);
    for (float v : mh.data) ASSERT_EQ(v, 0.0f);
}

TEST(Flip, GreenAgainstBlueIsTheLargestErrorOne) {
    // The paper normalises the colour error by the HyAB distance of pure green and pure blue.
    const FloatImage m = flip_ldr(flat(16, 16, 0, 1, 0), flat(16, 16, 0, 0, 1));
    for (float v : m.data) EXPECT_NEAR(v, 1.0f, 1e-5f);
}

TEST(Flip, ErrorStaysInUnitRangeAndIsSymmetricInItsArguments) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    FloatImage a(40, 40, 3), b(40, 40, 3);
    for (float& v : a.data) v = u(rng);
    for (float& v : b.data) v = u(rng);
    const FloatImage ab = flip_ldr(a, b), ba = flip_ldr(b, a);
    for (size_t i = 0; i < ab.data.size(); ++i) {
        ASSERT_GE(ab.data[i], 0.0f);
        ASSERT_LE(ab.data[i], 1.0f);
        // Every step of the model is symmetric in the two images.
        ASSERT_NEAR(ab.data[i], ba.data[i], 1e-5f);
    }
}

TEST(Flip, ErrorGrowsWithContrast) {
    // A grey field against the same field with a brighter square: more contrast, more error.
    const FloatImage ref = flat(64, 64, 0.3f, 0.3f, 0.3f);
    double last = 0.0;
    for (float delta : {0.02f, 0.05f, 0.1f, 0.2f, 0.4f}) {
        FloatImage test = ref;
        for (int y = 24; y < 40; ++y)
            for (int x = 24; x < 40; ++x)
                for (int c = 0; c < 3; ++c) test.at(x, y, c) += delta;
        const double e = mean(flip_ldr(ref, test));
        EXPECT_GT(e, last) << "delta " << delta;
        last = e;
    }
}

TEST(Flip, ErrorGrowsWithAnEdgeShift) {
    // The same step edge moved by s pixels: the error grows with s (more pixels change, and
    // the feature pipeline sees the edge in a new place).
    const FloatImage ref = step(64, 16, 32, 0.1f, 0.8f);
    EXPECT_EQ(mean(flip_ldr(ref, step(64, 16, 32, 0.1f, 0.8f))), 0.0);
    double last = 0.0;
    for (int s : {1, 2, 4, 8}) {
        const FloatImage m = flip_ldr(ref, step(64, 16, 32 + s, 0.1f, 0.8f));
        const double e = mean(m);
        EXPECT_GT(e, last) << "shift " << s;
        last = e;
        // The error is where the edge was and went, not far away from it.
        EXPECT_LT(m.at(4, 8), 1e-3f);
        EXPECT_GT(m.at(32, 8), 0.1f);
    }
}

TEST(Flip, FineDetailMattersLessFromFurtherAway) {
    // A one-pixel checkerboard against its mean: seen from further away (more pixels per
    // degree) the eye's contrast sensitivity blurs it towards the mean.
    FloatImage checker(64, 64, 3);
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x)
            for (int c = 0; c < 3; ++c) checker.at(x, y, c) = ((x + y) & 1) ? 0.8f : 0.2f;
    const FloatImage grey = flat(64, 64, 0.5f, 0.5f, 0.5f);
    FlipParameters near_view, far_view;
    near_view.pixels_per_degree = 10.0f;
    far_view.pixels_per_degree = 120.0f;
    EXPECT_GT(mean(flip_ldr(checker, grey, near_view)), mean(flip_ldr(checker, grey, far_view)));
    EXPECT_NEAR(flip_pixels_per_degree(0.7f, 3840.0f, 0.7f), 67.02f, 0.01f);
}

TEST(Flip, HdrFlipFollowsTheReferenceExposure) {
    // HDR-FLIP takes its exposure range from the reference, so scaling both images by the
    // same factor leaves the error map unchanged (up to rounding).
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> u(0.0f, 4.0f);
    FloatImage a(32, 32, 3), b(32, 32, 3);
    for (size_t i = 0; i < a.data.size(); ++i) {
        a.data[i] = u(rng);
        b.data[i] = a.data[i] * (1.0f + 0.3f * (u(rng) - 2.0f) / 2.0f);
    }
    FloatImage a8 = a, b8 = b;
    for (float& v : a8.data) v *= 8.0f;
    for (float& v : b8.data) v *= 8.0f;
    float start = 0, stop = 0, start8 = 0, stop8 = 0;
    int n = 0, n8 = 0;
    const FloatImage m = flip_hdr(a, b, {}, &start, &stop, &n);
    const FloatImage m8 = flip_hdr(a8, b8, {}, &start8, &stop8, &n8);
    EXPECT_NEAR(start8, start - 3.0f, 1e-4f);
    EXPECT_NEAR(stop8, stop - 3.0f, 1e-4f);
    EXPECT_EQ(n, n8);
    EXPECT_GE(n, 2);
    for (size_t i = 0; i < m.data.size(); ++i) ASSERT_NEAR(m.data[i], m8.data[i], 2e-3f);
    EXPECT_GT(mean(m), 0.01);
    // The range starts where the reference's brightest pixel tonemaps to 0.85.
    float y_max = 0.0f;
    for (size_t p = 0; p < a.pixels(); ++p)
        y_max = std::max(y_max, 0.2126729f * a.data[p * 3] + 0.7151522f * a.data[p * 3 + 1] +
                                    0.0721750f * a.data[p * 3 + 2]);
    EXPECT_NEAR(flip_aces_tonemap(std::exp2(start) * y_max), 0.85f, 1e-4f);
    EXPECT_EQ(flip_aces_tonemap(0.0f), 0.0f);
    EXPECT_LT(flip_aces_tonemap(100.0f), 1.04f);
}

TEST(Ssim, IdenticalIsOneAndNoiseLowersIt) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(0.2f, 0.8f);
    std::normal_distribution<float> noise(0.0f, 1.0f);
    FloatImage a(48, 48, 3);
    for (float& v : a.data) v = u(rng);
    for (float v : ssim_map(a, a).data) ASSERT_NEAR(v, 1.0f, 1e-5f);
    double last = 1.0;
    for (float sigma : {0.01f, 0.05f, 0.2f, 0.5f}) {
        FloatImage b = a;
        for (float& v : b.data) v += sigma * noise(rng);
        const double s = mean(ssim_map(a, b));
        EXPECT_LT(s, last) << "sigma " << sigma;
        last = s;
    }
    EXPECT_LT(last, 0.5);
}

TEST(Ssim, MatchesTheClosedFormOnFlatImages) {
    // Flat images have no variance, so SSIM is the luminance term (2 x y + C1)/(x^2 + y^2 + C1).
    const FloatImage a = flat(20, 20, 0.4f, 0.4f, 0.4f), b = flat(20, 20, 0.6f, 0.6f, 0.6f);
    const double c1 = 1e-4, want = (2 * 0.4 * 0.6 + c1) / (0.16 + 0.36 + c1);
    // The local statistics are float sums: E[x^2] - E[x]^2 carries ~1e-8 of rounding, which
    // C2 = 9e-4 turns into ~1e-5 of SSIM.
    for (float v : ssim_map(a, b).data) ASSERT_NEAR(v, want, 3e-5);
}

TEST(DistanceTransform, MatchesBruteForce) {
    std::mt19937 rng(13);
    for (int trial = 0; trial < 5; ++trial) {
        const int w = 37 + trial * 7, h = 23 + trial * 5;
        Mask m(w, h);
        std::bernoulli_distribution on(trial == 0 ? 0.002 : 0.03);
        for (auto& v : m.v) v = on(rng) ? 1 : 0;
        m.v[size_t(trial)] = 1;  // never empty
        const std::vector<float> d = distance_transform(m);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                double best = 1e30;
                for (int j = 0; j < h; ++j)
                    for (int i = 0; i < w; ++i)
                        if (m(i, j))
                            best = std::min(best, std::hypot(double(i - x), double(j - y)));
                ASSERT_NEAR(d[size_t(y) * w + x], best, 1e-4) << x << "," << y;
            }
    }
    const std::vector<float> empty = distance_transform(Mask(8, 8));
    for (float v : empty) EXPECT_TRUE(std::isinf(v));
}

TEST(Silhouettes, TwoDiscsGiveTheirRadiusDifference) {
    const int n = 128;
    auto disc = [&](double r) {
        std::vector<float> c(size_t(n) * n);
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x)
                c[size_t(y) * n + x] = std::hypot(x - 63.5, y - 63.5) < r ? 1.0f : 0.0f;
        return c;
    };
    const SilhouetteAnalysis same = analyse_silhouettes(disc(40), disc(40), n, n, 2.0f);
    EXPECT_EQ(same.iou, 1.0);
    EXPECT_EQ(same.differing_pixels, 0u);
    EXPECT_EQ(same.max_distance, 0.0);
    const SilhouetteAnalysis a = analyse_silhouettes(disc(40), disc(46), n, n, 2.0f);
    // Boundaries are pixel sets, so the distance is the radius difference to within a pixel.
    EXPECT_NEAR(a.max_distance, 6.0, 1.0);
    EXPECT_NEAR(a.mean_distance, 6.0, 1.0);
    EXPECT_NEAR(a.iou, (40.0 * 40.0) / (46.0 * 46.0), 0.02);
    EXPECT_NEAR(double(a.differing_pixels), 3.14159 * (46.0 * 46 - 40.0 * 40), 60.0);
    // The band holds both outlines; the interior is inside both, away from the band.
    EXPECT_TRUE(a.band.v[size_t(64) * n + 64 - 40]);
    EXPECT_TRUE(a.band.v[size_t(64) * n + 64 - 46]);
    EXPECT_TRUE(a.interior.v[size_t(64) * n + 64]);
    EXPECT_FALSE(a.interior.v[size_t(64) * n + 64 - 41]);
    // Only one outline: the distance is the image diagonal.
    const SilhouetteAnalysis gone = analyse_silhouettes(disc(40), disc(0), n, n, 2.0f);
    EXPECT_NEAR(gone.max_distance, std::hypot(n, n), 1e-9);
    EXPECT_EQ(gone.iou, 0.0);
}
