// renderer/compare/report.cpp: report.html. Sections: what was compared and the reference's
// convergence check; a summary table per mode; plots of each metric against elevation (mean
// over azimuths), interior and silhouette apart; per camera the renders side by side, a
// slider / flip viewer against the reference, the FLIP heat maps and the silhouette masks;
// and every metric in a table.
#include "renderer/compare/report.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include "renderer/compare/compare.h"
#include "renderer/compare/metrics.h"
#include "renderer/util/atomic_file.h"
#include "renderer/util/error.h"

namespace relief {

namespace fs = std::filesystem;

std::string base64_encode(const std::string& bytes) {
    static const char* kAlphabet =
        "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    out.reserve((bytes.size() + 2) / 3 * 4);
    size_t i = 0;
    for (; i + 2 < bytes.size(); i += 3) {
        const uint32_t v = uint32_t((unsigned char)bytes[i]) << 16 |
                           uint32_t((unsigned char)bytes[i + 1]) << 8 |
                           uint32_t((unsigned char)bytes[i + 2]);
        for (int k = 3; k >= 0; --k) out += kAlphabet[(v >> (6 * k)) & 63];
    }
    const size_t rest = bytes.size() - i;
    if (rest > 0) {
        uint32_t v = uint32_t((unsigned char)bytes[i]) << 16;
        if (rest == 2) v |= uint32_t((unsigned char)bytes[i + 1]) << 8;
        out += kAlphabet[(v >> 18) & 63];
        out += kAlphabet[(v >> 12) & 63];
        out += rest == 2 ? kAlphabet[(v >> 6) & 63] : '=';
        out += '=';
    }
    return out;
}

namespace {

std::string escape(const std::string& s) {
    std::string o;
    for (char c : s) {
        switch (c) {
            case '&':
                o += "&amp;";
                break;
            case '<':
                o += "&lt;";
                break;
            case '>':
                o += "&gt;";
                break;
            case '"':
                o += "&quot;";
                break;
            default:
                o += c;
        }
    }
    return o;
}

std::string number(double v, int digits = 4) {
    if (!std::isfinite(v)) return "-";
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    return buf;
}

std::string data_uri(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    if (!in) throw InputError(file.string() + ": cannot read it for the report");
    std::ostringstream s;
    s << in.rdbuf();
    return "data:image/png;base64," + base64_encode(s.str());
}

/// A distinct colour per mode for the plots (chosen for this project); detail variants
/// ("normal+chiang") take one of further colours by a hash of their name, the same in every run.
const char* mode_colour(const std::string& mode) {
    static const std::map<std::string, const char*> kColours = {
        {"none", "#7f7f7f"},     {"normal", "#1f77b4"}, {"bump", "#2ca02c"},
        {"parallax", "#ff7f0e"}, {"pom", "#d62728"},    {"displacement", "#9467bd"},
    };
    static const char* kVariantColours[] = {"#17becf", "#8c564b", "#e377c2", "#bcbd22", "#393b79",
                                            "#637939", "#e6550d", "#843c39", "#7b4173", "#e7ba52"};
    const auto it = kColours.find(mode);
    if (it != kColours.end()) return it->second;
    uint32_t h = 2166136261u;  // FNV-1a
    for (unsigned char c : mode) h = (h ^ c) * 16777619u;
    return kVariantColours[h % std::size(kVariantColours)];
}

size_t longest_mode_name(const CompareResult& r) {
    size_t n = 0;
    for (const std::string& m : r.modes) n = std::max(n, m.size());
    return n;
}

/// The mean of a metric over the azimuths of each elevation.
std::map<float, double> by_elevation(const CompareResult& r, const std::string& mode,
                                     const std::string& region, const std::string& metric) {
    std::map<float, std::pair<double, int>> acc;
    for (const MetricRow& row : r.rows)
        if (row.mode == mode && row.region == region && row.metric == metric) {
            acc[row.elevation].first += row.value;
            acc[row.elevation].second += 1;
        }
    std::map<float, double> out;
    for (const auto& [e, s] : acc) out[e] = s.first / s.second;
    return out;
}

/// Sentences computed from the metrics: where each technique breaks. Elevations are means
/// over azimuths; "grazing" is the lowest elevation of the sweep.
std::vector<std::string> findings(const CompareResult& r) {
    std::vector<std::string> out;
    std::vector<float> elevations;
    for (const SweepCamera& c : r.cameras)
        if (std::find(elevations.begin(), elevations.end(), c.elevation) == elevations.end())
            elevations.push_back(c.elevation);
    std::sort(elevations.begin(), elevations.end(), std::greater<float>());
    if (elevations.empty() || r.modes.empty()) return out;
    const float top = elevations.front(), low = elevations.back();
    auto at = [&](const std::string& mode, const char* region, const char* metric, float e) {
        const auto m = by_elevation(r, mode, region, metric);
        const auto it = m.find(e);
        return it == m.end() ? std::nan("") : it->second;
    };
    auto deg = [](float e) { return number(e) + "&#176;"; };
    // The best mode inside the object at each end of the sweep.
    for (float e : {top, low}) {
        std::string best;
        double best_v = 1e300;
        for (const std::string& m : r.modes) {
            const double v = at(m, "interior", "flip", e);
            if (std::isfinite(v) && v < best_v) best_v = v, best = m;
        }
        if (best.empty()) continue;
        std::string line = "At " + deg(e) + " the interior is closest to the reference with <b>" +
                           escape(best) + "</b> (FLIP " + number(best_v, 3) + ")";
        std::vector<std::string> others;
        for (const std::string& m : r.modes) {
            const double v = at(m, "interior", "flip", e);
            if (m != best && std::isfinite(v) && best_v > 0.0)
                others.push_back(escape(m) + " " + number(v / best_v, 2) + "&#215;");
        }
        if (!others.empty()) {
            line += "; the others' FLIP is";
            for (size_t i = 0; i < others.size(); ++i) line += (i ? ", " : " ") + others[i];
            line += " of it";
        }
        out.push_back(line + ".");
        if (top == low) break;
    }
    // Where two modes change places (interior relMSE), between neighbouring elevations.
    const double noise = r.reference_check.done ? r.reference_check.seed_relmse : 0.0;
    for (size_t a = 0; a < r.modes.size(); ++a)
        for (size_t b = a + 1; b < r.modes.size(); ++b)
            for (size_t k = 0; k + 1 < elevations.size(); ++k) {
                const float e0 = elevations[k], e1 = elevations[k + 1];
                const double d0 = at(r.modes[a], "interior", "relmse", e0) -
                                  at(r.modes[b], "interior", "relmse", e0);
                const double d1 = at(r.modes[a], "interior", "relmse", e1) -
                                  at(r.modes[b], "interior", "relmse", e1);
                if (!(std::isfinite(d0) && std::isfinite(d1)) || d0 * d1 >= 0.0) continue;
                // Only differences that matter: over 10% of the larger error and over the
                // Monte Carlo noise the reference check measured, at both elevations.
                auto clear = [&](double d, float e) {
                    const double big = std::max(at(r.modes[a], "interior", "relmse", e),
                                                at(r.modes[b], "interior", "relmse", e));
                    return std::abs(d) > std::max(0.1 * big, noise);
                };
                if (!clear(d0, e0) || !clear(d1, e1)) continue;
                const std::string& better_high = d0 < 0.0 ? r.modes[a] : r.modes[b];
                const std::string& better_low = d0 < 0.0 ? r.modes[b] : r.modes[a];
                out.push_back("<b>" + escape(better_high) + "</b> beats " + escape(better_low) +
                              " inside the object at " + deg(e0) + " and above, but not at " +
                              deg(e1) + " and below (interior relMSE).");
            }
    // Each mode's interior error from the top of the sweep to grazing.
    for (const std::string& m : r.modes) {
        const double f0 = at(m, "interior", "flip", top), f1 = at(m, "interior", "flip", low);
        const double n0 = at(m, "interior", "normal_angle", top),
                     n1 = at(m, "interior", "normal_angle", low);
        if (!(std::isfinite(f0) && std::isfinite(f1)) || top == low) continue;
        std::string line = escape(m) + ": interior FLIP " + number(f0, 3) + " at " + deg(top) +
                           ", " + number(f1, 3) + " at " + deg(low);
        if (std::isfinite(n0) && std::isfinite(n1))
            line += "; normal error " + number(n0, 3) + "&#176; to " + number(n1, 3) + "&#176;";
        out.push_back(line + ".");
    }
    // The outline; modes that share one (those that keep the base mesh) share a sentence.
    std::vector<std::pair<std::string, std::string>> outlines;  // numbers, modes
    for (const std::string& m : r.modes) {
        const double i0 = at(m, "silhouette", "iou", top), i1 = at(m, "silhouette", "iou", low);
        const double p1 = at(m, "silhouette", "differing_pixels", low);
        const double d1 = at(m, "silhouette", "max_distance", low);
        if (!(std::isfinite(i0) && std::isfinite(i1))) continue;
        const std::string numbers = "coverage IoU " + number(i0, 4) + " at " + deg(top) +
                                    (top == low ? "" : ", " + number(i1, 4) + " at " + deg(low)) +
                                    " (" + number(p1) + " pixels differ, up to " + number(d1, 3) +
                                    " px from the reference's outline)";
        auto it = std::find_if(outlines.begin(), outlines.end(),
                               [&](const auto& o) { return o.first == numbers; });
        if (it == outlines.end())
            outlines.emplace_back(numbers, escape(m));
        else
            it->second += ", " + escape(m);
    }
    for (const auto& [numbers, modes] : outlines)
        out.push_back("Outline of " + modes + ": " + numbers + ".");
    return out;
}

/// Axis ticks: values and their labels. Linear: multiples of a step of 1, 2 or 5 times a power
/// of ten, about four of them, each label with as many decimals as the step needs (so that no
/// two read the same). Log (lo and hi are exponents): the powers of ten inside, with 2 and 5
/// times them when fewer than three powers fit.
struct Tick {
    double value;  ///< on the axis (the exponent for log axes)
    std::string label;
};
std::vector<Tick> axis_ticks(double lo, double hi, bool log_scale) {
    std::vector<Tick> ticks;
    char buf[48];
    if (log_scale) {
        for (int k = int(std::ceil(lo)); k <= int(std::floor(hi)); ++k) {
            std::snprintf(buf, sizeof buf, "%g", std::pow(10.0, k));
            ticks.push_back({double(k), buf});
        }
        if (ticks.size() < 3) {
            ticks.clear();
            for (int k = int(std::floor(lo)); k <= int(std::ceil(hi)); ++k)
                for (double f : {1.0, 2.0, 5.0}) {
                    const double t = std::log10(f) + k;
                    if (t < lo || t > hi) continue;
                    std::snprintf(buf, sizeof buf, "%g", f * std::pow(10.0, k));
                    ticks.push_back({t, buf});
                }
        }
        return ticks;
    }
    const double raw = (hi - lo) / 4.0, mag = std::pow(10.0, std::floor(std::log10(raw)));
    const double step = raw / mag < 1.5   ? mag
                        : raw / mag < 3.5 ? 2 * mag
                        : raw / mag < 7.5 ? 5 * mag
                                          : 10 * mag;
    const int decimals = std::max(0, -int(std::floor(std::log10(step) + 1e-9)));
    for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step) {
        const double shown = std::abs(v) < 1e-9 * step ? 0.0 : v;
        if (std::abs(shown) >= 1e5 || (shown != 0.0 && std::abs(shown) < 1e-4))
            std::snprintf(buf, sizeof buf, "%.2g", shown);
        else
            std::snprintf(buf, sizeof buf, "%.*f", decimals, shown);
        ticks.push_back({v, buf});
    }
    return ticks;
}

/// Point markers, so that modes with the same values stay distinguishable: a circle, then a
/// square, a diamond and a triangle for the second, third and fourth mode on the same values.
std::string marker(int shape, double x, double y, const char* colour, bool hollow,
                   const std::string& title) {
    std::ostringstream s;
    const std::string paint = hollow ? std::string("fill=\"#fff\" stroke=\"") + colour + "\""
                                     : std::string("fill=\"") + colour + "\"";
    switch (shape % 4) {
        case 0:
            s << "<circle cx=\"" << x << "\" cy=\"" << y << "\" r=\"3\" ";
            break;
        case 1:
            s << "<rect x=\"" << x - 3 << "\" y=\"" << y - 3 << "\" width=\"6\" height=\"6\" ";
            break;
        case 2:
            s << "<polygon points=\"" << x << "," << y - 4 << " " << x + 4 << "," << y << " " << x
              << "," << y + 4 << " " << x - 4 << "," << y << "\" ";
            break;
        default:
            s << "<polygon points=\"" << x << "," << y - 4 << " " << x + 4 << "," << y + 3 << " "
              << x - 4 << "," << y + 3 << "\" ";
    }
    s << paint << "><title>" << title << "</title>"
      << (shape % 4 == 0   ? "</circle>"
          : shape % 4 == 1 ? "</rect>"
                           : "</polygon>");
    return s.str();
}

/// An SVG line plot of one metric against elevation, one line per mode. Elevation runs from
/// the top view on the left to grazing on the right.
std::string plot(const CompareResult& r, const std::string& region, const std::string& metric,
                 const std::string& title, bool log_scale) {
    // The legend sits in rows of three between the title and the frame.
    const int legend_rows = (int(r.modes.size()) + 2) / 3;
    const int W = 420, L = 58, R = 12, T = 24 + 14 * legend_rows, B = 42, H = T + 200 + B;
    std::vector<float> elevations;
    for (const SweepCamera& c : r.cameras)
        if (std::find(elevations.begin(), elevations.end(), c.elevation) == elevations.end())
            elevations.push_back(c.elevation);
    std::sort(elevations.begin(), elevations.end());
    double lo = 1e300, hi = -1e300;
    std::map<std::string, std::map<float, double>> series;
    for (const std::string& m : r.modes) {
        series[m] = by_elevation(r, m, region, metric);
        for (const auto& [e, v] : series[m]) {
            if (!std::isfinite(v) || (log_scale && v <= 0.0)) continue;
            lo = std::min(lo, v);
            hi = std::max(hi, v);
        }
    }
    // relMSE has a noise floor: the reference's own relMSE against a render with another seed
    // (the reference check). Differences below it are Monte Carlo noise, not the technique's;
    // the band shows it and values inside it are drawn hollow.
    const double noise =
        metric == "relmse" && r.reference_check.done ? r.reference_check.seed_relmse : std::nan("");
    if (std::isfinite(noise) && noise > 0.0 && hi >= lo) lo = std::min(lo, 0.5 * noise);
    std::ostringstream s;
    s << "<svg class=\"plot\" viewBox=\"0 0 " << W << " " << H << "\" width=\"" << W
      << "\" height=\"" << H << "\" role=\"img\"><title>" << escape(title) << "</title>";
    s << "<text x=\"" << W / 2 << "\" y=\"16\" text-anchor=\"middle\" class=\"pt\">"
      << escape(title) << "</text>";
    if (!(hi >= lo)) {
        s << "<text x=\"" << W / 2 << "\" y=\"" << H / 2
          << "\" text-anchor=\"middle\">no data</text></svg>";
        return s.str();
    }
    if (log_scale) {
        lo = std::log10(lo);
        hi = std::log10(hi);
    }
    if (hi - lo < 1e-12) {
        hi += 0.5;
        lo -= 0.5;
    } else {
        const double pad = 0.06 * (hi - lo);
        hi += pad;
        lo -= log_scale ? pad : std::min(pad, std::max(lo, 0.0));
    }
    const float e_max = elevations.back(), e_min = elevations.front();
    auto px = [&](float e) {
        return e_max > e_min ? L + (W - L - R) * double(e_max - e) / double(e_max - e_min)
                             : L + (W - L - R) / 2.0;
    };
    auto py = [&](double v) {
        const double t = ((log_scale ? std::log10(v) : v) - lo) / (hi - lo);
        return T + (H - T - B) * (1.0 - t);
    };
    // Axes, ticks and labels.
    s << "<rect x=\"" << L << "\" y=\"" << T << "\" width=\"" << W - L - R << "\" height=\""
      << H - T - B << "\" class=\"frame\"/>";
    for (float e : elevations)
        s << "<line x1=\"" << px(e) << "\" x2=\"" << px(e) << "\" y1=\"" << H - B << "\" y2=\""
          << H - B + 4 << "\" class=\"tick\"/><text x=\"" << px(e) << "\" y=\"" << H - B + 16
          << "\" text-anchor=\"middle\">" << number(e) << "&#176;</text>";
    s << "<text x=\"" << (L + W - R) / 2 << "\" y=\"" << H - 6
      << "\" text-anchor=\"middle\">camera elevation (grazing &#8594;)</text>";
    for (const Tick& t : axis_ticks(lo, hi, log_scale)) {
        const double y = T + (H - T - B) * (1.0 - (t.value - lo) / (hi - lo));
        s << "<line x1=\"" << L << "\" x2=\"" << W - R << "\" y1=\"" << y << "\" y2=\"" << y
          << "\" class=\"grid\"/><text x=\"" << L - 4 << "\" y=\"" << y + 4
          << "\" text-anchor=\"end\">" << t.label << "</text>";
    }
    if (std::isfinite(noise) && noise > 0.0) {
        const double y = std::clamp(py(noise), double(T), double(H - B));
        s << "<rect x=\"" << L << "\" y=\"" << y << "\" width=\"" << W - L - R << "\" height=\""
          << (H - B) - y << "\" class=\"noise\"><title>reference noise: relMSE " << number(noise)
          << " between two seeds of the reference; values inside are noise</title></rect>"
          << "<text x=\"" << W - R - 4 << "\" y=\"" << H - B - 4
          << "\" text-anchor=\"end\" class=\"noiselabel\">reference noise</text>";
    }
    // One polyline per mode, with its points and a legend entry.
    // Modes whose values equal an earlier mode's everywhere (e.g. normal and bump on the same
    // height) would hide each other: each gets the next marker, a dashed line and "= that mode"
    // in the legend.
    const auto same_values = [&](const std::string& a, const std::string& b) {
        const auto &sa = series[a], &sb = series[b];
        if (sa.size() != sb.size() || sa.empty()) return false;
        for (const auto& [e, v] : sa) {
            const auto it = sb.find(e);
            if (it == sb.end() || !(std::abs(it->second - v) <= 1e-9 * std::abs(v))) return false;
        }
        return true;
    };
    int legend = 0;
    for (size_t mi = 0; mi < r.modes.size(); ++mi) {
        const std::string& m = r.modes[mi];
        int shape = 0;
        std::string same_as;
        for (size_t k = 0; k < mi; ++k)
            if (same_values(m, r.modes[k])) {
                if (same_as.empty()) same_as = r.modes[k];
                ++shape;
            }
        std::ostringstream pts;
        for (const auto& [e, v] : series[m])
            if (std::isfinite(v) && (!log_scale || v > 0.0)) pts << px(e) << "," << py(v) << " ";
        if (pts.str().empty()) continue;
        s << "<polyline fill=\"none\" stroke=\"" << mode_colour(m) << "\" stroke-width=\"2\""
          << (shape ? " stroke-dasharray=\"5 4\"" : "") << " points=\"" << pts.str() << "\"><title>"
          << escape(m) << "</title></polyline>";
        for (const auto& [e, v] : series[m])
            if (std::isfinite(v) && (!log_scale || v > 0.0))
                s << marker(shape, px(e), py(v), mode_colour(m), std::isfinite(noise) && v <= noise,
                            escape(m) + " at " + number(e) + "&#176;: " + number(v) +
                                (std::isfinite(noise) && v <= noise ? " (within the noise)" : ""));
        // Three legend columns, or two when a name (a detail variant) is long.
        const int columns = longest_mode_name(r) > 12 ? 2 : 3;
        const int lx = L + (legend % columns) * (330 / columns), ly = 34 + (legend / columns) * 14;
        s << "<rect x=\"" << lx << "\" y=\"" << ly - 8 << "\" width=\"10\" height=\"10\" fill=\""
          << mode_colour(m) << "\"/><text x=\"" << lx + 14 << "\" y=\"" << ly + 1 << "\">"
          << escape(m) << (same_as.empty() ? "" : " (= " + escape(same_as) + ")") << "</text>";
        ++legend;
    }
    s << "</svg>";
    return s.str();
}

/// An SVG scatter of each mode's mean render time against its mean error (all cameras), with
/// the reference's render time as a vertical line: what each technique costs for what it buys.
std::string cost_plot(const CompareResult& r, const std::string& region, const std::string& metric,
                      const std::string& title) {
    const int W = 420, H = 280, L = 58, R = 16, T = 26, B = 42;
    struct Point {
        std::string mode;
        double cost, error;
    };
    std::vector<Point> pts;
    double c_hi = 0.0, e_hi = 0.0;
    for (const std::string& m : r.modes) {
        const double c = r.mean(m, "all", "render_seconds") + r.mean(m, "all", "build_seconds"),
                     e = r.mean(m, region, metric);
        if (!std::isfinite(c) || !std::isfinite(e)) continue;
        pts.push_back({m, c, e});
        c_hi = std::max(c_hi, c);
        e_hi = std::max(e_hi, e);
    }
    const double ref_cost = r.mean(r.options.reference, "all", "render_seconds") +
                            r.mean(r.options.reference, "all", "build_seconds");
    if (std::isfinite(ref_cost)) c_hi = std::max(c_hi, ref_cost);
    std::ostringstream s;
    s << "<svg class=\"plot\" viewBox=\"0 0 " << W << " " << H << "\" width=\"" << W
      << "\" height=\"" << H << "\" role=\"img\"><title>" << escape(title) << "</title>"
      << "<text x=\"" << W / 2 << "\" y=\"16\" text-anchor=\"middle\" class=\"pt\">"
      << escape(title) << "</text>";
    if (pts.empty() || !(c_hi > 0.0) || !(e_hi > 0.0)) return s.str() + "</svg>";
    c_hi *= 1.1;
    e_hi *= 1.1;
    auto px = [&](double c) { return L + (W - L - R) * c / c_hi; };
    auto py = [&](double e) { return T + (H - T - B) * (1.0 - e / e_hi); };
    s << "<rect x=\"" << L << "\" y=\"" << T << "\" width=\"" << W - L - R << "\" height=\""
      << H - T - B << "\" class=\"frame\"/>";
    for (const Tick& t : axis_ticks(0.0, c_hi, false))
        s << "<text x=\"" << px(t.value) << "\" y=\"" << H - B + 16 << "\" text-anchor=\"middle\">"
          << t.label << "</text>";
    for (const Tick& t : axis_ticks(0.0, e_hi, false))
        s << "<line x1=\"" << L << "\" x2=\"" << W - R << "\" y1=\"" << py(t.value) << "\" y2=\""
          << py(t.value) << "\" class=\"grid\"/><text x=\"" << L - 4 << "\" y=\"" << py(t.value) + 4
          << "\" text-anchor=\"end\">" << t.label << "</text>";
    s << "<text x=\"" << (L + W - R) / 2 << "\" y=\"" << H - 6
      << "\" text-anchor=\"middle\">mean seconds per image: geometry + render</text>";
    if (std::isfinite(ref_cost))
        s << "<line x1=\"" << px(ref_cost) << "\" x2=\"" << px(ref_cost) << "\" y1=\"" << T
          << "\" y2=\"" << H - B << "\" stroke=\"" << mode_colour(r.options.reference)
          << "\" stroke-dasharray=\"4 3\"/><text x=\"" << px(ref_cost) - 4 << "\" y=\"" << T + 12
          << "\" text-anchor=\"end\">" << escape(r.reference_label()) << "</text>";
    // Modes drawn within 3 px of each other (e.g. normal and bump on procedural heights) share
    // one point and one label.
    std::vector<Point> merged;
    for (const Point& p : pts) {
        auto it = std::find_if(merged.begin(), merged.end(), [&](const Point& q) {
            return std::abs(px(q.cost) - px(p.cost)) < 3.0 &&
                   std::abs(py(q.error) - py(p.error)) < 3.0;
        });
        if (it == merged.end())
            merged.push_back(p);
        else
            it->mode += ", " + p.mode;
    }
    // Labels go right of their point, or left of it near the right edge, moved up or down
    // a line at a time until they overlap no label placed before (about 6 px per character).
    struct Box {
        double x0, y0, x1, y1;
    };
    std::vector<Box> placed;
    for (const Point& p : merged) {
        const double cx = px(p.cost), cy = py(p.error), width = 6.0 * double(p.mode.size());
        const bool left = cx + 7 + width > W - 2;
        const double x0 = left ? cx - 7 - width : cx + 7;
        double y = cy + 4;
        for (int k = 0; k < 12; ++k) {
            const double trial = cy + 4 + (k % 2 ? -1 : 1) * 12.0 * double((k + 1) / 2);
            const bool clash = std::any_of(placed.begin(), placed.end(), [&](const Box& b) {
                return x0 < b.x1 && x0 + width > b.x0 && trial - 10 < b.y1 && trial > b.y0;
            });
            if (!clash) {
                y = trial;
                break;
            }
        }
        placed.push_back({x0, y - 10, x0 + width, y});
        s << "<circle cx=\"" << cx << "\" cy=\"" << cy << "\" r=\"5\" fill=\""
          << mode_colour(p.mode.substr(0, p.mode.find(','))) << "\"><title>" << escape(p.mode)
          << ": " << number(p.cost, 3) << " s, " << number(p.error, 4) << "</title></circle>";
        if (std::abs(y - (cy + 4)) > 1.0)  // a leader from the moved label to its point
            s << "<line x1=\"" << cx << "\" y1=\"" << cy << "\" x2=\"" << (left ? x0 + width : x0)
              << "\" y2=\"" << y - 4 << "\" class=\"grid\" stroke=\"#999\"/>";
        s << "<text x=\"" << x0 << "\" y=\"" << y << "\">" << escape(p.mode) << "</text>";
    }
    return s.str() + "</svg>";
}

const char* kStyle = R"(
body { font: 14px/1.45 system-ui, sans-serif; margin: 24px; color: #1d1d1f; background: #fafafa; }
h1 { font-size: 22px; } h2 { font-size: 18px; margin-top: 32px; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: 8px 0; }
td, th { border: 1px solid #d0d0d0; padding: 3px 8px; text-align: right; }
th { background: #eee; } td.l, th.l { text-align: left; }
.ok { color: #17692b; } .bad { color: #b00020; font-weight: bold; }
.row { display: flex; flex-wrap: wrap; gap: 10px; align-items: flex-start; }
figure { margin: 0; } figcaption { font-size: 12px; text-align: center; max-width: 256px; }
figure img { display: block; image-rendering: pixelated; width: 100%; height: auto; }
.cams { display: grid; gap: 10px; align-items: start; margin-bottom: 10px; }
svg.plot { background: #fff; border: 1px solid #ddd; font-size: 11px; }
svg .frame { fill: none; stroke: #888; } svg .grid { stroke: #eee; } svg .tick { stroke: #888; }
svg .pt { font-size: 13px; font-weight: bold; }
svg .noise { fill: #f2e3b3; opacity: .55; } svg .noiselabel { fill: #8a6d1a; font-size: 10px; }
.zoombox { overflow: auto; max-width: 92vw; }
.viewer { position: relative; display: block; cursor: ew-resize; }
.viewer img { display: block; image-rendering: pixelated; width: 100%; height: auto; }
.viewer img.over { position: absolute; left: 0; top: 0; }
.viewer .tag { position: absolute; top: 4px; font-size: 12px; background: rgba(0,0,0,.55);
               color: #fff; padding: 1px 5px; }
.legend span { display: inline-block; width: 12px; height: 12px; margin: 0 4px 0 12px;
               vertical-align: middle; }
)";

// The viewer: a slider (or the mouse) reveals the mode over the reference; "flip" alternates
// them twice a second. On load the script checks that every image decoded and records the
// outcome in body[data-status], which the browser test reads.
const char* kScript = R"(
function setupViewer(v) {
  const over = v.querySelector('img.over'), slider = v.parentNode.parentNode.querySelector('input[type=range]');
  const box = v.parentNode.parentNode;
  const select = box.querySelector('select.mode'), flip = box.querySelector('button');
  const zoom = box.querySelector('select.zoom'), base = v.querySelector('img.base');
  const tag = v.querySelector('.tag.right');
  v.querySelector('img.base').src = document.getElementById(v.dataset.ref).src;
  function show(p) { over.style.clipPath = 'inset(0 0 0 ' + p + '%)'; }
  function pick() {
    over.src = document.getElementById(select.value).src;
    tag.textContent = select.options[select.selectedIndex].text;
  }
  slider.addEventListener('input', () => show(slider.value));
  v.addEventListener('mousemove', e => {
    const r = v.getBoundingClientRect();
    slider.value = Math.round(100 * (e.clientX - r.left) / r.width); show(slider.value);
  });
  select.addEventListener('change', pick);
  // Zoom: the images' own pixels at 1x, 2x or 4x (scrolling inside the box), or fit the column.
  zoom.addEventListener('change', () => {
    v.style.width = zoom.value === 'fit' ? '' : (base.naturalWidth * Number(zoom.value)) + 'px';
  });
  let timer = null;
  flip.addEventListener('click', () => {
    if (timer) { clearInterval(timer); timer = null; show(slider.value); flip.textContent = 'flip'; return; }
    let on = false; flip.textContent = 'stop';
    timer = setInterval(() => { on = !on; show(on ? 0 : 100); }, 500);
  });
  pick(); show(slider.value);
}
document.querySelectorAll('.viewer').forEach(setupViewer);
window.addEventListener('load', () => {
  const images = Array.from(document.images);
  const broken = images.filter(i => !i.complete || i.naturalWidth === 0);
  document.body.dataset.status = broken.length === 0 ? 'ok ' + images.length + ' images'
                                                     : 'broken ' + broken.length + ' images';
});
)";

}  // namespace

void write_report(const CompareResult& r, const std::string& path) {
    const fs::path dir = fs::path(path).parent_path();
    std::ostringstream h;
    h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
      << "<title>Relief comparison: " << escape(fs::path(r.scene_source).filename().string())
      << "</title><style>" << kStyle << "</style></head><body data-status=\"loading\">\n";
    h << "<h1>Relief comparison: " << escape(r.scene_source) << "</h1>\n";
    h << "<p>Modes <b>";
    for (size_t i = 0; i < r.modes.size(); ++i) h << (i ? ", " : "") << escape(r.modes[i]);
    h << "</b> against the reference <b>" << escape(r.reference_label()) << "</b>, "
      << r.cameras.size() << " cameras orbiting the scene camera's target; " << r.width << "&#215;"
      << r.height << " pixels, " << r.spp << " samples per pixel, seed " << r.seed
      << ", the same for every mode. Made in " << number(r.seconds, 3) << " s (" << r.rendered
      << " renders made now, " << r.resumed << " kept from an earlier run).</p>\n";
    h << "<p>Regions: <i>all</i> pixels; <i>interior</i>: covered in both images and more than "
      << number(r.options.band_width) << " px from either outline; <i>silhouette</i>: within "
      << number(r.options.band_width)
      << " px of either outline (coverage thresholded at 0.5). Metrics: RMSE and relMSE "
         "(&#949; = "
      << number(kCompareRelMseEpsilon)
      << ") on linear radiance; PSNR (peak 1), SSIM and FLIP on the display image (exposure "
      << number(r.exposure)
      << " stops, clamped; sRGB for PSNR and SSIM); HDR-FLIP on linear radiance; "
         "normal_angle: mean angle in degrees between the shading normals where both images "
         "cover the pixel; silhouette: coverage IoU, pixels whose coverage differs, and the "
         "largest and mean distance in pixels between the two outlines.</p>\n";

    // The reference check.
    h << "<h2>Reference</h2><table><tr><th class=\"l\">camera</th><th class=\"l\">check</th>"
         "<th class=\"l\">geometry</th></tr>\n";
    bool all_converged = true;
    for (const CompareUnit& u : r.units) {
        if (u.mode != r.options.reference) continue;
        all_converged = all_converged && u.converged;
        h << "<tr><td class=\"l\">" << escape(u.camera.name) << "</td><td class=\"l "
          << (u.converged ? "ok" : "bad") << "\">" << escape(u.convergence)
          << "</td><td class=\"l\">" << escape(u.displacement.substr(0, u.displacement.find(';')))
          << "</td></tr>\n";
    }
    h << "</table>\n";
    const ReferenceCheck& check = r.reference_check;
    if (check.done) {
        all_converged = all_converged && check.converged;
        h << "<p>Measured: <span class=\"" << (check.converged ? "ok" : "bad") << "\">"
          << escape(check.summary()) << "</span>.</p>\n";
    }
    h << "<p class=\"" << (all_converged ? "ok" : "bad") << "\">"
      << (all_converged ? "The reference is converged at every camera."
                        : "The reference is not converged everywhere: its errors count against "
                          "every mode.")
      << "</p>\n";

    // Summary per mode.
    // The columns: region and metric; the labels come from the metric table (metrics.h).
    struct Column {
        const char* region;
        const char* metric;
        std::string label;
    };
    const auto column = [](const char* region, const char* metric) {
        const MetricInfo* m = find_compare_metric(metric);
        std::string label = m ? m->label : metric;
        if (m && m->scope == MetricScope::Regions) label = std::string(region) + " " + label;
        return Column{region, metric, label};
    };
    const Column kColumns[] = {
        column("interior", "relmse"),         column("interior", "flip"),
        column("interior", "ssim"),           column("interior", "normal_angle"),
        column("silhouette", "flip"),         column("silhouette", "iou"),
        column("silhouette", "max_distance"), column("all", "render_seconds"),
    };
    h << "<h2>Findings</h2><ul>\n";
    for (const std::string& f : findings(r)) h << "<li>" << f << "</li>\n";
    h << "</ul>\n";
    h << "<h2>Summary (mean over cameras)</h2><table><tr><th class=\"l\">mode</th>";
    for (const Column& c : kColumns) h << "<th>" << c.label << "</th>";
    h << "</tr>\n";
    for (const std::string& m : r.modes) {
        h << "<tr><td class=\"l\"><span style=\"color:" << mode_colour(m) << "\">&#9632;</span> "
          << escape(m) << "</td>";
        for (const Column& c : kColumns)
            h << "<td>" << number(r.mean(m, c.region, c.metric)) << "</td>";
        h << "</tr>\n";
    }
    h << "<tr><td class=\"l\">" << escape(r.reference_label()) << " (reference)</td>";
    for (const Column& c : kColumns) {
        const double v = r.mean(r.options.reference, c.region, c.metric);
        h << "<td>" << (std::isfinite(v) ? number(v) : "") << "</td>";
    }
    h << "</tr></table>\n";

    // Plots.
    h << "<h2>Error against camera elevation</h2><div class=\"row\">\n";
    h << plot(r, "interior", "relmse", "interior relMSE (log)", true)
      << plot(r, "interior", "flip", "interior FLIP", false)
      << plot(r, "interior", "normal_angle", "interior normal error (degrees)", false)
      << plot(r, "silhouette", "flip", "silhouette FLIP", false)
      << plot(r, "silhouette", "iou", "coverage IoU (1 = same outline)", false)
      << plot(r, "silhouette", "max_distance", "largest outline distance (px)", false)
      << "</div>\n";
    h << "<h2>Cost against error</h2><p>Mean over cameras of the time per image: geometry "
         "(tessellation and BVH build) plus rendering; the dashed line is the reference's.</p>"
         "<div class=\"row\">\n"
      << cost_plot(r, "interior", "flip", "interior FLIP against time per image")
      << cost_plot(r, "silhouette", "flip", "silhouette FLIP against time per image") << "</div>\n";

    // Per camera.
    h << "<h2>Cameras</h2><p class=\"legend\">Silhouette masks:<span style=\"background:#6e6e6e\">"
         "</span>covered in both<span style=\"background:#b4b4b4\"></span>covered in both, in "
         "the band<span style=\"background:#e62828\"></span>only the reference<span "
         "style=\"background:#28dce6\"></span>only the mode<span style=\"background:#5a500a\">"
         "</span>band over background. Heat maps: FLIP, 0 (black) to 1 (pale yellow).</p>\n";
    int id = 0;
    for (const SweepCamera& cam : r.cameras) {
        h << "<h3 id=\"" << escape(cam.name) << "\">" << escape(cam.name) << ": elevation "
          << number(cam.elevation) << "&#176;, azimuth offset " << number(cam.azimuth)
          << "&#176;</h3>\n";
        const CompareUnit* ref = r.unit(r.options.reference, cam.name);
        const std::string ref_id = "img" + std::to_string(id++);
        std::vector<std::pair<std::string, std::string>> mode_ids;
        // One column per image (the reference and every mode), each at most the image's width.
        char grid[160];
        std::snprintf(grid, sizeof grid,
                      "<div class=\"cams\" style=\"grid-template-columns: repeat(%zu, "
                      "minmax(0, %dpx))\">",
                      r.modes.size() + 1, r.width);
        h << grid << "<figure><img id=\"" << ref_id << "\" alt=\"reference\" src=\""
          << data_uri(dir / ref->png) << "\"><figcaption>" << escape(r.reference_label())
          << " (reference)</figcaption></figure>\n";
        for (const std::string& m : r.modes) {
            const CompareUnit* u = r.unit(m, cam.name);
            const std::string mid = "img" + std::to_string(id++);
            mode_ids.emplace_back(m, mid);
            h << "<figure><img id=\"" << mid << "\" alt=\"" << escape(m) << "\" src=\""
              << data_uri(dir / u->png) << "\"><figcaption>" << escape(m) << ": FLIP "
              << number(r.value(m, cam.name, "all", "flip").value_or(NAN), 3)
              << ", interior relMSE "
              << number(r.value(m, cam.name, "interior", "relmse").value_or(NAN), 3)
              << "</figcaption></figure>\n";
        }
        h << "</div>\n" << grid;
        // The viewer starts with the last mode before the reference (usually POM).
        h << "<div><div class=\"zoombox\"><div class=\"viewer\" data-ref=\"" << ref_id
          << "\"><img class=\"base\" alt=\"reference\"><img class=\"over\" alt=\"mode\"><span "
             "class=\"tag\" style=\"left:4px\">"
          << escape(r.reference_label())
          << "</span><span class=\"tag right\" style=\"right:4px\"></span></div></div><br>"
          << "<input type=\"range\" min=\"0\" max=\"100\" value=\"50\" aria-label=\"split\"> "
          << "<select class=\"mode\" aria-label=\"mode\">";
        for (size_t k = 0; k < mode_ids.size(); ++k)
            h << "<option value=\"" << mode_ids[k].second << "\""
              << (k + 1 == mode_ids.size() ? " selected" : "") << ">" << escape(mode_ids[k].first)
              << "</option>";
        h << "</select> <button type=\"button\">flip</button> <select class=\"zoom\" "
             "aria-label=\"zoom\"><option value=\"fit\">fit</option><option value=\"1\">1:1"
             "</option><option value=\"2\">2x</option><option value=\"4\">4x</option>"
             "</select></div>\n";
        for (const std::string& m : r.modes) {
            const CompareUnit* u = r.unit(m, cam.name);
            h << "<figure><img alt=\"FLIP of " << escape(m) << "\" src=\""
              << data_uri(dir / u->heatmap) << "\"><figcaption>" << escape(m)
              << " FLIP</figcaption></figure>";
        }
        h << "</div>\n" << grid << "<div></div>";
        for (const std::string& m : r.modes) {
            const CompareUnit* u = r.unit(m, cam.name);
            h << "<figure><img alt=\"silhouettes of " << escape(m) << "\" src=\""
              << data_uri(dir / u->silhouette) << "\"><figcaption>" << escape(m) << ": IoU "
              << number(r.value(m, cam.name, "silhouette", "iou").value_or(NAN), 4) << ", "
              << number(r.value(m, cam.name, "silhouette", "differing_pixels").value_or(NAN))
              << " px differ, outline distance "
              << number(r.value(m, cam.name, "silhouette", "max_distance").value_or(NAN), 3)
              << " px</figcaption></figure>";
        }
        h << "</div>\n";
    }

    // Everything.
    h << "<h2>All metrics</h2><details><summary>" << r.rows.size()
      << " rows (also in metrics.csv and metrics.json)</summary><table><tr><th class=\"l\">mode"
         "</th><th class=\"l\">camera</th><th>elevation</th><th>azimuth</th><th class=\"l\">"
         "region</th><th class=\"l\">metric</th><th>value</th></tr>\n";
    for (const MetricRow& m : r.rows)
        h << "<tr><td class=\"l\">" << escape(m.mode) << "</td><td class=\"l\">" << escape(m.camera)
          << "</td><td>" << number(m.elevation) << "</td><td>" << number(m.azimuth)
          << "</td><td class=\"l\">" << m.region << "</td><td class=\"l\">" << m.metric
          << "</td><td>" << number(m.value, 6) << "</td></tr>\n";
    h << "</table></details>\n<script>" << kScript << "</script>\n</body></html>\n";

    write_text_atomically(path, h.str());
}

}  // namespace relief
