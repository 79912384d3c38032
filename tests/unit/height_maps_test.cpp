// tests/unit/height_maps_test.cpp: height map <-> normal map conversion (renderer/film/
// height_maps): the transforms, the seed article's formula, units against analytic normals,
// round trips, and the shipped ambientCG brick maps.
#include "renderer/film/height_maps.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>

#include "renderer/film/film.h"
#include "renderer/film/image_diff.h"
#include "renderer/math/fft.h"
#include "renderer/shading/height_pattern.h"

namespace relief {
namespace {

constexpr double kPi = std::numbers::pi;

double angle_deg(const float* a, const vec3& b) {
    const double d = (double(a[0]) * b.x + double(a[1]) * b.y + double(a[2]) * b.z) /
                     std::sqrt(double(a[0]) * a[0] + double(a[1]) * a[1] + double(a[2]) * a[2]) /
                     glm::length(b);
    return std::acos(std::clamp(d, -1.0, 1.0)) * 180.0 / kPi;
}

// ---- transforms ---------------------------------------------------------------------------

TEST(Fft, MatchesTheDefinitionForEveryKindOfLength) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (size_t n : {1u, 2u, 3u, 5u, 8u, 12u, 17u, 64u, 100u}) {
        std::vector<complexd> x(n);
        for (auto& v : x) v = complexd(u(rng), u(rng));
        std::vector<complexd> y = x;
        const Fft fft(n);
        fft.forward(y.data());
        double err = 0.0;
        for (size_t k = 0; k < n; ++k) {
            complexd ref(0.0);
            for (size_t t = 0; t < n; ++t)
                ref += x[t] * std::polar(1.0, -2.0 * kPi * double(k * t % n) / double(n));
            err = std::max(err, std::abs(ref - y[k]));
        }
        EXPECT_LT(err, 1e-10) << "n = " << n;
        fft.inverse(y.data());
        for (size_t t = 0; t < n; ++t) EXPECT_LT(std::abs(y[t] - x[t]), 1e-12) << n;
    }
}

TEST(Dct, MatchesTheDefinitionAndInverts) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (size_t n : {1u, 2u, 3u, 7u, 16u, 30u}) {
        std::vector<double> x(2 * n);  // stride 2: the odd elements must stay untouched
        for (auto& v : x) v = u(rng);
        std::vector<double> y = x;
        const Dct dct(n);
        dct.forward(y.data(), 2);
        for (size_t k = 0; k < n; ++k) {
            double ref = 0.0;
            for (size_t t = 0; t < n; ++t)
                ref += x[2 * t] * std::cos(kPi * double(k) * (2.0 * t + 1.0) / (2.0 * n));
            EXPECT_NEAR(y[2 * k], ref, 1e-10) << n << " k " << k;
            EXPECT_EQ(y[2 * k + 1], x[2 * k + 1]);
        }
        dct.inverse(y.data(), 2);
        for (size_t t = 0; t < n; ++t) EXPECT_NEAR(y[2 * t], x[2 * t], 1e-12) << n;
    }
}

// ---- procedural height images ---------------------------------------------------------------

/// A height image sampled at texel centres uv = ((i + 0.5) / W, (j + 0.5) / H), with the exact
/// uv gradient at each texel.
struct Sampled {
    int w, h;
    std::vector<float> heights;
    std::vector<HeightSample> exact;
};

template <typename F>
Sampled sample(int w, int h, const F& field) {
    Sampled s{w, h, {}, {}};
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i) {
            const HeightSample v = field(vec2((i + 0.5f) / w, (j + 0.5f) / h));
            s.heights.push_back(v.h);
            s.exact.push_back(v);
        }
    return s;
}

/// Periodic waves with integer frequencies: seamless under repeat.
HeightSample sine_field(vec2 uv) {
    const double a = 2.0 * kPi * (3.0 * uv.x), b = 2.0 * kPi * (2.0 * uv.y + uv.x);
    HeightSample s;
    s.h = float(0.5 + 0.25 * std::sin(a) + 0.2 * std::cos(b));
    s.dh_du = float(0.25 * std::cos(a) * 6.0 * kPi - 0.2 * std::sin(b) * 2.0 * kPi);
    s.dh_dv = float(-0.2 * std::sin(b) * 4.0 * kPi);
    return s;
}

/// Gaussian bumps at fixed places, periodic (nearest image of each centre).
HeightSample bump_field(vec2 uv) {
    const vec2 centres[] = {{0.2f, 0.3f}, {0.7f, 0.25f}, {0.45f, 0.75f}, {0.9f, 0.8f}};
    const double sigma = 0.08;
    HeightSample s;
    for (const vec2& c : centres) {
        double dx = uv.x - c.x, dy = uv.y - c.y;
        dx -= std::round(dx), dy -= std::round(dy);
        const double g = std::exp(-(dx * dx + dy * dy) / (2.0 * sigma * sigma));
        s.h += float(0.9 * g);
        s.dh_du += float(-0.9 * g * dx / (sigma * sigma));
        s.dh_dv += float(-0.9 * g * dy / (sigma * sigma));
    }
    return s;
}

HeightSample brick_field(vec2 uv) { return BrickPattern{}.eval(uv); }

// ---- the seed article ----------------------------------------------------------------------

// The seed article's heightToNormal, re-implemented from its text: dx = (left - right) * S,
// dy = (down - up) * S, dz = 1, normalised, rgb = 0.5 n + 0.5, "up" = row y - 1. Borders use
// the same wrap as the code under test (the article leaves getHeight's border open). Returns
// the normal (before the rgb encoding) per texel, computed in double as JavaScript does.
std::vector<double> seed_height_to_normal(const std::vector<float>& hgt, int w, int h,
                                          double strength, bool repeat) {
    auto get = [&](int x, int y) -> double {
        if (repeat)
            x = (x % w + w) % w, y = (y % h + h) % h;
        else
            x = std::clamp(x, 0, w - 1), y = std::clamp(y, 0, h - 1);
        return hgt[size_t(y) * w + x];
    };
    std::vector<double> n;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double left = get(x - 1, y), right = get(x + 1, y);
            const double up = get(x, y - 1), down = get(x, y + 1);
            const double dx = (left - right) * strength;
            const double dy = (down - up) * strength;
            const double dz = 1.0;
            const double len = std::sqrt(dx * dx + dy * dy + dz * dz);
            for (double c : {dx / len, dy / len, dz / len}) n.push_back(c);
        }
    return n;
}

// The seed's strength S is Relief's --strength S with the central filter, exactly: its
// x = (left - right) S is -D/pitch * (h[i+1] - h[i-1]) / 2, so S = D / (2 pitch). Its sign
// convention is glTF/OpenGL's (y up the image): n.y = -dz/dY with Y = up = row y - 1, so green
// is above 0.5 where the height rises towards the image's bottom (the normal leans towards the
// top), below 0.5 where it rises towards the top; DirectX is the reverse.
TEST(HeightToNormal, CentralWithStrengthIsTheSeedFormulaExactly) {
    const Sampled s = sample(61, 47, [](vec2 uv) {
        HeightSample v = bump_field(uv);
        v.h = std::fmod(v.h + 0.37f * std::sin(40.0f * uv.x * uv.y), 1.0f);  // rough detail
        return v;
    });
    for (bool repeat : {true, false})
        for (double strength : {0.5, 3.7, 12.0}) {
            HeightToNormalParams p;
            p.scale = HeightScale::from_strength(strength);
            p.wrap = repeat ? HeightWrap::Repeat : HeightWrap::Clamp;
            const std::vector<float> n = height_to_normal(s.heights.data(), s.w, s.h, p);
            const std::vector<double> ref =
                seed_height_to_normal(s.heights, s.w, s.h, strength, repeat);
            ASSERT_EQ(n.size(), ref.size());
            // The normals are bit-identical (the same double operations, rounded to float);
            // the rgb encodings agree to float rounding, and every 8-bit value is the same.
            size_t differ = 0, differ8 = 0;
            double max_rgb = 0.0;
            for (size_t t = 0; t < n.size(); ++t) {
                differ += n[t] != float(ref[t]);
                const float rgb = 0.5f * n[t] + 0.5f;
                const double rgb_ref = ref[t] * 0.5 + 0.5;
                max_rgb = std::max(max_rgb, std::abs(double(rgb) - rgb_ref));
                differ8 += std::lround(rgb * 255.0f) != std::lround(rgb_ref * 255.0);
            }
            EXPECT_EQ(differ, 0u) << "strength " << strength << (repeat ? " repeat" : " clamp");
            EXPECT_LT(max_rgb, 1e-7) << strength;
            EXPECT_EQ(differ8, 0u) << strength;
        }
    // The sign: a height rising towards the image top (decreasing row) gives green < 0.5
    // (gl), > 0.5 (dx); one rising to the right gives red < 0.5 (the normal leans left).
    std::vector<float> ramp_up(16), ramp_right(16);
    for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 4; ++i)
            ramp_up[j * 4 + i] = 1.0f - 0.2f * j, ramp_right[j * 4 + i] = 0.2f * i;
    HeightToNormalParams p;
    p.scale = HeightScale::from_strength(1.0);
    p.wrap = HeightWrap::Clamp;
    EXPECT_LT(height_to_normal(ramp_up.data(), 4, 4, p)[5 * 3 + 1], 0.0f);
    EXPECT_LT(height_to_normal(ramp_right.data(), 4, 4, p)[5 * 3 + 0], 0.0f);
    p.y = NormalY::Dx;
    EXPECT_GT(height_to_normal(ramp_up.data(), 4, 4, p)[5 * 3 + 1], 0.0f);
    // And it agrees with tangent_normal_from_gradient: dh/dv < 0 (rising up the image).
    EXPECT_LT(tangent_normal_from_gradient(0.0f, -1.0f, 1.0f, vec2(1.0f)).y, 0.0f);
}

// ---- units ---------------------------------------------------------------------------------

// Each filter's normal against tangent_normal_from_gradient() of the exact gradient, in world
// units (depth 0.05 over 0.6 x 0.4). Smooth texels: every height of the 3x3
// stencil is within 0.001 D of the exact first-order Taylor expansion about the centre (this
// drops kinks, jumps and strong curvature, e.g. BrickPattern's seam at u = 1 in its shifted
// rows, where the half bricks on both sides get different heights).
TEST(HeightToNormal, FiltersMatchTheAnalyticNormalInWorldUnits) {
    const float depth = 0.05f;
    const vec2 extent(0.6f, 0.4f);
    struct Case {
        const char* name;
        Sampled s;
        double bound_deg;  ///< max angle on smooth texels
    };
    BrickPattern wide_bevels;
    wide_bevels.columns = 2, wide_bevels.rows = 4, wide_bevels.bevel = 0.4f;
    std::vector<Case> cases;
    // Measured maxima: sine 0.027, bumps 0.059, bricks 1.74 degrees. The bricks' bevels are
    // curved enough that the 0.001 D Taylor tolerance admits slope errors of up to
    // 0.001 D/pitch = 0.064 (3.7 degrees) there; twice the depth is off by > 5 degrees.
    cases.push_back({"sine", sample(256, 192, sine_field), 0.1});
    cases.push_back({"bumps", sample(256, 192, bump_field), 0.1});
    cases.push_back(
        {"bricks", sample(512, 512, [&](vec2 uv) { return wide_bevels.eval(uv); }), 2.5});
    for (const Case& c : cases) {
        const int w = c.s.w, h = c.s.h;
        std::vector<vec3> exact(size_t(w) * h);
        for (size_t t = 0; t < exact.size(); ++t)
            exact[t] =
                tangent_normal_from_gradient(c.s.exact[t].dh_du, c.s.exact[t].dh_dv, depth, extent);
        std::vector<char> smooth(exact.size(), 1);
        for (int j = 0; j < h; ++j)
            for (int i = 0; i < w; ++i)
                for (int dj = -1; dj <= 1; ++dj)
                    for (int di = -1; di <= 1; ++di) {
                        const HeightSample& a = c.s.exact[size_t(j) * w + i];
                        const float b =
                            c.s.heights[size_t((j + dj + h) % h) * w + (i + di + w) % w];
                        const double taylor = a.h + a.dh_du * di / w + a.dh_dv * dj / h;
                        if (std::abs(b - taylor) > 1e-3) smooth[size_t(j) * w + i] = 0;
                    }
        for (SlopeFilter f : {SlopeFilter::Central, SlopeFilter::Sobel, SlopeFilter::Scharr}) {
            HeightToNormalParams p;
            p.filter = f;
            p.scale = HeightScale::from_units(depth, extent.x, extent.y, w, h);
            const std::vector<float> n = height_to_normal(c.s.heights.data(), w, h, p);
            double max_smooth = 0.0, sum_all = 0.0;
            size_t count = 0;
            for (size_t t = 0; t < exact.size(); ++t) {
                const double a = angle_deg(&n[t * 3], exact[t]);
                sum_all += a;
                if (smooth[t]) max_smooth = std::max(max_smooth, a), ++count;
            }
            std::printf(
                "[units] %-6s filter %d: smooth texels %5.1f%%, max angle %.4f deg; "
                "mean over all texels %.4f deg\n",
                c.name, int(f), 100.0 * count / exact.size(), max_smooth, sum_all / exact.size());
            EXPECT_GT(count, exact.size() / 3) << c.name;
            EXPECT_LT(max_smooth, c.bound_deg) << c.name << " filter " << int(f);
        }
        // The wrong units are caught: twice the depth is far off on the same texels.
        HeightToNormalParams p;
        p.scale = HeightScale::from_units(2.0f * depth, extent.x, extent.y, w, h);
        const std::vector<float> n = height_to_normal(c.s.heights.data(), w, h, p);
        double max_wrong = 0.0;
        for (size_t t = 0; t < exact.size(); ++t)
            if (smooth[t]) max_wrong = std::max(max_wrong, angle_deg(&n[t * 3], exact[t]));
        EXPECT_GT(max_wrong, 5.0) << c.name;
    }
}

// ---- round trips ---------------------------------------------------------------------------

double rms_up_to_constant(const std::vector<float>& a, const std::vector<float>& b) {
    double mean = 0.0;
    for (size_t t = 0; t < a.size(); ++t) mean += double(a[t]) - b[t];
    mean /= double(a.size());
    double sum = 0.0;
    for (size_t t = 0; t < a.size(); ++t) {
        const double d = double(a[t]) - b[t] - mean;
        sum += d * d;
    }
    return std::sqrt(sum / double(a.size()));
}

// height -> normal (central) -> height in the same units reproduces the height up to a
// constant. The residual error is the central difference's low-pass (its spectrum is
// cos^2(w/2) of the true one) and, for bricks, the mortar's sharp edges.
TEST(NormalToHeight, RoundTripReproducesTheHeight) {
    struct Case {
        const char* name;
        Sampled s;
        double bound_repeat, bound_clamp;  ///< RMS in units of D
    };
    std::vector<Case> cases;
    cases.push_back({"sine", sample(256, 192, sine_field), 1e-3, 2e-3});
    cases.push_back({"bumps", sample(256, 192, bump_field), 1e-3, 2e-3});
    cases.push_back({"bricks", sample(256, 256, brick_field), 0.025, 0.025});
    const float depth = 0.03f;
    const vec2 extent(1.0f, 0.75f);
    for (const Case& c : cases)
        for (HeightWrap wrap : {HeightWrap::Repeat, HeightWrap::Clamp})
            for (SlopeFilter f : {SlopeFilter::Central, SlopeFilter::Sobel}) {
                HeightToNormalParams hp;
                hp.wrap = wrap;
                hp.filter = f;
                hp.scale = HeightScale::from_units(depth, extent.x, extent.y, c.s.w, c.s.h);
                const std::vector<float> n = height_to_normal(c.s.heights.data(), c.s.w, c.s.h, hp);
                NormalToHeightParams np;
                np.wrap = wrap;
                np.scale = hp.scale;
                const HeightField back = normal_to_height(n.data(), c.s.w, c.s.h, np);
                const double rms = rms_up_to_constant(back.heights, c.s.heights);
                const bool repeat = wrap == HeightWrap::Repeat;
                std::printf(
                    "[round trip] %-6s %-6s %-7s RMS %.2e D, range %.4f D (true "
                    "%.4f), residual %.2e\n",
                    c.name, repeat ? "repeat" : "clamp",
                    f == SlopeFilter::Central ? "central" : "sobel", rms, back.range,
                    *std::max_element(c.s.heights.begin(), c.s.heights.end()) -
                        *std::min_element(c.s.heights.begin(), c.s.heights.end()),
                    back.residual_rms);
                if (f == SlopeFilter::Central) {
                    EXPECT_LT(rms, repeat ? c.bound_repeat : c.bound_clamp) << c.name;
                }
                EXPECT_EQ(*std::min_element(back.heights.begin(), back.heights.end()), 0.0f);
            }
}

// The strength and the y convention convert back consistently, and a flat map is flat.
TEST(NormalToHeight, StrengthAndDxAreInverted) {
    const Sampled s = sample(128, 96, bump_field);
    HeightToNormalParams hp;
    hp.scale = HeightScale::from_strength(4.0);
    hp.y = NormalY::Dx;
    const std::vector<float> n = height_to_normal(s.heights.data(), s.w, s.h, hp);
    NormalToHeightParams np;
    np.scale = hp.scale;
    np.y = NormalY::Dx;
    EXPECT_LT(rms_up_to_constant(normal_to_height(n.data(), s.w, s.h, np).heights, s.heights),
              2e-3);
    np.y = NormalY::Gl;  // the wrong convention does not reproduce it
    EXPECT_GT(rms_up_to_constant(normal_to_height(n.data(), s.w, s.h, np).heights, s.heights),
              0.05);
    std::vector<float> flat(size_t(s.w) * s.h * 3, 0.0f);
    for (size_t t = 0; t < flat.size(); t += 3) flat[t + 2] = 1.0f;
    for (HeightWrap wrap : {HeightWrap::Repeat, HeightWrap::Clamp}) {
        np.wrap = wrap;
        const HeightField f = normal_to_height(flat.data(), s.w, s.h, np);
        EXPECT_LT(f.range, 1e-9);
    }
}

// ---- the shipped ambientCG bricks ------------------------------------------------------------

// Relief's normal from Bricks061's displacement map against its shipped NormalGL map. The
// shipped map's strength is not published, so it is fitted (least squares on the slopes);
// the dx interpretation at the same strength must be much worse.
TEST(HeightToNormal, AmbientCgBricksMatchTheShippedGlMap) {
    const std::filesystem::path dir =
        std::filesystem::path(RELIEF_SHARED_DIR) / "data/textures/ambientCG_Bricks061_1K-JPG";
    const auto height_path = dir / "Bricks061_1K-JPG_Displacement.jpg";
    const auto normal_path = dir / "Bricks061_1K-JPG_NormalGL.jpg";
    if (!std::filesystem::exists(height_path) || !std::filesystem::exists(normal_path))
        GTEST_SKIP() << "no " << dir;
    const ImageData hi = read_image(height_path.string());
    const ImageData ni = read_image(normal_path.string());
    ASSERT_EQ(hi.channels.size(), 1u);
    ASSERT_EQ(ni.width, hi.width);
    const int w = hi.width, h = hi.height;
    std::vector<vec3> shipped(size_t(w) * h);
    for (size_t t = 0; t < shipped.size(); ++t)
        shipped[t] =
            glm::normalize(vec3(2.0f * ni.pixels[t * 3] - 1.0f, 2.0f * ni.pixels[t * 3 + 1] - 1.0f,
                                2.0f * ni.pixels[t * 3 + 2] - 1.0f));
    for (SlopeFilter f : {SlopeFilter::Central, SlopeFilter::Sobel, SlopeFilter::Scharr}) {
        // Slopes per texel at strength 1/2 (per_texel 1): n = normalize(-s_i, s_j, 1).
        HeightToNormalParams p;
        p.filter = f;
        p.scale = HeightScale::from_strength(0.5);
        const std::vector<float> unit = height_to_normal(hi.pixels.data(), w, h, p);
        double num = 0.0, den = 0.0;
        for (size_t t = 0; t < shipped.size(); ++t) {
            const double sx = unit[t * 3] / unit[t * 3 + 2], sy = unit[t * 3 + 1] / unit[t * 3 + 2];
            const double tx = shipped[t].x / shipped[t].z, ty = shipped[t].y / shipped[t].z;
            num += sx * tx + sy * ty, den += sx * sx + sy * sy;
        }
        const double strength = 0.5 * num / den;
        double mean[2] = {0.0, 0.0};
        for (NormalY y : {NormalY::Gl, NormalY::Dx}) {
            p.scale = HeightScale::from_strength(strength);
            p.y = y;
            const std::vector<float> n = height_to_normal(hi.pixels.data(), w, h, p);
            double sum = 0.0;
            for (size_t t = 0; t < shipped.size(); ++t) sum += angle_deg(&n[t * 3], shipped[t]);
            mean[int(y)] = sum / double(shipped.size());
        }
        std::printf(
            "[ambientCG Bricks061] filter %d: fitted strength %.3f; mean angle to "
            "NormalGL: gl %.2f deg, dx %.2f deg\n",
            int(f), strength, mean[0], mean[1]);
        EXPECT_GT(strength, 0.0);
        if (f == SlopeFilter::Central) {
            // The inverse on real data: the shipped NormalGL map integrated at the fitted
            // strength against the shipped displacement map, up to a constant.
            NormalToHeightParams np;
            np.scale = HeightScale::from_strength(strength);
            std::vector<float> n(shipped.size() * 3);
            for (size_t t = 0; t < shipped.size(); ++t)
                for (int c = 0; c < 3; ++c) n[t * 3 + c] = shipped[t][c];
            const HeightField back = normal_to_height(n.data(), w, h, np);
            const double rms = rms_up_to_constant(back.heights, hi.pixels);
            std::printf(
                "[ambientCG Bricks061] NormalGL integrated at strength %.3f: range "
                "%.3f, RMS to the displacement map %.4f (height units)\n",
                strength, back.range, rms);
            EXPECT_LT(rms, 0.05);
        }
        EXPECT_LT(mean[0], 5.0) << "filter " << int(f);
        EXPECT_GT(mean[1], 4.0 * mean[0]) << "filter " << int(f);
    }
}

}  // namespace
}  // namespace relief

TEST(DimplePattern, BandSearchFindsTheNearestCentreOfAFullScan) {
    // eval() searches a band of the Fibonacci lattice; a full scan over every centre must
    // give bit-identical heights and gradients, at random directions, at the poles and on the
    // centres themselves, for several lattice sizes.
    std::mt19937 rng(17);
    std::normal_distribution<float> g(0.0f, 1.0f);
    for (int count : {1, 2, 7, 320, 2000}) {
        const relief::DimplePattern pattern(count, 0.2f);
        std::vector<relief::vec3> dirs{{0, 1, 0}, {0, -1, 0}, {1, 0, 0}};
        for (const relief::vec3& c : pattern.centres()) dirs.push_back(c);
        for (int i = 0; i < 3000; ++i) {
            const relief::vec3 v(g(rng), g(rng), g(rng));
            if (glm::length(v) > 1e-3f) dirs.push_back(glm::normalize(v));
        }
        for (const relief::vec3& d : dirs) {
            float best = -2.0f;
            const relief::vec3* nearest = nullptr;
            for (const relief::vec3& c : pattern.centres())
                if (glm::dot(c, d) > best) best = glm::dot(c, d), nearest = &c;
            relief::vec3 grad;
            const float h = pattern.eval(d, grad);
            // The full scan's answer, with eval()'s formula.
            const float angle = std::acos(std::clamp(best, -1.0f, 1.0f));
            float want = 1.0f;
            relief::vec3 want_grad(0.0f);
            if (angle < 0.2f) {
                const float t = angle / 0.2f;
                want = t * t;
                if (std::sin(angle) > 1e-6f)
                    want_grad = (d * best - *nearest) / std::sin(angle) * (2.0f * t / 0.2f);
            }
            ASSERT_EQ(h, want) << count << " at " << d.x << "," << d.y << "," << d.z;
            ASSERT_EQ(grad, want_grad) << count;
        }
    }
}
