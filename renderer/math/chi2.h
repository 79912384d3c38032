// renderer/math/chi2.h: goodness-of-fit of a direction sampler against its claimed density (the
// statistical tests and `relief plugins --check`).
//
// The test follows the design of Mitsuba's `chi2` test (Wenzel Jakob; Mitsuba 3,
// python/mitsuba/chi2.py): histogram many samples over a grid of (cos theta, phi) cells,
// integrate the density numerically over every cell, pool cells whose expected count is below
// 5, and compute Pearson's chi-square statistic and its p-value. Here the domain is the upper
// hemisphere (BRDFs), with one extra cell for failed samples whose expected count is the mass
// the density leaves out of the hemisphere (for example VNDF reflections below the horizon).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "renderer/math/math.h"

namespace relief {

/// Small deterministic generator for tests and plugin checks (SplitMix64, Steele, Lea, Flood,
/// OOPSLA 2014).
class TestRng {
  public:
    explicit TestRng(uint64_t seed) : m_state(seed) {}
    uint64_t next_u64() {
        uint64_t z = (m_state += 0x9e3779b97f4a7c15ULL);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
        return z ^ (z >> 31);
    }
    /// Uniform in [0, 1) with 24 random bits.
    float next_float() { return float(next_u64() >> 40) * 0x1p-24f; }
    vec2 next_vec2() {
        const float a = next_float();
        return vec2(a, next_float());
    }

  private:
    uint64_t m_state;
};

/// P(X >= x) for X chi-square distributed with `dof` degrees of freedom: the regularised upper
/// incomplete gamma function Q(dof / 2, x / 2).
double chi2_upper_tail(double x, double dof);

/// Per-test significance that keeps the family-wise rate at `alpha` over `n_tests` independent
/// tests (Sidak correction): 1 - (1 - alpha)^(1 / n_tests).
double sidak_significance(double alpha, int n_tests);

/// Adaptive Gauss-Kronrod (7/15 points) integral of f over [a, b]. An interval is accepted when
/// |K15 - G7| <= max(abs_tol, rel_tol |K15|) or at max_depth bisections.
double integrate_adaptive(const std::function<double(double)>& f, double a, double b,
                          double abs_tol, double rel_tol, int max_depth = 40);

/// Integral of a density over directions of the solid-angle cell
/// cos theta in [c0, c1], phi in [p0, p1] (d omega = d cos theta d phi), nested adaptive.
double integrate_cell(const std::function<double(const vec3&)>& density, double c0, double c1,
                      double p0, double p1);

/// Integral of `density` over the upper hemisphere on a grid of n_cos x n_phi cells.
double integrate_hemisphere(const std::function<double(const vec3&)>& density, int n_cos = 10,
                            int n_phi = 20);

/// A sampled direction: `valid` false for a failed sample.
struct DirectionSample {
    vec3 wi{0.0f};
    bool valid = false;
};

/// Configuration of one chi-square test.
struct Chi2Config {
    int n_cos = 10;  ///< cells in cos theta over [0, 1]
    int n_phi = 20;  ///< cells in phi over [0, 2 pi)
    int n_samples = 1000000;
    uint64_t seed = 1;
    double min_expected = 5.0;  ///< cells expected below this are pooled
};

/// Outcome of one chi-square test.
struct Chi2Result {
    double statistic = 0.0;
    int dof = 0;
    double p_value = 0.0;
    double density_mass = 0.0;  ///< integral of the density over the hemisphere
    long failed = 0;            ///< samples that returned no direction
    long below_horizon = 0;     ///< valid samples with wi.z <= 0 (always an error)
    long in_empty_cell = 0;     ///< valid samples in cells whose expected count is 0
    int pooled_cells = 0;
    std::string worst_cells;  ///< the cells with the largest contributions, for messages
};

/// Histograms config.n_samples draws of `sample` and compares them with `density` (a pdf over
/// solid angle in the upper hemisphere). `sample` receives a fresh generator state each call.
Chi2Result chi2_test(const std::function<DirectionSample(TestRng&)>& sample,
                     const std::function<double(const vec3&)>& density, const Chi2Config& config);

/// Unit direction from cos theta and phi.
inline vec3 direction_from(double cos_theta, double phi) {
    const double sin_theta = std::sqrt(std::max(0.0, 1.0 - cos_theta * cos_theta));
    return vec3(float(sin_theta * std::cos(phi)), float(sin_theta * std::sin(phi)),
                float(cos_theta));
}

}  // namespace relief
