// tests/unit/sampler_test.cpp: the low-discrepancy sampler's stratification and determinism,
// and the start of a packet's camera samples, and its later 2D values, at once against one at
// a time.
#include "renderer/math/sampler.h"

#include <gtest/gtest.h>

#include <cstring>
#include <glm/gtc/matrix_transform.hpp>
#include <set>

#include "renderer/integrators/camera_ray.h"

namespace relief {
namespace {

/// Sobol' dimension 2 in normal bit order, the textbook form: the oracle of the reversed one.
uint32_t sobol_dim2(uint32_t index) {
    uint32_t v = 1U << 31, r = 0;
    for (; index; index >>= 1, v ^= v >> 1) r ^= v & (0U - (index & 1U));
    return r;
}

// For spp = 2^k every dimension pair of a pixel must be a (0, k, 2)-net: each elementary
// interval of area 2^-k (2^a x 2^(k-a) cells, a = 0..k) holds exactly one sample. This is what
// the index mask in PixelSampler promises; plain random numbers fail it.
TEST(Sampler, EveryDimensionPairIsA0k2Net) {
    for (uint32_t k : {2u, 4u, 6u}) {
        const uint32_t n = 1u << k;
        for (uint32_t pixel = 0; pixel < 8; ++pixel) {
            std::vector<std::vector<vec2>> pairs(4);
            for (uint32_t i = 0; i < n; ++i) {
                PixelSampler s(SamplerKind::Sobol, 3, pixel, 2 * pixel, i, n);
                for (auto& p : pairs) p.push_back(s.get_2d());
            }
            for (size_t d = 0; d < pairs.size(); ++d)
                for (uint32_t a = 0; a <= k; ++a) {
                    const uint32_t nx = 1u << a, ny = 1u << (k - a);
                    std::set<uint32_t> cells;
                    for (const vec2& p : pairs[d]) {
                        ASSERT_GE(p.x, 0.0f);
                        ASSERT_LT(p.x, 1.0f);
                        cells.insert(uint32_t(p.x * nx) * ny + uint32_t(p.y * ny));
                    }
                    EXPECT_EQ(cells.size(), n)
                        << "k " << k << " pair " << d << " cells " << nx << "x" << ny;
                }
        }
    }
}

// Different dimension pairs of a pixel must be independent of one another (the padding): a
// path's light sample at one bounce must not know where its BSDF sample went at another. The
// per-pixel estimate of the integral of f(a, b) = 12 (a - 1/2) (b - 1/2) over two coordinates
// from different pairs is 0 on average, with a standard deviation of 1/sqrt(N) for N
// independent samples (Var f = 1); each coordinate's own stratification does not lower it (f
// has no additive part). The RMS over 256 pixels, times sqrt(N), is measured to about 5 %:
// - 1.0 for a 2D coordinate against a 1D one (hashed, independent);
// - 1.2-1.35 for two 2D coordinates: the index shuffle is a nested scramble (Burley 2020),
//   which keeps a pixel's first 2^j samples a (0, j, 2)-net for every j but flips the
//   shuffled indices of samples 2m and 2m + 1 together, so those two agree or disagree
//   together across pairs;
// - 12 at 256 spp and 25 at 1024 spp with a shuffle whose lowest bit is the index's own bit 0
//   up to a flip, as this sampler once had: every pair's x then fell in the same half for the
//   same samples, and per-pixel error stopped falling with N (renders at 1024 spp came out
//   noisier than with the independent sampler).
// The bound is 2.
TEST(Sampler, DimensionPairsAreIndependentOfEachOther) {
    constexpr int kPairs = 4;
    // Coordinates: pair p's x is 2p, its y 2p + 1; one 1D value after the pairs.
    constexpr int kCombos = 8;
    const int combos[kCombos][2] = {{0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 6}, {3, 7}, {0, 8}, {5, 8}};
    constexpr uint32_t kPixels = 256;
    for (uint32_t n : {16u, 256u, 1024u, 24u}) {
        double sum_sq[kCombos] = {};
        for (uint32_t pixel = 0; pixel < kPixels; ++pixel) {
            double estimate[kCombos] = {};
            for (uint32_t i = 0; i < n; ++i) {
                PixelSampler s(SamplerKind::Sobol, 11, pixel % 16, pixel / 16, i, n);
                float u[2 * kPairs + 1];
                for (int p = 0; p < kPairs; ++p) {
                    const vec2 v = s.get_2d();
                    u[2 * p] = v.x;
                    u[2 * p + 1] = v.y;
                }
                u[2 * kPairs] = s.get_1d();
                for (int c = 0; c < kCombos; ++c)
                    estimate[c] += 12.0 * (u[combos[c][0]] - 0.5) * (u[combos[c][1]] - 0.5);
            }
            for (int c = 0; c < kCombos; ++c) {
                const double mean = estimate[c] / double(n);
                sum_sq[c] += mean * mean;
            }
        }
        for (int c = 0; c < kCombos; ++c)
            EXPECT_LT(std::sqrt(sum_sq[c] / kPixels), 2.0 / std::sqrt(double(n)))
                << n << " spp, coordinates " << combos[c][0] << " and " << combos[c][1];
    }
}

// The reversed-order Sobol' dimension 2 the sampler scrambles is the bit reversal of the
// normal one, whose values in index order are 0, 1/2, 3/4, 1/4, 5/8, 1/8, 3/8, 7/8 (Sobol' 1967).
TEST(Sampler, ReversedSobolDimensionTwoMatchesTheNormalOne) {
    EXPECT_EQ(sobol_dim2(1), 0x80000000U);
    EXPECT_EQ(sobol_dim2(2), 0xC0000000U);
    EXPECT_EQ(sobol_dim2(3), 0x40000000U);
    EXPECT_EQ(sobol_dim2(4), 0xA0000000U);
    EXPECT_EQ(sobol_dim2(5), 0x20000000U);
    EXPECT_EQ(sobol_dim2(6), 0x60000000U);
    EXPECT_EQ(sobol_dim2(7), 0xE0000000U);
    for (uint32_t i = 0; i < 70000; i += 7)
        ASSERT_EQ(sobol_dim2_reversed(i), reverse_bits(sobol_dim2(i))) << i;
    // Bounded by a mask (the sampler's, 2^k - 1 for 2^k samples), the loop over the mask's bits
    // gives the same values as the one over all 32 bits, up to the mask's top bit.
    for (uint32_t k = 0; k <= 16; ++k) {
        const uint32_t mask = (1U << k) - 1U;
        for (uint32_t i = 0; i <= mask; i += 1U + (mask >> 10))
            ASSERT_EQ(sobol_dim2_reversed(i, mask), sobol_dim2_reversed(i)) << i << " " << k;
    }
    EXPECT_EQ(sobol_dim2_reversed(0xFFFFFFFFU, 0xFFFFFFFFU), sobol_dim2_reversed(0xFFFFFFFFU));
}

// The independent sampler is only uniform: at 64 samples some 8 x 8 cell is hit twice.
TEST(Sampler, IndependentSamplerIsNotStratified) {
    std::set<uint32_t> cells;
    for (uint32_t i = 0; i < 64; ++i) {
        PixelSampler s(SamplerKind::Independent, 3, 1, 2, i, 64);
        const vec2 p = s.get_2d();
        cells.insert(uint32_t(p.x * 8) * 8 + uint32_t(p.y * 8));
    }
    EXPECT_LT(cells.size(), 64u);
}

// Values are a pure function of (seed, pixel, index, dimension); different pixels differ.
TEST(Sampler, DeterministicAndDecorrelatedAcrossPixels) {
    PixelSampler a(SamplerKind::Sobol, 9, 5, 7, 3, 16), b(SamplerKind::Sobol, 9, 5, 7, 3, 16);
    PixelSampler c(SamplerKind::Sobol, 9, 6, 7, 3, 16);
    for (int d = 0; d < 10; ++d) {
        const vec2 pa = a.get_2d(), pb = b.get_2d(), pc = c.get_2d();
        EXPECT_EQ(pa, pb);
        EXPECT_NE(pa, pc);
        EXPECT_EQ(a.get_1d(), b.get_1d());
        c.get_1d();
    }
}

/// Bit patterns, so that the comparison also tells -0 from 0 and NaN from NaN.
template <class T>
bool same_bits(const T& a, const T& b) {
    return std::memcmp(&a, &b, sizeof(T)) == 0;
}

// A packet's 2D values at once (peek_2d_lanes, at the dimension the lanes stand at and a few
// dimensions ahead, as the path tracer draws a vertex's values) must be get_2d's, bit for bit,
// at every live lane, at every dimension a path reaches, for both samplers and any sample
// count; no sampler may move, nor may anything past `count` be touched.
TEST(Sampler, APacketsTwoDimensionalValuesAtOnceMatchOneAtATime) {
    constexpr int W = PixelSampler::kBatch;
    int compared = 0, skipped = 0;
    for (SamplerKind kind : {SamplerKind::Sobol, SamplerKind::Independent})
        for (uint32_t spp : {1u, 3u, 16u, 37u, 64u})
            for (uint32_t first = 0; first < spp; first += W) {
                const int count = int(std::min<uint32_t>(W, spp - first));
                const uint32_t key = PixelSampler::pixel_key(3, 17, 5);
                PixelSampler lanes[W + 1], alone[W + 1];
                vec2 u[W + 1];
                PixelSampler::start_batch(kind, key, first, count, spp, lanes, u);
                const PixelSampler untouched(SamplerKind::Independent, 99, 0, 1);
                for (int i = count; i <= W; ++i) lanes[i] = untouched;
                std::copy(lanes, lanes + W + 1, alone);
                // Live lanes: all, every other one from the second, only the last.
                for (int pattern = 0; pattern < 3; ++pattern) {
                    bool live[W] = {};
                    int first_live = -1;
                    for (int i = 0; i < count; ++i) {
                        live[i] = pattern == 0 || (pattern == 1 && i % 2 == 1) ||
                                  (pattern == 2 && i == count - 1);
                        if (live[i] && first_live < 0) first_live = i;
                    }
                    if (first_live < 0) continue;
                    // A path's dimensions: 1D values between the 2D ones move the dimension
                    // by one, so that pairs start at odd dimensions too.
                    for (int step = 0; step < 12; ++step) {
                        for (int i = 0; i < count; ++i)
                            if (live[i] && step % 3 == 1) {
                                EXPECT_TRUE(same_bits(alone[i].get_1d(), lanes[i].get_1d()));
                            }
                        float ux[W], uy[W];
                        // What the lanes will give `ahead` dimensions on (peek_2d_lanes, as a
                        // later vertex draws its values before its light samples skip or draw
                        // theirs), without moving them.
                        const uint32_t ahead = uint32_t(step % 4);
                        PixelSampler::peek_2d_lanes(lanes, count, first_live, ahead, ux, uy);
                        for (int i = 0; i < count; ++i)
                            if (live[i]) {
                                PixelSampler later = alone[i];
                                later.skip(ahead);
                                EXPECT_TRUE(same_bits(later.get_2d(), vec2(ux[i], uy[i])));
                            }
                        PixelSampler::peek_2d_lanes(lanes, count, first_live, 0, ux, uy);
                        for (int i = 0; i < count; ++i) lanes[i].skip(live[i] ? 2 : 0);
                        for (int i = 0; i < count; ++i) {
                            if (!live[i]) {
                                ++skipped;
                                continue;
                            }
                            SCOPED_TRACE(::testing::Message() << "spp " << spp << " sample "
                                                              << first + i << " step " << step);
                            EXPECT_TRUE(same_bits(alone[i].get_2d(), vec2(ux[i], uy[i])));
                            ++compared;
                        }
                    }
                    // Where they stand now: the next values agree at every lane, live or not.
                    for (int i = 0; i < count; ++i)
                        EXPECT_TRUE(same_bits(alone[i].get_2d(), lanes[i].get_2d()));
                    std::copy(lanes, lanes + W + 1, alone);
                }
                for (int i = count; i <= W; ++i) EXPECT_EQ(lanes[i].key(), untouched.key());
            }
    // Every live lane of every pattern was compared, and some lanes were not live.
    // (Per batch of c samples: c + c / 2 + 1 live lanes, none in the second pattern for c = 1;
    // spp 1, 3, 16, 37 and 64 are batches of 1; 3; 16; 16, 16, 5; and 4 x 16.)
    EXPECT_EQ(compared, 2 * 12 * (2 + 5 + 25 + (25 + 25 + 8) + 4 * 25));
    EXPECT_GT(skipped, 0);
}

// The packet path starts a pixel's camera samples with start_camera_samples (the sampler's,
// the filter's and the camera's work in fixed-width loops the compiler vectorizes); trace_path
// starts them one by one with start_camera_sample. The images are the same only if every
// sampler and ray is the same bit for bit: for both samplers, both filters, sample counts that
// are and are not powers of two, partial packets and a camera turned off its axes with a near
// plane. The sampler is also compared by what it draws next (its state after the first 2D).
TEST(CameraSamples, APacketAtOnceMatchesOneAtATime) {
    Camera camera;
    camera.camera_to_world = glm::translate(mat4(1.0f), vec3(0.3f, 1.7f, 4.0f)) *
                             glm::rotate(mat4(1.0f), 0.4f, glm::normalize(vec3(0.2f, 1.0f, 0.1f)));
    camera.yfov = 0.7f;
    camera.znear = 0.05f;
    const PinholeCamera pinhole(camera, 96, 64);
    int compared = 0, distinct_rays = 0;
    for (SamplerKind kind : {SamplerKind::Sobol, SamplerKind::Independent})
        for (auto [filter_kind, radius] :
             {std::pair{FilterKind::Box, 0.5f}, std::pair{FilterKind::Gaussian, 1.5f},
              std::pair{FilterKind::Gaussian, 3.0f}}) {
            const PixelFilter filter(filter_kind, radius);
            for (uint32_t spp : {1u, 3u, 16u, 37u, 64u})
                for (auto [x, y] : {std::pair{0, 0}, std::pair{95, 63}, std::pair{41, 17}}) {
                    const uint32_t key = PixelSampler::pixel_key(7, uint32_t(x), uint32_t(y));
                    for (uint32_t first = 0; first < spp; first += PixelSampler::kBatch) {
                        const int count =
                            int(std::min<uint32_t>(PixelSampler::kBatch, spp - first));
                        // One lane more than kBatch, all past `count` marked: nothing may write
                        // there.
                        constexpr int kSlots = PixelSampler::kBatch + 1;
                        PixelSampler batch_samplers[kSlots], first_draws[kSlots];
                        CameraRay batch_rays[kSlots];
                        vec2 u[kSlots];
                        const PixelSampler untouched(SamplerKind::Independent, 99, 0, 1);
                        for (int i = count; i < kSlots; ++i) {
                            batch_samplers[i] = first_draws[i] = untouched;
                            batch_rays[i].ray.tmin = -7.0f;
                            u[i] = vec2(-7.0f);
                        }
                        start_camera_samples(pinhole, filter, kind, key, x, y, first, count, spp,
                                             batch_samplers, batch_rays);
                        PixelSampler::start_batch(kind, key, first, count, spp, first_draws, u);
                        for (int i = count; i < kSlots; ++i) {
                            EXPECT_EQ(batch_samplers[i].key(), untouched.key());
                            EXPECT_EQ(first_draws[i].key(), untouched.key());
                            EXPECT_EQ(batch_rays[i].ray.tmin, -7.0f);
                            EXPECT_EQ(u[i], vec2(-7.0f));
                        }
                        for (int i = 0; i < count; ++i) {
                            PixelSampler one;
                            const CameraRay ray = start_camera_sample(
                                pinhole, filter, kind, key, x, y, first + uint32_t(i), spp, one);
                            const CameraRay& b = batch_rays[i];
                            SCOPED_TRACE(::testing::Message()
                                         << "spp " << spp << " sample " << first + i << " pixel ("
                                         << x << ", " << y << ") radius " << radius);
                            EXPECT_TRUE(same_bits(ray.ray.origin, b.ray.origin));
                            EXPECT_TRUE(same_bits(ray.ray.dir, b.ray.dir));
                            EXPECT_TRUE(same_bits(ray.ray.tmin, b.ray.tmin));
                            EXPECT_TRUE(same_bits(ray.ray.tmax, b.ray.tmax));
                            EXPECT_TRUE(same_bits(ray.dir_dx, b.dir_dx));
                            EXPECT_TRUE(same_bits(ray.dir_dy, b.dir_dy));
                            EXPECT_EQ(one.key(), batch_samplers[i].key());
                            // start_batch's first value is the one get_2d gives first.
                            PixelSampler fresh(kind, key, first + uint32_t(i), spp);
                            EXPECT_TRUE(same_bits(fresh.get_2d(), u[i]));
                            for (int d = 0; d < 3; ++d) {
                                EXPECT_TRUE(same_bits(one.get_2d(), batch_samplers[i].get_2d()));
                                EXPECT_TRUE(same_bits(one.get_1d(), batch_samplers[i].get_1d()));
                            }
                            ++compared;
                            if (i > 0 && !same_bits(b.ray.dir, batch_rays[i - 1].ray.dir))
                                ++distinct_rays;
                        }
                    }
                }
        }
    // Every sample was compared, and the lanes are different rays (not one ray copied).
    EXPECT_EQ(compared, 2 * 3 * 3 * (1 + 3 + 16 + 37 + 64));
    EXPECT_EQ(distinct_rays, compared - 2 * 3 * 3 * (1 + 1 + 1 + 3 + 4));
}

}  // namespace
}  // namespace relief
