// renderer/math/chi2.cpp
#include "renderer/math/chi2.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <sstream>

namespace relief {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// Regularised lower incomplete gamma P(a, x) by its power series, for x < a + 1
// (Abramowitz and Stegun 6.5.29).
double gamma_p_series(double a, double x) {
    double term = 1.0 / a;
    double sum = term;
    for (int n = 1; n < 10000; ++n) {
        term *= x / (a + n);
        sum += term;
        if (std::abs(term) < std::abs(sum) * 1e-16) break;
    }
    return sum * std::exp(-x + a * std::log(x) - std::lgamma(a));
}

// Regularised upper incomplete gamma Q(a, x) by its continued fraction (Abramowitz and Stegun
// 6.5.31), evaluated with the modified Lentz method, for x >= a + 1.
double gamma_q_continued_fraction(double a, double x) {
    constexpr double kTiny = 1e-300;
    double b = x + 1.0 - a;
    double c = 1.0 / kTiny;
    double d = 1.0 / b;
    double h = d;
    for (int i = 1; i < 10000; ++i) {
        const double an = -i * (i - a);
        b += 2.0;
        d = an * d + b;
        if (std::abs(d) < kTiny) d = kTiny;
        c = b + an / c;
        if (std::abs(c) < kTiny) c = kTiny;
        d = 1.0 / d;
        const double delta = d * c;
        h *= delta;
        if (std::abs(delta - 1.0) < 1e-16) break;
    }
    return std::exp(-x + a * std::log(x) - std::lgamma(a)) * h;
}

// Gauss-Kronrod 7/15 rule: Kronrod abscissae (positive half, the centre last), their weights,
// and the weights of the embedded Gauss points (Kronrod abscissae 1, 3, 5 and the centre).
constexpr double kKronrodX[8] = {
    0.991455371120812639, 0.949107912342758525, 0.864864423359769073, 0.741531185599394440,
    0.586087235467691130, 0.405845151377397167, 0.207784955007898468, 0.0};
constexpr double kKronrodW[8] = {0.022935322010529225, 0.063092092629978553, 0.104790010322250184,
                                 0.140653259715525919, 0.169004726639267903, 0.190350578064785410,
                                 0.204432940075298892, 0.209482141084727828};
constexpr double kGaussW[4] = {0.129484966168869693, 0.279705391489276668, 0.381830050505118945,
                               0.417959183673469388};

void gauss_kronrod(const std::function<double(double)>& f, double a, double b, double& kronrod,
                   double& gauss) {
    const double centre = 0.5 * (a + b), half = 0.5 * (b - a);
    const double f_centre = f(centre);
    kronrod = kKronrodW[7] * f_centre;
    gauss = kGaussW[3] * f_centre;
    for (int i = 0; i < 7; ++i) {
        const double dx = half * kKronrodX[i];
        const double pair = f(centre - dx) + f(centre + dx);
        kronrod += kKronrodW[i] * pair;
        if (i % 2 == 1) gauss += kGaussW[i / 2] * pair;
    }
    kronrod *= half;
    gauss *= half;
}

double integrate_recursive(const std::function<double(double)>& f, double a, double b,
                           double abs_tol, double rel_tol, int depth) {
    double kronrod, gauss;
    gauss_kronrod(f, a, b, kronrod, gauss);
    if (depth <= 0 || std::abs(kronrod - gauss) <= std::max(abs_tol, rel_tol * std::abs(kronrod)))
        return kronrod;
    const double mid = 0.5 * (a + b);
    return integrate_recursive(f, a, mid, 0.5 * abs_tol, rel_tol, depth - 1) +
           integrate_recursive(f, mid, b, 0.5 * abs_tol, rel_tol, depth - 1);
}

// Tolerances of the cell integrals. The densities under test take float directions: near the
// peak of a sharp lobe (GGX alpha = 0.0025) rounding of the direction alone changes D by ~1e-4
// relative, so a tighter rel_tol would bisect that noise down to max_depth. The GK error
// estimate overstates the error of K15 by orders of magnitude on smooth parts; these give cell
// masses well inside the ~1e-3 relative error a chi-square test with 1e6 samples can notice.
constexpr double kCellAbsTol = 1e-10;
constexpr double kCellRelTol = 1e-4;
constexpr int kCellMaxDepth = 30;

}  // namespace

double chi2_upper_tail(double x, double dof) {
    if (!(x > 0.0)) return 1.0;
    const double a = 0.5 * dof, half_x = 0.5 * x;
    if (half_x < a + 1.0) return 1.0 - gamma_p_series(a, half_x);
    return gamma_q_continued_fraction(a, half_x);
}

double sidak_significance(double alpha, int n_tests) {
    return 1.0 - std::pow(1.0 - alpha, 1.0 / double(std::max(n_tests, 1)));
}

double integrate_adaptive(const std::function<double(double)>& f, double a, double b,
                          double abs_tol, double rel_tol, int max_depth) {
    return integrate_recursive(f, a, b, abs_tol, rel_tol, max_depth);
}

double integrate_cell(const std::function<double(const vec3&)>& density, double c0, double c1,
                      double p0, double p1) {
    const double width = p1 - p0;
    const auto inner = [&](double phi) {
        return integrate_adaptive(
            [&](double cos_theta) { return density(direction_from(cos_theta, phi)); }, c0, c1,
            kCellAbsTol / width, kCellRelTol, kCellMaxDepth);
    };
    return integrate_adaptive(inner, p0, p1, kCellAbsTol, kCellRelTol, kCellMaxDepth);
}

double integrate_hemisphere(const std::function<double(const vec3&)>& density, int n_cos,
                            int n_phi) {
    double total = 0.0;
    for (int i = 0; i < n_cos; ++i)
        for (int j = 0; j < n_phi; ++j)
            total += integrate_cell(density, double(i) / n_cos, double(i + 1) / n_cos,
                                    kTwoPi * j / n_phi, kTwoPi * (j + 1) / n_phi);
    return total;
}

Chi2Result chi2_test(const std::function<DirectionSample(TestRng&)>& sample,
                     const std::function<double(const vec3&)>& density, const Chi2Config& config) {
    Chi2Result result;
    const int n_cells = config.n_cos * config.n_phi;
    // Cell n_cells holds the failed samples.
    std::vector<double> observed(size_t(n_cells) + 1, 0.0), expected(size_t(n_cells) + 1, 0.0);

    TestRng rng(config.seed);
    for (int k = 0; k < config.n_samples; ++k) {
        const DirectionSample s = sample(rng);
        if (!s.valid) {
            ++result.failed;
            continue;
        }
        if (!(s.wi.z > 0.0f)) {
            ++result.below_horizon;
            continue;
        }
        double phi = std::atan2(double(s.wi.y), double(s.wi.x));
        if (phi < 0.0) phi += kTwoPi;
        const int i = std::min(int(double(s.wi.z) * config.n_cos), config.n_cos - 1);
        const int j = std::min(int(phi / kTwoPi * config.n_phi), config.n_phi - 1);
        observed[size_t(i * config.n_phi + j)] += 1.0;
    }
    observed[size_t(n_cells)] = double(result.failed);

    for (int i = 0; i < config.n_cos; ++i)
        for (int j = 0; j < config.n_phi; ++j) {
            const double mass =
                integrate_cell(density, double(i) / config.n_cos, double(i + 1) / config.n_cos,
                               kTwoPi * j / config.n_phi, kTwoPi * (j + 1) / config.n_phi);
            result.density_mass += mass;
            expected[size_t(i * config.n_phi + j)] = mass * config.n_samples;
        }
    expected[size_t(n_cells)] = std::max(0.0, 1.0 - result.density_mass) * config.n_samples;

    // Pool the cells expected below min_expected, smallest first; once the pool itself reaches
    // min_expected it counts as one cell (as Mitsuba's test does).
    std::vector<size_t> order(expected.size());
    std::iota(order.begin(), order.end(), size_t(0));
    std::sort(order.begin(), order.end(),
              [&](size_t a, size_t b) { return expected[a] < expected[b]; });
    double pooled_observed = 0.0, pooled_expected = 0.0;
    std::vector<std::pair<double, size_t>> contributions;
    for (const size_t c : order) {
        if (expected[c] == 0.0) {
            if (observed[c] > 0.0) result.in_empty_cell += long(observed[c]);
            continue;
        }
        if (expected[c] < config.min_expected ||
            (pooled_expected > 0.0 && pooled_expected < config.min_expected)) {
            pooled_observed += observed[c];
            pooled_expected += expected[c];
            ++result.pooled_cells;
            continue;
        }
        const double diff = observed[c] - expected[c];
        const double term = diff * diff / expected[c];
        result.statistic += term;
        contributions.emplace_back(term, c);
        ++result.dof;
    }
    if (pooled_expected > 0.0) {
        result.statistic += (pooled_observed - pooled_expected) *
                            (pooled_observed - pooled_expected) / pooled_expected;
        ++result.dof;
    }
    result.dof -= 1;  // the counts are constrained to sum to n_samples
    result.p_value = result.dof > 0 ? chi2_upper_tail(result.statistic, result.dof) : 1.0;

    std::sort(contributions.rbegin(), contributions.rend());
    std::ostringstream worst;
    for (size_t k = 0; k < std::min<size_t>(3, contributions.size()); ++k) {
        const size_t c = contributions[k].second;
        if (c == size_t(n_cells))
            worst << "[failed samples";
        else
            worst << "[cos " << (c / size_t(config.n_phi)) << ", phi "
                  << (c % size_t(config.n_phi));
        worst << ": observed " << observed[c] << ", expected " << expected[c] << "] ";
    }
    result.worst_cells = worst.str();
    return result;
}

}  // namespace relief
