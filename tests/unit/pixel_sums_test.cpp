// tests/unit/pixel_sums_test.cpp: PixelSums, the exact per-pixel sums behind --spp-range: the
// fixed-point form of a float, sums that do not depend on how whole blocks of samples are
// grouped, and means within a float's rounding.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "renderer/film/film.h"

namespace {

using relief::int128;
using relief::PixelSums;
using relief::SampleRecord;

TEST(PixelSums, FixedPointHoldsEveryFloatItCanExactly) {
    const int128 one = int128(1) << 64;
    EXPECT_TRUE(PixelSums::to_fixed(1.0f) == one);
    EXPECT_TRUE(PixelSums::to_fixed(-1.0f) == -one);
    EXPECT_TRUE(PixelSums::to_fixed(0.0f) == 0);
    EXPECT_TRUE(PixelSums::to_fixed(-0.0f) == 0);
    EXPECT_TRUE(PixelSums::to_fixed(std::ldexp(1.0f, -64)) == 1);  // the smallest step
    EXPECT_TRUE(PixelSums::to_fixed(std::ldexp(1.0f, -65)) == 0);  // below it: toward zero
    EXPECT_TRUE(PixelSums::to_fixed(std::ldexp(3.0f, -65)) == 1);  // 1.5 steps: truncated
    EXPECT_TRUE(PixelSums::to_fixed(std::ldexp(-3.0f, -65)) == -1);
    EXPECT_TRUE(PixelSums::to_fixed(1e-30f) == 0);
    // Magnitudes beyond 2^40 clamp, so that 2^20 samples cannot overflow 127 bits.
    EXPECT_TRUE(PixelSums::to_fixed(std::ldexp(1.0f, 40)) == (int128(1) << 104));
    EXPECT_TRUE(PixelSums::to_fixed(1e30f) == (int128(1) << 104));
    EXPECT_TRUE(PixelSums::to_fixed(-1e30f) == -(int128(1) << 104));
    EXPECT_TRUE(PixelSums::to_fixed(std::nanf("")) == 0);
    EXPECT_TRUE(PixelSums::to_fixed(INFINITY) == 0);
    // Every float in [2^-40, 2^40] converts exactly: back through mean(), it is itself.
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> exponent(-40.0f, 40.0f);
    for (int i = 0; i < 10000; ++i) {
        const float v = (i % 2 ? -1.0f : 1.0f) * std::exp2(exponent(rng));
        ASSERT_EQ(PixelSums::mean(PixelSums::to_fixed(v), 1), v) << v;
    }
}

TEST(PixelSums, SumsDoNotDependOnHowTheSamplesAreGrouped) {
    // Values over 20 orders of magnitude, as radiance with fireflies has: in float, summing
    // them in two groups changes the result; in fixed point the bits are the same.
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> exponent(-30.0f, 30.0f), unit(-1.0f, 1.0f);
    std::vector<SampleRecord> samples(1000);
    for (SampleRecord& s : samples) {
        s.radiance = relief::Color(std::exp2(exponent(rng)), std::exp2(exponent(rng)), 0.25f);
        s.coverage = unit(rng) > -0.5f ? 1.0f : 0.0f;
        s.normal = relief::vec3(unit(rng), unit(rng), unit(rng));
        s.position = relief::vec3(1e4f * unit(rng), unit(rng), 1e-4f * unit(rng));
    }
    PixelSums whole;
    whole.add(samples.data(), int(samples.size()));
    float float_whole = 0.0f, float_a = 0.0f, float_b = 0.0f;
    for (size_t i = 0; i < samples.size(); ++i) {
        float_whole += samples[i].radiance.r;
        (i < 368 ? float_a : float_b) += samples[i].radiance.r;
    }
    EXPECT_NE(float_whole, float_a + float_b) << "the float sums happen to agree; pick values "
                                                 "that show the difference";
    // Splits on block boundaries (multiples of 16), as --spp-range's.
    for (int split : {16, 368, 496, 992}) {
        PixelSums a, b;
        a.add(samples.data(), split);
        b.add(samples.data() + split, int(samples.size()) - split);
        b.add(a);  // in the other order too
        EXPECT_EQ(b.samples, whole.samples);
        EXPECT_EQ(b.hits, whole.hits);
        for (int c = 0; c < PixelSums::kChannels; ++c)
            EXPECT_TRUE(b.sum[c] == whole.sum[c]) << "channel " << c << ", split " << split;
    }
    // The mean is within a float's rounding of the double sum.
    double exact = 0.0;
    for (const SampleRecord& s : samples) exact += double(s.radiance.g);
    float means[PixelSums::kChannels];
    whole.resolve(means);
    EXPECT_NEAR(means[1], exact / samples.size(), 1e-6 * exact / samples.size());
    EXPECT_EQ(means[2], 0.25f);
    // Attributes average over the hits only; no sample gives zeros, not NaNs.
    PixelSums empty;
    empty.resolve(means);
    for (float m : means) EXPECT_EQ(m, 0.0f);
}

}  // namespace
