// tests/stat/bsdf_stat_test.cpp: statistical tests of every BSDF plugin and of the GGX core.
//
// For a grid of roughness, metallic and outgoing polar angles (down to grazing, 85 degrees):
//  - chi-square goodness of fit of sample() against pdf() (renderer/math/chi2.h);
//  - energy: the Monte Carlo directional albedo agrees with a quadrature of eval() * cos, which
//    ties sample()'s weights to eval(), and is <= 1 within 3 standard errors wherever the model
//    must conserve energy (glTF's own layer coupling does not at grazing angles; see
//    GltfPbr.SpecFresnelMixGainsEnergyAtGrazing);
//  - reciprocity of eval();
//  - sample() returns eval() and pdf() of the direction it returns;
//  - white furnaces: Lambert reflects exactly 1; GGX metals reflect <= 1 and lose only the
//    known single-scattering energy.
// A test that cannot fail is a defect, so the chi-square routine is also shown to reject
// deliberately wrong samplers.
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "renderer/math/chi2.h"
#include "renderer/math/sampling.h"
#include "renderer/shading/microfacet.h"
#include "renderer/shading/microfacet_normal.h"
#include "tests/stat/bsdf_fixture.h"

namespace relief::stat {
namespace {

// The grid shared by the gltf_pbr tests.
constexpr float kRoughnesses[] = {0.05f, 0.2f, 0.5f, 1.0f};
constexpr float kMetallics[] = {0.0f, 0.5f, 1.0f};
constexpr float kThetasDegrees[] = {0.0f, 30.0f, 60.0f, 85.0f};
constexpr float kDiffuseThetasDegrees[] = {0.0f, 60.0f, 85.0f};
constexpr float kVndfAlphas[] = {0.01f, 0.3f, 1.0f};
constexpr float kVndfThetasDegrees[] = {0.0f, 60.0f, 85.0f};

// Significance. Every chi-square test of a correct sampler in this file must pass: with
// kFamilyAlpha = 0.01 the whole family of kChi2Tests (60) tests rejects a correct sampler by
// chance with probability 1% over seeds, so each single test is held to the Sidak-corrected
// level 1 - (1 - 0.01)^(1 / 60) = 1.7e-4. Seeds are fixed, so a run is reproducible.
constexpr int kChi2Tests =
    int(std::size(kRoughnesses) * std::size(kMetallics) * std::size(kThetasDegrees)) +
    int(std::size(kDiffuseThetasDegrees)) +
    int(std::size(kVndfAlphas) * std::size(kVndfThetasDegrees));
constexpr double kFamilyAlpha = 0.01;
const double kTestSignificance = sidak_significance(kFamilyAlpha, kChi2Tests);

// Base colour of the sampling tests: coloured, so that metallic blends are not grey.
const nlohmann::json kTestBaseColor = nlohmann::json::array({0.8, 0.6, 0.3, 1.0});

struct GltfCase {
    float roughness;
    float metallic;
    float theta_degrees;
};

// Every (metallic, theta) case of one roughness, each under a SCOPED_TRACE naming it. One test
// per roughness rather than per case: ctest runs each test in its own process, and start-up
// (the OpenImageIO stack) costs ~0.4 s, more than most cases.
template <typename Body>
void for_each_case(float roughness, bool every_theta, const Body& body) {
    for (const float metallic : kMetallics)
        for (const float theta : kThetasDegrees) {
            if (!every_theta && theta != kThetasDegrees[0]) continue;
            const GltfCase c{roughness, metallic, theta};
            char name[96];
            std::snprintf(name, sizeof(name), "roughness %.2f metallic %.2f theta_o %.0f deg",
                          roughness, metallic, theta);
            SCOPED_TRACE(name);
            std::printf("    [%s]\n", name);
            body(c);
        }
}

std::string roughness_name(const testing::TestParamInfo<float>& param_info) {
    return "rough" + std::to_string(int(std::lround(param_info.param * 100)));
}

BsdfUnderTest gltf_bsdf(float roughness, float metallic, const nlohmann::json& base_color) {
    return setup_bsdf(
        "gltf_pbr", {{"base_color", base_color}, {"roughness", roughness}, {"metallic", metallic}});
}

// sample() as a direction sampler for chi2_test.
std::function<DirectionSample(TestRng&)> sampler_of(const BsdfUnderTest& b, const vec3& wo) {
    return [&b, wo](TestRng& rng) {
        const float u_lobe = rng.next_float();
        const BsdfSample s = b.plugin->sample(b.instance, wo, u_lobe, rng.next_vec2());
        return DirectionSample{s.wi, s.pdf > 0.0f};
    };
}
std::function<double(const vec3&)> density_of(const BsdfUnderTest& b, const vec3& wo) {
    return [&b, wo](const vec3& wi) { return double(b.plugin->pdf(b.instance, wo, wi)); };
}

void expect_chi2_passes(const Chi2Result& r) {
    EXPECT_EQ(r.below_horizon, 0) << "valid samples below the horizon";
    EXPECT_EQ(r.in_empty_cell, 0) << "samples where the pdf integrates to 0";
    EXPECT_GT(r.p_value, kTestSignificance)
        << "chi2 = " << r.statistic << ", dof = " << r.dof << ", pdf mass " << r.density_mass
        << ", failed " << r.failed << ", largest terms " << r.worst_cells;
    std::printf("    chi2 %.1f dof %d p %.4f mass %.6f failed %ld pooled %d\n", r.statistic, r.dof,
                r.p_value, r.density_mass, r.failed, r.pooled_cells);
}

Chi2Config chi2_config(uint64_t seed) {
    Chi2Config c;
    c.seed = seed;
    return c;
}

uint64_t case_seed(const GltfCase& c) {
    return 1000003ULL * uint64_t(c.roughness * 100) + 1009ULL * uint64_t(c.metallic * 100) +
           uint64_t(c.theta_degrees) + 17ULL;
}

// ---------------------------------------------------------------------------------------------
// gltf_pbr over the grid; the test parameter is the roughness.

class GltfPbrStat : public testing::TestWithParam<float> {};

TEST_P(GltfPbrStat, SampleMatchesPdfChiSquare) {
    for_each_case(GetParam(), true, [](const GltfCase& c) {
        const BsdfUnderTest b = gltf_bsdf(c.roughness, c.metallic, kTestBaseColor);
        const vec3 wo = direction_at_theta(c.theta_degrees);
        expect_chi2_passes(
            chi2_test(sampler_of(b, wo), density_of(b, wo), chi2_config(case_seed(c))));
    });
}

TEST_P(GltfPbrStat, AlbedoMatchesQuadrature) {
    // The Monte Carlo albedo from sample()'s weights f cos / pdf must equal an independent
    // quadrature of eval() cos: this ties sample() to eval() (the chi-square test ties it to
    // pdf()). White base colour, so every channel is the same.
    for_each_case(GetParam(), true, [](const GltfCase& c) {
        const BsdfUnderTest b = gltf_bsdf(c.roughness, c.metallic, {1.0, 1.0, 1.0, 1.0});
        const vec3 wo = direction_at_theta(c.theta_degrees);
        const AlbedoEstimate e = estimate_albedo(b, wo, 200000, case_seed(c) + 5);
        const double quadrature = integrate_hemisphere([&](const vec3& wi) {
            return double(b.plugin->eval(b.instance, wo, wi).x) * double(wi.z);
        });
        std::printf("    white albedo %.5f +- %.5f, quadrature %.5f\n", e.mean.x,
                    e.standard_error.x, quadrature);
        EXPECT_NEAR(e.mean.x, quadrature, 4.0 * e.standard_error.x + 1e-4);
    });
}

TEST_P(GltfPbrStat, EnergyAtMostOne) {
    // What must conserve energy, whatever glTF's coupling of the layers does (see
    // GltfPbr.SpecFresnelMixGainsEnergyAtGrazing): with a black base colour the material is the
    // Schlick-weighted GGX layer alone (F <= 1, single scattering), for every metallic; with a
    // white base and metallic 1 it is a white conductor. Both are <= 1 at every wo.
    for_each_case(GetParam(), true, [](const GltfCase& c) {
        const vec3 wo = direction_at_theta(c.theta_degrees);
        const BsdfUnderTest layer = gltf_bsdf(c.roughness, c.metallic, {0.0, 0.0, 0.0, 1.0});
        const AlbedoEstimate e = estimate_albedo(layer, wo, 200000, case_seed(c) + 7);
        std::printf("    black-base albedo %.5f +- %.5f\n", e.mean.x, e.standard_error.x);
        for (int k = 0; k < 3; ++k) EXPECT_LE(e.mean[k], 1.0f + 3.0f * e.standard_error[k]);
        if (c.metallic != 1.0f) return;
        const BsdfUnderTest conductor = gltf_bsdf(c.roughness, 1.0f, {1.0, 1.0, 1.0, 1.0});
        const AlbedoEstimate m = estimate_albedo(conductor, wo, 200000, case_seed(c) + 9);
        std::printf("    white conductor albedo %.5f +- %.5f\n", m.mean.x, m.standard_error.x);
        for (int k = 0; k < 3; ++k) EXPECT_LE(m.mean[k], 1.0f + 3.0f * m.standard_error[k]);
    });
}

TEST_P(GltfPbrStat, Reciprocity) {
    // eval() does not depend on a fixed wo, so the theta cases are not repeated.
    for_each_case(GetParam(), false, [](const GltfCase& c) {
        const BsdfUnderTest b = gltf_bsdf(c.roughness, c.metallic, kTestBaseColor);
        TestRng rng(case_seed(c) + 11);
        for (int k = 0; k < 20000; ++k) {
            const vec3 wo = sample_cosine_hemisphere(rng.next_vec2());
            const vec3 wi = sample_cosine_hemisphere(rng.next_vec2());
            if (wo.z <= 0.0f || wi.z <= 0.0f) continue;
            const Color f_oi = b.plugin->eval(b.instance, wo, wi);
            const Color f_io = b.plugin->eval(b.instance, wi, wo);
            for (int ch = 0; ch < 3; ++ch) {
                ASSERT_NEAR(f_oi[ch], f_io[ch], 1e-5f * std::max(std::abs(f_oi[ch]), 1e-30f))
                    << "wo (" << wo.x << ", " << wo.y << ", " << wo.z << ") wi (" << wi.x << ", "
                    << wi.y << ", " << wi.z << ")";
            }
        }
    });
}

TEST_P(GltfPbrStat, SampleReturnsEvalAndPdf) {
    for_each_case(GetParam(), true, [](const GltfCase& c) {
        const BsdfUnderTest b = gltf_bsdf(c.roughness, c.metallic, kTestBaseColor);
        const vec3 wo = direction_at_theta(c.theta_degrees);
        TestRng rng(case_seed(c) + 23);
        int valid = 0;
        for (int k = 0; k < 20000; ++k) {
            const float u_lobe = rng.next_float();
            const BsdfSample s = b.plugin->sample(b.instance, wo, u_lobe, rng.next_vec2());
            if (s.pdf == 0.0f) continue;
            ++valid;
            ASSERT_TRUE(std::isfinite(s.pdf) && s.pdf > 0.0f);
            ASSERT_TRUE(is_finite(s.f));
            ASSERT_FALSE(s.delta);
            ASSERT_GT(s.wi.z, 0.0f);
            ASSERT_NEAR(glm::length(s.wi), 1.0f, 1e-5f);
            const Color f = b.plugin->eval(b.instance, wo, s.wi);
            const float p = b.plugin->pdf(b.instance, wo, s.wi);
            ASSERT_NEAR(s.pdf, p, 1e-5f * p);
            for (int ch = 0; ch < 3; ++ch) ASSERT_NEAR(s.f[ch], f[ch], 1e-5f * f[ch]);
        }
        // Worst case of the grid: a metal of roughness 1 seen at normal incidence, where half
        // of the visible normals reflect below the horizon (see WhiteFurnaceMetal).
        EXPECT_GT(valid, 8000);
    });
}

INSTANTIATE_TEST_SUITE_P(Grid, GltfPbrStat, testing::ValuesIn(kRoughnesses), roughness_name);

// ---------------------------------------------------------------------------------------------
// gltf_pbr specifics.

TEST(GltfPbr, OneSidedReflection) {
    const BsdfUnderTest b = gltf_bsdf(0.5f, 0.5f, kTestBaseColor);
    const vec3 up = direction_at_theta(30.0f);
    const vec3 down(up.x, up.y, -up.z);
    EXPECT_EQ(b.plugin->eval(b.instance, up, down), Color(0.0f));
    EXPECT_EQ(b.plugin->eval(b.instance, down, up), Color(0.0f));
    EXPECT_EQ(b.plugin->pdf(b.instance, up, down), 0.0f);
    EXPECT_EQ(b.plugin->pdf(b.instance, down, up), 0.0f);
    EXPECT_EQ(b.plugin->sample(b.instance, down, 0.5f, vec2(0.3f, 0.7f)).pdf, 0.0f);
}

TEST(GltfPbr, EmissionFrontSideOnlyAndOpacityFromAlpha) {
    const BsdfUnderTest b = setup_bsdf("gltf_pbr", {{"base_color", {1.0, 1.0, 1.0, 0.25}},
                                                    {"emissive", {0.5, 0.25, 1.0}},
                                                    {"emissive_strength", 4.0},
                                                    {"occlusion", 0.5},
                                                    {"occlusion_strength", 0.5}});
    const vec3 up = direction_at_theta(40.0f);
    const Color e = b.plugin->emitted(b.instance, up);
    EXPECT_FLOAT_EQ(e.x, 2.0f);
    EXPECT_FLOAT_EQ(e.y, 1.0f);
    EXPECT_FLOAT_EQ(e.z, 4.0f);
    EXPECT_EQ(b.plugin->emitted(b.instance, vec3(up.x, up.y, -up.z)), Color(0.0f));
    EXPECT_FLOAT_EQ(b.instance.opacity, 0.25f);
    // What the raster integrator dims its ambient term by: 1 + strength * (occlusion - 1).
    EXPECT_FLOAT_EQ(b.plugin->ambient_occlusion(flat_shading_point()), 0.75f);
    const BsdfUnderTest plain = gltf_bsdf(0.5f, 0.0f, kTestBaseColor);
    EXPECT_EQ(plain.plugin->emitted(plain.instance, up), Color(0.0f));
}

// A constant RGBA float image in a fresh temporary folder (removed by the caller's store).
std::string write_constant_image(const std::string& name, const float rgba[4]) {
    const std::string path = test_texture_store().temp_dir() + "/" + name;
    OIIO::ImageSpec spec(4, 4, 4, OIIO::TypeDesc::FLOAT);
    OIIO::ImageBuf buf(spec);
    OIIO::ImageBufAlgo::fill(buf, OIIO::cspan<float>(rgba, 4));
    if (!buf.write(path)) throw std::runtime_error("cannot write " + path);
    return path;
}

TEST(GltfPbr, ReadsTexturesChannelsAndFactors) {
    // glTF packs metallic in B (channel 2) and roughness in G (channel 1) of one image; the
    // factor multiplies the texel; base colour textures are sRGB-decoded and their alpha is
    // the opacity.
    const float mr_texel[4] = {0.9f, 0.6f, 0.5f, 1.0f};
    const float base_texel[4] = {0.5f, 0.5f, 0.5f, 0.4f};
    const std::string mr = write_constant_image("metal_rough.exr", mr_texel);
    const std::string base = write_constant_image("base.exr", base_texel);
    const BsdfUnderTest b = setup_bsdf(
        "gltf_pbr", {{"base_color", {{"texture", base}, {"factor", {1.0, 0.5, 1.0, 1.0}}}},
                     {"metallic", {{"texture", mr}, {"channel", 2}, {"factor", 0.5}}},
                     {"roughness", {{"texture", mr}, {"channel", 1}, {"factor", 0.5}}},
                     {"occlusion", {{"texture", mr}, {"channel", 0}}},
                     {"occlusion_strength", 1.0}});
    const float decoded = srgb_to_linear(0.5f);
    EXPECT_NEAR(b.instance.albedo.x, decoded, 2e-3f);
    EXPECT_NEAR(b.instance.albedo.y, 0.5f * decoded, 2e-3f);
    EXPECT_NEAR(b.instance.opacity, 0.4f, 1e-3f);
    EXPECT_NEAR(b.instance.data[3], 0.25f, 1e-3f);             // metallic = 0.5 * B
    EXPECT_NEAR(b.instance.data[4], sqr(0.5f * 0.6f), 1e-3f);  // alpha = (0.5 * G)^2
    EXPECT_NEAR(b.plugin->ambient_occlusion(flat_shading_point()), 0.9f, 1e-3f);  // R
}

TEST(GltfPbr, FiniteAtExtremes) {
    // Roughness 0 (alpha clamped to kMinGgxAlpha), directions at the horizon and at the
    // normal, mirror pairs: every value stays finite and non-negative.
    const float cosines[] = {1e-30f, 1e-7f, 1e-3f, 0.5f, 1.0f};
    for (const float roughness : {0.0f, 0.05f, 1.0f})
        for (const float metallic : {0.0f, 1.0f}) {
            const BsdfUnderTest b = gltf_bsdf(roughness, metallic, kTestBaseColor);
            for (const float co : cosines)
                for (const float ci : cosines)
                    for (const float sign : {1.0f, -1.0f}) {
                        const vec3 wo(safe_sqrt(1.0f - co * co), 0.0f, co);
                        const vec3 wi(sign * safe_sqrt(1.0f - ci * ci), 0.0f, ci);
                        const Color f = b.plugin->eval(b.instance, wo, wi);
                        const float p = b.plugin->pdf(b.instance, wo, wi);
                        ASSERT_TRUE(is_finite(f) && f.x >= 0.0f && f.y >= 0.0f && f.z >= 0.0f)
                            << roughness << " " << metallic << " " << co << " " << ci;
                        ASSERT_TRUE(std::isfinite(p) && p >= 0.0f);
                        for (const float u_lobe : {0.05f, 0.95f}) {
                            const BsdfSample s = b.plugin->sample(b.instance, wo, u_lobe,
                                                                  vec2(ci, 0.5f * co + 0.25f));
                            ASSERT_TRUE(is_finite(s.f) && std::isfinite(s.pdf) && s.pdf >= 0.0f);
                        }
                    }
        }
}

TEST(GltfPbr, MatchesSpecFormulaAtOnePoint) {
    // An independent evaluation of glTF 2.0 Appendix B at one configuration, written out in
    // double precision, with the height-correlated Smith visibility.
    const double rough = 0.4, metallic = 0.3, base[3] = {0.8, 0.6, 0.3};
    const BsdfUnderTest b = gltf_bsdf(float(rough), float(metallic), kTestBaseColor);
    const vec3 wo = glm::normalize(vec3(0.3f, -0.2f, 0.8f));
    const vec3 wi = glm::normalize(vec3(-0.5f, 0.4f, 0.6f));
    const dvec3 o(wo), i(wi), h = glm::normalize(o + i);
    const double a = rough * rough, a2 = a * a;
    const double nh = h.z, nl = i.z, nv = o.z, vh = glm::dot(o, h);
    const double d_denom = nh * nh * (a2 - 1.0) + 1.0;
    const double d = a2 / (std::numbers::pi * d_denom * d_denom);
    const double v = 0.5 / (nl * std::sqrt(nv * nv * (1.0 - a2) + a2) +
                            nv * std::sqrt(nl * nl * (1.0 - a2) + a2));
    const double schlick = std::pow(1.0 - vh, 5.0);
    const double f_dielectric = 0.04 + 0.96 * schlick;
    const Color f = b.plugin->eval(b.instance, wo, wi);
    for (int ch = 0; ch < 3; ++ch) {
        const double dielectric =
            (1.0 - f_dielectric) * base[ch] / std::numbers::pi + f_dielectric * v * d;
        const double metal = (base[ch] + (1.0 - base[ch]) * schlick) * v * d;
        const double expected = (1.0 - metallic) * dielectric + metallic * metal;
        EXPECT_NEAR(f[ch], expected, 1e-4 * expected) << "channel " << ch;
    }
}

TEST(GltfPbr, WhiteFurnaceMetal) {
    // base_color 1, metallic 1: F = 1, so the albedo is the GGX single-scattering albedo
    // E(wo) = E_vndf[G2 / G1(wo)] <= 1. Single scattering loses the light that bounces more
    // than once between microfacets (Kulla and Conty, "Revisiting Physically Based Shading at
    // Imageworks", SIGGRAPH 2017 course), the more the rougher. Tested: <= 1 everywhere,
    // > 0.95 for roughness 0.05 at normal incidence, never increasing with roughness, and the
    // closed form at roughness 1 (alpha 1) and normal incidence: there D = 1 / pi and
    // G2 = 2 cos_i / (1 + cos_i), so E = integral_0^1 mu / (1 + mu) d mu = 1 - ln 2 = 0.3069.
    for (const float theta : kThetasDegrees) {
        float previous = 2.0f;
        for (const float roughness : kRoughnesses) {
            const BsdfUnderTest b = gltf_bsdf(roughness, 1.0f, {1.0, 1.0, 1.0, 1.0});
            const AlbedoEstimate e = estimate_albedo(b, direction_at_theta(theta), 200000, 77);
            std::printf("    furnace metal roughness %.2f theta %2.0f: albedo %.4f +- %.4f\n",
                        roughness, theta, e.mean.x, e.standard_error.x);
            EXPECT_LE(e.mean.x, 1.0f + 3.0f * e.standard_error.x);
            EXPECT_LT(e.mean.x, previous + 3.0f * e.standard_error.x);
            previous = e.mean.x;
            if (roughness == 0.05f && theta == 0.0f) {
                EXPECT_GT(e.mean.x, 0.95f);
            }
            if (roughness == 1.0f && theta == 0.0f) {
                EXPECT_NEAR(e.mean.x, 1.0 - std::log(2.0), 3.0 * e.standard_error.x + 1e-4);
            }
        }
    }
}

// The layer under a filtered normal map (ShadingPoint::normal_variance > 0): the mean over the
// footprint's texels of their own narrow lobes. Its f cos integrates D_wide(h) h.z over the
// half vectors whose reflection stays above the horizon, so a white metal reflects at most 1,
// and at normal incidence it reflects the GGX mass of half vectors within 45 degrees of the
// normal, 1 - alpha'^2 / (1 + alpha'^2), less the per-texel lobe's own masking (< 2 %;
// measured 0.25 % and 1.1 %). sample() keeps sampling the widened GGX lobe: chi-square against
// pdf(), and the Monte Carlo albedo against a quadrature of the new eval().
TEST(GltfPbr, FilteredNormalMapLayer) {
    for (const float variance : {0.02f, 0.2f}) {
        for (const float theta : {0.0f, 45.0f, 80.0f}) {
            BsdfUnderTest b;
            b.plugin = make_bsdf(
                "gltf_pbr",
                {{"base_color", {1.0, 1.0, 1.0, 1.0}}, {"roughness", 0.2}, {"metallic", 1.0}});
            ShadingPoint sp = flat_shading_point();
            sp.normal_variance = variance;
            b.plugin->setup(sp, b.instance);
            const vec3 wo = direction_at_theta(theta);
            const uint64_t seed = 4001 + uint64_t(theta) + uint64_t(variance * 1000);
            expect_chi2_passes(chi2_test(sampler_of(b, wo), density_of(b, wo), chi2_config(seed)));
            const AlbedoEstimate e = estimate_albedo(b, wo, 200000, seed + 1);
            const double quadrature = integrate_hemisphere([&](const vec3& wi) {
                return double(b.plugin->eval(b.instance, wo, wi).x) * double(wi.z);
            });
            std::printf(
                "    filtered layer variance %.2f theta %2.0f: albedo %.4f +- %.4f, "
                "quadrature %.4f\n",
                variance, theta, e.mean.x, e.standard_error.x, quadrature);
            EXPECT_NEAR(e.mean.x, quadrature, 4.0 * e.standard_error.x + 1e-4);
            EXPECT_LE(e.mean.x, 1.0f + 3.0f * e.standard_error.x);
            if (theta == 0.0f) {
                const float a2 = 0.2f * 0.2f * 0.2f * 0.2f + 2.0f * variance;  // alpha'^2
                const float within_45 = 1.0f - a2 / (1.0f + a2);
                EXPECT_LE(e.mean.x, within_45 + 3.0f * e.standard_error.x);
                EXPECT_GT(e.mean.x, within_45 - 0.02f);
            }
        }
    }
}

TEST(GltfPbr, SpecFresnelMixGainsEnergyAtGrazing) {
    // A property of the glTF 2.0 Appendix B model that Relief keeps on purpose: fresnel_mix
    // weights the diffuse base by 1 - F(V.H), not by the light the layer actually reflects
    // from wo, so a smooth white dielectric reflects more than it receives at grazing angles
    // (an energy-conserving coupling needs albedo scaling, Kulla and Conty 2017, as discussed
    // in KhronosGroup/glTF pull request 1717 that wrote the appendix; see also issue 1853).
    // Changing the coupling is a conscious decision that updates this test and the plugin's
    // documentation, not a silent fix.
    const BsdfUnderTest b = gltf_bsdf(0.05f, 0.0f, {1.0, 1.0, 1.0, 1.0});
    const AlbedoEstimate normal = estimate_albedo(b, direction_at_theta(0.0f), 200000, 31);
    const AlbedoEstimate grazing = estimate_albedo(b, direction_at_theta(85.0f), 200000, 32);
    std::printf("    white smooth dielectric: albedo %.4f at 0 deg, %.4f at 85 deg\n",
                normal.mean.x, grazing.mean.x);
    EXPECT_LE(normal.mean.x, 1.0f + 3.0f * normal.standard_error.x);
    EXPECT_GT(grazing.mean.x, 1.2f);
}

// ---------------------------------------------------------------------------------------------
// diffuse.

TEST(Diffuse, SampleMatchesPdfChiSquare) {
    const BsdfUnderTest b = setup_bsdf("diffuse", {{"reflectance", {0.7, 0.5, 0.2}}});
    for (const float theta : kDiffuseThetasDegrees) {
        SCOPED_TRACE("theta_o " + std::to_string(int(theta)) + " deg");
        const vec3 wo = direction_at_theta(theta);
        expect_chi2_passes(
            chi2_test(sampler_of(b, wo), density_of(b, wo), chi2_config(uint64_t(theta) + 3)));
    }
}

TEST(Diffuse, WhiteFurnaceIsOne) {
    const BsdfUnderTest b = setup_bsdf("diffuse", {{"reflectance", {1.0, 1.0, 1.0}}});
    EXPECT_EQ(b.instance.albedo, Color(1.0f));
    for (const float theta : kDiffuseThetasDegrees) {
        const vec3 wo = direction_at_theta(theta);
        // Cosine sampling makes every weight exactly reflectance, so the estimate is 1 up to
        // float rounding (its standard error is 0); the quadrature checks the same integral
        // without the sampler.
        const AlbedoEstimate e = estimate_albedo(b, wo, 100000, 5);
        EXPECT_NEAR(e.mean.x, 1.0f, 3.0f * e.standard_error.x + 1e-5f);
        const double quadrature = integrate_hemisphere([&](const vec3& wi) {
            return double(b.plugin->eval(b.instance, wo, wi).x) * double(wi.z);
        });
        EXPECT_NEAR(quadrature, 1.0, 1e-5);
    }
}

TEST(Diffuse, ReciprocalOneSidedAndConsistent) {
    const BsdfUnderTest b = setup_bsdf("diffuse", {{"reflectance", {0.7, 0.5, 0.2}}});
    EXPECT_FLOAT_EQ(b.instance.albedo.y, 0.5f);
    TestRng rng(9);
    for (int k = 0; k < 10000; ++k) {
        const vec3 wo = sample_cosine_hemisphere(rng.next_vec2());
        const vec3 wi = sample_cosine_hemisphere(rng.next_vec2());
        if (wo.z <= 0.0f || wi.z <= 0.0f) continue;
        ASSERT_EQ(b.plugin->eval(b.instance, wo, wi), b.plugin->eval(b.instance, wi, wo));
        const BsdfSample s = b.plugin->sample(b.instance, wo, 0.5f, rng.next_vec2());
        if (s.pdf == 0.0f) continue;
        ASSERT_NEAR(s.pdf, b.plugin->pdf(b.instance, wo, s.wi), 1e-6f);
        ASSERT_EQ(s.f, b.plugin->eval(b.instance, wo, s.wi));
    }
    const vec3 down(0.0f, 0.6f, -0.8f), up(0.0f, 0.6f, 0.8f);
    EXPECT_EQ(b.plugin->eval(b.instance, up, down), Color(0.0f));
    EXPECT_EQ(b.plugin->pdf(b.instance, down, up), 0.0f);
}

// ---------------------------------------------------------------------------------------------
// The GGX core (renderer/shading/microfacet.h), independent of any plugin.

class GgxVndf : public testing::TestWithParam<float> {};

TEST_P(GgxVndf, NormalisationAndSampling) {
    const float alpha = GetParam();
    // Projected microfacet area equals the macro-surface area: the integral of D(h) h.z is 1.
    const double projected =
        integrate_hemisphere([&](const vec3& h) { return double(ggx_d(h, alpha)) * double(h.z); });
    EXPECT_NEAR(projected, 1.0, 1e-4);
    for (const float theta : kVndfThetasDegrees) {
        SCOPED_TRACE("theta_o " + std::to_string(int(theta)) + " deg");
        const vec3 wo = direction_at_theta(theta);
        // The visible normals' density integrates to 1 for every wo (Heitz 2018, section 2).
        const auto density = [&](const vec3& h) {
            return double(ggx_visible_normal_pdf(wo, h, alpha));
        };
        EXPECT_NEAR(integrate_hemisphere(density), 1.0, 1e-4);
        const auto sampler = [&](TestRng& rng) {
            return DirectionSample{ggx_sample_visible_normal(wo, alpha, rng.next_vec2()), true};
        };
        expect_chi2_passes(chi2_test(sampler, density,
                                     chi2_config(uint64_t(alpha * 1000) * 100 + uint64_t(theta))));
    }
}

INSTANTIATE_TEST_SUITE_P(Alphas, GgxVndf, testing::ValuesIn(kVndfAlphas),
                         [](const testing::TestParamInfo<float>& param_info) {
                             return "alpha" + std::to_string(int(param_info.param * 1000));
                         });

// ---------------------------------------------------------------------------------------------
// Power: the chi-square routine must reject wrong samplers at the same significance.

TEST(Chi2Power, RejectsPdfOffByTenPercent) {
    const BsdfUnderTest b = gltf_bsdf(0.5f, 0.5f, kTestBaseColor);
    const vec3 wo = direction_at_theta(30.0f);
    const auto wrong_pdf = [&](const vec3& wi) {
        return 1.1 * double(b.plugin->pdf(b.instance, wo, wi));
    };
    const Chi2Result r = chi2_test(sampler_of(b, wo), wrong_pdf, chi2_config(101));
    std::printf("    pdf * 1.1: chi2 %.1f dof %d p %.3g\n", r.statistic, r.dof, r.p_value);
    EXPECT_LT(r.p_value, kTestSignificance);
}

TEST(Chi2Power, RejectsSamplerWithWrongRoughness) {
    // Samples from roughness 0.55, claims the pdf of roughness 0.5.
    const BsdfUnderTest sampled = gltf_bsdf(0.55f, 1.0f, kTestBaseColor);
    const BsdfUnderTest claimed = gltf_bsdf(0.5f, 1.0f, kTestBaseColor);
    const vec3 wo = direction_at_theta(30.0f);
    const Chi2Result r =
        chi2_test(sampler_of(sampled, wo), density_of(claimed, wo), chi2_config(102));
    std::printf("    roughness 0.55 vs 0.5: chi2 %.1f dof %d p %.3g\n", r.statistic, r.dof,
                r.p_value);
    EXPECT_LT(r.p_value, kTestSignificance);
}

TEST(Chi2Power, RejectsUniformSamplingAgainstCosinePdf) {
    const BsdfUnderTest b = setup_bsdf("diffuse", {{"reflectance", {0.5, 0.5, 0.5}}});
    const vec3 wo = direction_at_theta(0.0f);
    const auto uniform = [](TestRng& rng) {
        vec3 w = sample_uniform_sphere(rng.next_vec2());
        w.z = std::abs(w.z);
        return DirectionSample{w, true};
    };
    const Chi2Result r = chi2_test(uniform, density_of(b, wo), chi2_config(103));
    std::printf("    uniform vs cosine: chi2 %.1f dof %d p %.3g\n", r.statistic, r.dof, r.p_value);
    EXPECT_LT(r.p_value, kTestSignificance);
}

TEST(Chi2Power, DetectsSamplesBelowTheHorizon) {
    const BsdfUnderTest b = setup_bsdf("diffuse", {{"reflectance", {0.5, 0.5, 0.5}}});
    const vec3 wo = direction_at_theta(0.0f);
    const auto leaky = [&](TestRng& rng) {
        const float u_lobe = rng.next_float();
        BsdfSample s = b.plugin->sample(b.instance, wo, u_lobe, rng.next_vec2());
        if (u_lobe < 0.001f) s.wi.z = -s.wi.z;
        return DirectionSample{s.wi, s.pdf > 0.0f};
    };
    const Chi2Config config = chi2_config(104);
    const Chi2Result r = chi2_test(leaky, density_of(b, wo), config);
    EXPECT_GT(r.below_horizon, 0);
}

TEST(Chi2, UpperTailMatchesKnownValues) {
    // Reference quantiles of the chi-square distribution (Abramowitz and Stegun, table 26.8).
    EXPECT_NEAR(chi2_upper_tail(3.841, 1.0), 0.05, 2e-4);
    EXPECT_NEAR(chi2_upper_tail(18.307, 10.0), 0.05, 2e-4);
    EXPECT_NEAR(chi2_upper_tail(23.209, 10.0), 0.01, 1e-4);
    EXPECT_NEAR(chi2_upper_tail(124.342, 100.0), 0.05, 2e-4);
    EXPECT_NEAR(chi2_upper_tail(100.0, 100.0), 0.4813, 1e-3);
    EXPECT_NEAR(sidak_significance(0.01, 1), 0.01, 1e-12);
}

// ---------------------------------------------------------------------------------------------
// Microfacet-based normal mapping (renderer/shading/microfacet_normal.h) around diffuse and
// gltf_pbr, for mapped normals tilted 20, 45 and 70 degrees at two azimuths.

struct FacetCase {
    const char* bsdf;
    float tilt_degrees, azimuth_degrees, theta_o_degrees, phi_o_degrees;
};

vec3 tilted(float tilt_degrees, float azimuth_degrees) {
    const float t = glm::radians(tilt_degrees), a = glm::radians(azimuth_degrees);
    return vec3(std::sin(t) * std::cos(a), std::sin(t) * std::sin(a), std::cos(t));
}

vec3 view_at(float theta_degrees, float phi_degrees) {
    const float t = glm::radians(theta_degrees), p = glm::radians(phi_degrees);
    return vec3(std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t));
}

std::vector<FacetCase> facet_cases() {
    std::vector<FacetCase> cases;
    for (const char* bsdf : {"diffuse", "gltf_pbr"})
        for (float tilt : {20.0f, 45.0f, 70.0f})
            for (auto [theta, phi] :
                 {std::pair{0.0f, 0.0f}, std::pair{60.0f, 30.0f}, std::pair{80.0f, 200.0f}})
                cases.push_back({bsdf, tilt, 35.0f, theta, phi});
    return cases;
}

BsdfUnderTest facet_inner(const std::string& bsdf, bool white) {
    if (bsdf == "diffuse")
        return setup_bsdf("diffuse", {{"reflectance", white ? nlohmann::json{1.0, 1.0, 1.0}
                                                            : nlohmann::json{0.7, 0.5, 0.2}}});
    return gltf_bsdf(0.4f, 0.0f, white ? nlohmann::json{1.0, 1.0, 1.0, 1.0} : kTestBaseColor);
}

// A white Lambertian facet reflects everything that reaches it, and the mirror walls lose
// nothing: the model's directional albedo is 1 (white furnace) within 1 %, by the quadrature of
// eval() cos and by the model's own sampler.
TEST(MicrofacetNormalMapping, WhiteFurnaceWithinOnePercent) {
    const BsdfUnderTest inner = facet_inner("diffuse", true);
    for (float tilt : {10.0f, 20.0f, 45.0f, 70.0f, 85.0f})
        for (auto [theta, phi] :
             {std::pair{0.0f, 0.0f}, std::pair{45.0f, 0.0f}, std::pair{45.0f, 180.0f},
              std::pair{75.0f, 90.0f}, std::pair{80.0f, 200.0f}}) {
            MicrofacetNormalMapping m;
            m.reset(inner.plugin.get(), tilted(tilt, 35.0f));
            const vec3 wo = view_at(theta, phi);
            const double quadrature = integrate_hemisphere(
                [&](const vec3& wi) { return double(m.eval(inner.instance, wo, wi).x) * wi.z; });
            BsdfUnderTest wrapped{inner.plugin, inner.instance};
            const auto estimate = [&] {
                TestRng rng(uint64_t(tilt * 1000 + theta * 10 + phi));
                double sum = 0.0;
                constexpr int kN = 200000;
                for (int k = 0; k < kN; ++k) {
                    const BsdfSample s =
                        m.sample(inner.instance, wo, rng.next_float(), rng.next_vec2());
                    if (s.pdf > 0.0f) sum += double(s.f.x) * s.wi.z / s.pdf;
                }
                return sum / kN;
            }();
            SCOPED_TRACE("tilt " + std::to_string(int(tilt)) + " theta_o " +
                         std::to_string(int(theta)) + " phi_o " + std::to_string(int(phi)));
            std::printf(
                "    tilt %2.0f theta_o %2.0f phi_o %3.0f: single %.4f, quadrature %.4f, "
                "sampled %.4f\n",
                tilt, theta, phi, m.white_albedo(wo), quadrature, estimate);
            EXPECT_NEAR(quadrature, 1.0, 0.01);
            EXPECT_NEAR(estimate, 1.0, 0.01);
        }
}

TEST(MicrofacetNormalMapping, SampleMatchesPdfChiSquare) {
    for (const FacetCase& c : facet_cases()) {
        const BsdfUnderTest inner = facet_inner(c.bsdf, false);
        MicrofacetNormalMapping m;
        m.reset(inner.plugin.get(), tilted(c.tilt_degrees, c.azimuth_degrees));
        const vec3 wo = view_at(c.theta_o_degrees, c.phi_o_degrees);
        char name[120];
        std::snprintf(name, sizeof name, "%s, tilt %.0f, theta_o %.0f phi_o %.0f", c.bsdf,
                      c.tilt_degrees, c.theta_o_degrees, c.phi_o_degrees);
        SCOPED_TRACE(name);
        std::printf("    [%s]\n", name);
        const auto sampler = [&](TestRng& rng) {
            const BsdfSample s = m.sample(inner.instance, wo, rng.next_float(), rng.next_vec2());
            return DirectionSample{s.wi, s.pdf > 0.0f};
        };
        const auto density = [&](const vec3& wi) { return double(m.pdf(inner.instance, wo, wi)); };
        Chi2Config config = chi2_config(uint64_t(c.tilt_degrees * 100 + c.theta_o_degrees));
        const Chi2Result r = chi2_test(sampler, density, config);
        EXPECT_EQ(r.below_horizon, 0);
        EXPECT_EQ(r.in_empty_cell, 0);
        // 18 cases: each held to the Sidak level of a 1 % family.
        EXPECT_GT(r.p_value, sidak_significance(0.01, int(facet_cases().size())))
            << "chi2 = " << r.statistic << ", dof = " << r.dof << ", largest terms "
            << r.worst_cells;
        std::printf("    chi2 %.1f dof %d p %.4f mass %.6f failed %ld\n", r.statistic, r.dof,
                    r.p_value, r.density_mass, r.failed);
    }
}

TEST(MicrofacetNormalMapping, ReciprocalAndSampleReturnsEvalAndPdf) {
    TestRng rng(77);
    for (const FacetCase& c : facet_cases()) {
        const BsdfUnderTest inner = facet_inner(c.bsdf, false);
        MicrofacetNormalMapping m;
        m.reset(inner.plugin.get(), tilted(c.tilt_degrees, c.azimuth_degrees));
        for (int k = 0; k < 2000; ++k) {
            const vec3 wo = sample_cosine_hemisphere(rng.next_vec2());
            const vec3 wi = sample_cosine_hemisphere(rng.next_vec2());
            if (wo.z <= 1e-3f || wi.z <= 1e-3f) continue;
            const Color a = m.eval(inner.instance, wo, wi), b = m.eval(inner.instance, wi, wo);
            ASSERT_NEAR(a.x, b.x, 1e-5f + 1e-4f * std::max(a.x, b.x))
                << c.bsdf << " " << c.tilt_degrees;
            ASSERT_NEAR(a.z, b.z, 1e-5f + 1e-4f * std::max(a.z, b.z));
            ASSERT_TRUE(is_finite(a));
            ASSERT_GE(std::min({a.x, a.y, a.z}), 0.0f);
            const BsdfSample s = m.sample(inner.instance, wo, rng.next_float(), rng.next_vec2());
            if (s.pdf == 0.0f) continue;
            ASSERT_GT(s.wi.z, 0.0f);
            ASSERT_NEAR(s.pdf, m.pdf(inner.instance, wo, s.wi), 1e-4f * s.pdf);
            ASSERT_EQ(s.f, m.eval(inner.instance, wo, s.wi));
        }
    }
}

// No black fringes: wherever the viewer is above the surface the model reflects light, even
// for a mapped normal that faces away from the viewer (a plain shading normal would give 0).
TEST(MicrofacetNormalMapping, NoBlackFringesWhereTheMappedNormalFacesAway) {
    const BsdfUnderTest inner = facet_inner("diffuse", true);
    MicrofacetNormalMapping m;
    const vec3 wp = tilted(70.0f, 0.0f);
    m.reset(inner.plugin.get(), wp);
    const vec3 wo = view_at(80.0f, 180.0f);  // grazing, on the side wp leans away from
    ASSERT_LT(glm::dot(wo, wp), 0.0f);
    const double albedo = integrate_hemisphere(
        [&](const vec3& wi) { return double(m.eval(inner.instance, wo, wi).x) * wi.z; });
    EXPECT_NEAR(albedo, 1.0, 0.01);
}

// A packet's BSDF samples and evaluations are taken all at once (BsdfPlugin::sample_lanes,
// which `diffuse` runs as a fixed-width loop of its own per-lane warp, in vector code, and
// eval_lanes, which it runs inline); each lane must get what sample(), eval() and pdf() give
// it alone, bit for bit, for every count of lanes and with or without the
// terminator term (whose shadowing reads the direction), and for a plugin that keeps the
// one-by-one default (gltf_pbr). Directions below the horizon (wo.z <= 0) are among them.
TEST(BsdfLanes, APacketsSamplesAreEachLanesOwn) {
    TestRng rng(11);
    int compared = 0;
    for (const auto& [name, params] : std::vector<std::pair<std::string, nlohmann::json>>{
             {"diffuse", {{"reflectance", {0.7, 0.5, 0.3}}}},
             {"diffuse", {{"reflectance", 0.8}, {"terminator", "chiang"}}},
             {"gltf_pbr", {{"roughness", 0.4}, {"metallic", 0.3}}}}) {
        const BsdfUnderTest bsdf = setup_bsdf(name, params);
        for (int n = 1; n <= BsdfPlugin::kLanes; ++n) {
            const BsdfInstance* instances[BsdfPlugin::kLanes];
            vec3 wo[BsdfPlugin::kLanes];
            float u_lobe[BsdfPlugin::kLanes];
            vec2 u[BsdfPlugin::kLanes];
            for (int i = 0; i < n; ++i) {
                instances[i] = &bsdf.instance;
                wo[i] = glm::normalize(vec3(rng.next_float() - 0.5f, rng.next_float() - 0.5f,
                                            rng.next_float() - 0.1f));
                u_lobe[i] = rng.next_float();
                u[i] = vec2(rng.next_float(), rng.next_float());
            }
            BsdfSample lanes[BsdfPlugin::kLanes];
            bsdf.plugin->sample_lanes(instances, wo, u_lobe, u, n, lanes);
            // And their evaluations towards directions on both sides of the horizon.
            vec3 wi[BsdfPlugin::kLanes];
            for (int i = 0; i < n; ++i)
                wi[i] = glm::normalize(vec3(rng.next_float() - 0.5f, rng.next_float() - 0.5f,
                                            rng.next_float() - 0.2f));
            Color f[BsdfPlugin::kLanes];
            float pdfs[BsdfPlugin::kLanes];
            bsdf.plugin->eval_lanes(instances, wo, wi, n, f, pdfs);
            for (int i = 0; i < n; ++i) {
                const Color f_alone = bsdf.plugin->eval(bsdf.instance, wo[i], wi[i]);
                const float pdf_alone = bsdf.plugin->pdf(bsdf.instance, wo[i], wi[i]);
                EXPECT_EQ(std::memcmp(&f_alone, &f[i], sizeof(Color)), 0) << name << " lane " << i;
                EXPECT_EQ(std::memcmp(&pdf_alone, &pdfs[i], sizeof(float)), 0)
                    << name << " lane " << i;
            }
            for (int i = 0; i < n; ++i) {
                const BsdfSample alone = bsdf.plugin->sample(bsdf.instance, wo[i], u_lobe[i], u[i]);
                SCOPED_TRACE(name + " lane " + std::to_string(i) + " of " + std::to_string(n));
                EXPECT_EQ(std::memcmp(&alone.wi, &lanes[i].wi, sizeof(vec3)), 0);
                EXPECT_EQ(std::memcmp(&alone.f, &lanes[i].f, sizeof(Color)), 0);
                EXPECT_EQ(std::memcmp(&alone.pdf, &lanes[i].pdf, sizeof(float)), 0);
                EXPECT_EQ(alone.delta, lanes[i].delta);
                ++compared;
            }
        }
    }
    EXPECT_EQ(compared, 3 * BsdfPlugin::kLanes * (BsdfPlugin::kLanes + 1) / 2);
}

}  // namespace
}  // namespace relief::stat
