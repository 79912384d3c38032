// tests/unit/sampling_test.cpp: the polynomial sin/cos and log, and the warps that use them.
#include "renderer/math/sampling.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <limits>

namespace relief {
namespace {

// sincos_small's bound (3.2e-7 for sin, 2.5e-8 for cos, plus float rounding) over its domain,
// against double-precision libm on a dense grid including both ends.
TEST(Sampling, SincosSmallIsAccurateOnItsQuarterTurn) {
    double worst_s = 0.0, worst_c = 0.0;
    for (int i = -100000; i <= 100000; ++i) {
        const float x = float(i) * (0.25f * kPi / 100000.0f);
        float s, c;
        sincos_small(x, s, c);
        worst_s = std::max(worst_s, std::abs(double(s) - std::sin(double(x))));
        worst_c = std::max(worst_c, std::abs(double(c) - std::cos(double(x))));
    }
    EXPECT_LT(worst_s, 4e-7);
    EXPECT_LT(worst_c, 2e-7);
}

// sincos_turns over several turns, negative ones and the quadrant boundaries, where a wrong
// quadrant swap would show as an error of order 1.
TEST(Sampling, SincosTurnsMatchesLibmEverywhere) {
    double worst = 0.0;
    for (int i = -300000; i <= 300000; ++i) {
        const float t = float(i) * (3.0f / 300000.0f);
        float s, c;
        sincos_turns(t, s, c);
        const double a = 2.0 * M_PI * double(t);
        worst =
            std::max({worst, std::abs(double(s) - std::sin(a)), std::abs(double(c) - std::cos(a))});
    }
    EXPECT_LT(worst, 1e-6);  // 4e-7 polynomial + the float reduction of t at |t| up to 3
}

// log_positive against double-precision libm on every 97th positive normal float (about 22
// million, all exponents, all mantissa regions), at the ends of the range and on both sides of
// the split points sqrt(1/2), 1 and 2: within 4 units in the last place of the float result
// (measured: 2.7 on this grid, 2.85 over every positive normal float), and at most 1 at powers
// of two, whose logarithm is the exponent times ln 2 alone. An exponent that disagreed with the
// mantissa it leaves (a logical instead of an arithmetic shift, say) would be off by multiples
// of ln 2, millions of units.
TEST(Sampling, LogPositiveIsWithinFourUlpEverywhere) {
    auto ulps = [](float got, double want) {
        const float w = float(want);
        const float ulp = std::nextafter(std::abs(w), 1e30f) - std::abs(w);
        return std::abs(double(got) - want) / double(ulp);
    };
    double worst = 0.0;
    float worst_x = 0.0f;
    auto check = [&](float x) {
        const double u = ulps(log_positive(x), std::log(double(x)));
        if (u > worst) worst = u, worst_x = x;
    };
    for (uint32_t bits = 0x00800000U; bits < 0x7f800000U; bits += 97)
        check(std::bit_cast<float>(bits));
    check(std::numeric_limits<float>::min());
    check(std::numeric_limits<float>::max());
    for (float split : {std::sqrt(0.5f), 2.0f}) {
        check(std::nextafter(split, 0.0f));
        check(split);
        check(std::nextafter(split, 4.0f));
    }
    check(std::nextafter(1.0f, 0.0f));
    check(std::nextafter(1.0f, 2.0f));
    EXPECT_LE(worst, 4.0) << "at x = " << worst_x;
    EXPECT_EQ(log_positive(1.0f), 0.0f);
    for (int e = -126; e <= 127; ++e) {
        if (e == 0) continue;
        EXPECT_LE(ulps(log_positive(std::ldexp(1.0f, e)), double(e) * std::log(2.0)), 1.0)
            << "at 2^" << e;
    }
}

// The concentric map still lands in the unit disk, area-preserving: each of 8 equal sectors
// and 4 equal-area rings of the disk gets its share of a fine grid of the square.
TEST(Sampling, ConcentricDiskIsUniformOverSectorsAndRings) {
    constexpr int n = 512;
    int sector[8] = {}, ring[4] = {};
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            const vec2 d = sample_concentric_disk(vec2((i + 0.5f) / n, (j + 0.5f) / n));
            const float r2 = glm::dot(d, d);
            ASSERT_LE(r2, 1.0f + 1e-6f);
            const float phi = std::atan2(d.y, d.x) + kPi;
            ++sector[std::min(7, int(phi / (2.0f * kPi) * 8.0f))];
            ++ring[std::min(3, int(r2 * 4.0f))];
        }
    for (int k = 0; k < 8; ++k) EXPECT_NEAR(sector[k], n * n / 8, n * n / 800) << "sector " << k;
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(ring[k], n * n / 4, n * n / 400) << "ring " << k;
}

}  // namespace
}  // namespace relief
