// tools/cmd_diff.cpp: `relief diff TEST REFERENCE` - metrics, error image, threshold.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "renderer/compare/flip.h"
#include "renderer/compare/pictures.h"
#include "renderer/compare/ssim.h"
#include "renderer/film/film.h"
#include "renderer/film/image_diff.h"
#include "renderer/util/error.h"
#include "tools/commands.h"

namespace relief::tools {

namespace {

/// A heat map (black-red-yellow-white) of the largest channel error, scaled so that `scale`
/// maps to white. Written as PNG.
void write_heatmap_png(const std::string& path, int w, int h, size_t nc,
                       const std::vector<float>& err, double scale) {
    std::vector<unsigned char> rgb(size_t(w) * h * 3);
    for (size_t p = 0; p < size_t(w) * h; ++p) {
        float e = 0.0f;
        for (size_t c = 0; c < nc; ++c) e = std::max(e, err[p * nc + c]);
        const float t = scale > 0.0 ? std::clamp(float(e / scale), 0.0f, 1.0f) : 0.0f;
        const float r = std::clamp(3.0f * t, 0.0f, 1.0f),
                    g = std::clamp(3.0f * t - 1.0f, 0.0f, 1.0f),
                    b = std::clamp(3.0f * t - 2.0f, 0.0f, 1.0f);
        rgb[p * 3 + 0] = (unsigned char)std::lround(r * 255);
        rgb[p * 3 + 1] = (unsigned char)std::lround(g * 255);
        rgb[p * 3 + 2] = (unsigned char)std::lround(b * 255);
    }
    write_rgb8_image(path, w, h, rgb.data());
}

/// The R, G, B channels of an image (FLIP and SSIM need colour).
FloatImage rgb_of(const ImageData& image) {
    FloatImage out(image.width, image.height, 3);
    const size_t n = image.channels.size();
    int index[3];
    for (int c = 0; c < 3; ++c)
        index[c] =
            int(std::find(image.channels.begin(), image.channels.end(), std::string(1, "RGB"[c])) -
                image.channels.begin());
    for (size_t p = 0; p < out.pixels(); ++p)
        for (int c = 0; c < 3; ++c) out.data[p * 3 + c] = image.pixels[p * n + size_t(index[c])];
    return out;
}

double mean_of(const FloatImage& image) {
    double sum = 0.0;
    for (float e : image.data) sum += e;
    return image.data.empty() ? 0.0 : sum / double(image.data.size());
}

/// Mean HDR-FLIP and mean SSIM (of the sRGB-encoded images, as relief compare measures them) of
/// the R, G, B channels of two images, or NaNs when the comparison is not of exactly those
/// channels.
struct ColourMetrics {
    double flip = std::nan(""), ssim = std::nan("");
};
ColourMetrics colour_metrics(const ImageData& test, const ImageData& reference,
                             const std::vector<std::string>& channels) {
    ColourMetrics m;
    if (channels != std::vector<std::string>{"R", "G", "B"}) return m;
    const FloatImage r = rgb_of(reference), t = rgb_of(test);
    m.flip = mean_of(flip_hdr(r, t));
    m.ssim = mean_of(ssim_map(display_srgb(r, 0.0f), display_srgb(t, 0.0f)));
    return m;
}

/// Angles between two tangent-space normal maps (RGB = 0.5 n + 0.5), in degrees, over the pixels
/// that `mask` (optional: its first channel at least 0.999, eroded by `erode` pixels) keeps.
struct AngleStats {
    size_t pixels = 0;
    double mean = 0, median = 0, p95 = 0, p99 = 0, max = 0;
};

AngleStats normal_map_angles(const ImageData& test, const ImageData& reference,
                             const std::string& mask_path, int erode) {
    const auto channel = [](const ImageData& image, const char* name) {
        const auto it = std::find(image.channels.begin(), image.channels.end(), name);
        if (it == image.channels.end())
            throw InputError(image.path + ": a normal map needs channels R, G and B");
        return size_t(it - image.channels.begin());
    };
    const size_t w = size_t(test.width), h = size_t(test.height);
    std::vector<uint8_t> keep(w * h, 1);
    if (!mask_path.empty()) {
        const ImageData mask = read_image(mask_path);
        if (mask.width != test.width || mask.height != test.height)
            throw InputError(mask_path + ": the mask's size differs from the images'");
        const size_t n = mask.channels.size();
        for (size_t i = 0; i < w * h; ++i) keep[i] = mask.pixels[i * n] >= 0.999f;
        for (int ring = 0; ring < erode; ++ring) {
            std::vector<uint8_t> next = keep;
            for (size_t y = 0; y < h; ++y)
                for (size_t x = 0; x < w; ++x) {
                    const size_t i = y * w + x;
                    if (!keep[i]) continue;
                    next[i] = x > 0 && x + 1 < w && y > 0 && y + 1 < h && keep[i - 1] &&
                              keep[i + 1] && keep[i - w] && keep[i + w];
                }
            keep.swap(next);
        }
    }
    size_t c_test[3], c_ref[3];
    for (int c = 0; c < 3; ++c) {
        const char name[2] = {"RGB"[c], 0};
        c_test[c] = channel(test, name);
        c_ref[c] = channel(reference, name);
    }
    std::vector<double> angles;
    const size_t nt = test.channels.size(), nr = reference.channels.size();
    for (size_t i = 0; i < w * h; ++i) {
        if (!keep[i]) continue;
        // In double: float rounding alone puts identical unit vectors 0.03 degrees apart.
        glm::dvec3 a, b;
        for (int c = 0; c < 3; ++c) {
            a[c] = 2.0 * double(test.pixels[i * nt + c_test[c]]) - 1.0;
            b[c] = 2.0 * double(reference.pixels[i * nr + c_ref[c]]) - 1.0;
        }
        const double la = glm::length(a), lb = glm::length(b);
        if (!(la > 0.0 && lb > 0.0)) continue;
        const double d = std::clamp(glm::dot(a, b) / (la * lb), -1.0, 1.0);
        angles.push_back(std::acos(d) * 180.0 / 3.14159265358979323846);
    }
    AngleStats s;
    s.pixels = angles.size();
    if (angles.empty()) return s;
    std::sort(angles.begin(), angles.end());
    for (double a : angles) s.mean += a;
    s.mean /= double(angles.size());
    const auto at = [&](double q) { return angles[size_t(q * double(angles.size() - 1))]; };
    s.median = at(0.5);
    s.p95 = at(0.95);
    s.p99 = at(0.99);
    s.max = angles.back();
    return s;
}

}  // namespace

Runner add_diff_command(CLI::App& app) {
    struct Options {
        std::string test, reference, error_out, metric = "rmse";
        std::vector<std::string> layers{"beauty"};
        std::optional<double> fail_above;
        bool json = false, normal_map = false;
        std::string mask;
        int erode = 0;
    };
    auto o = std::make_shared<Options>();
    CLI::App* cmd = app.add_subcommand("diff",
                                       "Compare two images: RMSE, relMSE, PSNR, max error and "
                                       "where, HDR-FLIP, SSIM; exit 1 above a "
                                       "threshold");
    cmd->add_option("test", o->test, "Image under test")->required();
    cmd->add_option("reference", o->reference, "Reference image")->required();
    cmd->add_option(
           "--layers", o->layers,
           "Layers or channels to compare: beauty (R,G,B), normal, geonormal, tangent, uv, "
           "depth, position, albedo, A, or channel names")
        ->delimiter(',');
    cmd->add_option(
        "-o,--error", o->error_out,
        "Write |test - reference| per channel to this EXR, and a heat-map PNG beside it");
    cmd->add_option("--metric", o->metric, "Metric that --fail-above tests")
        ->check(CLI::IsMember({"rmse", "relmse", "max", "psnr-below", "flip", "ssim-below"}));
    cmd->add_option(
        "--fail-above", o->fail_above,
        "Exit 1 when the metric exceeds this value (psnr-below, ssim-below: when it is below)");
    cmd->add_flag("--json", o->json, "Print the metrics as JSON");
    cmd->add_flag("--normal-map", o->normal_map,
                  "Compare two tangent-space normal maps (RGB = 0.5 n + 0.5): the angle between "
                  "their normals per pixel (mean, median, p95, p99, max in degrees)");
    cmd->add_option("--mask", o->mask,
                    "With --normal-map: only pixels whose first channel here is 1 (e.g. relief "
                    "bake's mask.png)");
    cmd->add_option("--erode", o->erode,
                    "With --mask: drop this many pixels along the mask's borders (island edges)")
        ->check(CLI::Range(0, 64));
    return [o]() {
        if (o->fail_above && !std::isfinite(*o->fail_above))
            throw InputError("--fail-above must be a finite number (a NaN threshold never fails)");
        if (!o->error_out.empty()) {
            const std::string png =
                std::filesystem::path(o->error_out).replace_extension(".png").string();
            for (const std::string& input : {o->test, o->reference}) {
                check_not_input(input, o->error_out);
                check_not_input(input, png);
            }
        }
        const ImageData test = read_image(o->test);
        const ImageData reference = read_image(o->reference);
        if (o->normal_map) {
            if (test.width != reference.width || test.height != reference.height)
                throw InputError(o->test + ": its size differs from " + o->reference + "'s");
            const AngleStats a = normal_map_angles(test, reference, o->mask, o->erode);
            if (o->json)
                std::printf(
                    "{\"pixels\": %zu, \"mean\": %.6g, \"median\": %.6g, \"p95\": %.6g, "
                    "\"p99\": %.6g, \"max\": %.6g}\n",
                    a.pixels, a.mean, a.median, a.p95, a.p99, a.max);
            else
                std::printf(
                    "normal angles over %zu pixels: mean %.4g, median %.4g, p95 %.4g, "
                    "p99 %.4g, max %.4g degrees\n",
                    a.pixels, a.mean, a.median, a.p95, a.p99, a.max);
            if (o->fail_above && a.median > *o->fail_above) {
                std::fprintf(stderr, "relief diff: FAIL: median angle %.6g, threshold %.6g\n",
                             a.median, *o->fail_above);
                return 1;
            }
            return 0;
        }
        const std::vector<std::string> channels = resolve_layers(reference, o->layers);
        std::vector<float> err;
        const DiffMetrics m = compare_images(test, reference, channels, &err);
        const ColourMetrics colour = colour_metrics(test, reference, channels);
        const double flip = colour.flip, ssim = colour.ssim;
        if (o->json) {
            std::printf(
                "{\"rmse\": %.9g, \"relmse\": %.9g, \"relmse_epsilon\": %g, \"psnr\": %.6g, "
                "\"max_error\": %.9g, \"max_x\": %d, \"max_y\": %d, \"max_channel\": \"%s\", "
                "\"values\": %zu, \"hdr_flip\": %s, \"ssim\": %s}\n",
                m.rmse, m.relmse, kRelMseEpsilon, std::isfinite(m.psnr) ? m.psnr : 999.0,
                m.max_error, m.max_x, m.max_y, m.max_channel.c_str(), m.values,
                std::isfinite(flip) ? std::to_string(flip).c_str() : "null",
                std::isfinite(ssim) ? std::to_string(ssim).c_str() : "null");
        } else {
            std::printf("compared %zu values (%d x %d x %zu channels)\n", m.values, test.width,
                        test.height, channels.size());
            std::printf("RMSE       %.6g\n", m.rmse);
            std::printf("relMSE     %.6g   (epsilon %g)\n", m.relmse, kRelMseEpsilon);
            std::printf("PSNR       %.3f dB   (MAX = 1)\n", m.psnr);
            std::printf("max error  %.6g at (%d, %d) channel %s\n", m.max_error, m.max_x, m.max_y,
                        m.max_channel.c_str());
            if (std::isfinite(flip))
                std::printf("HDR-FLIP   %.6g   (mean over pixels, 67 px/deg)\n", flip);
            if (std::isfinite(ssim))
                std::printf("SSIM       %.6g   (mean over pixels, of the sRGB images; 1 = same)\n",
                            ssim);
        }
        if (!o->error_out.empty()) {
            write_float_image(o->error_out, test.width, test.height, channels, err.data());
            const std::string png =
                std::filesystem::path(o->error_out).replace_extension(".png").string();
            write_heatmap_png(png, test.width, test.height, channels.size(), err, m.max_error);
        }
        if (o->fail_above) {
            if ((o->metric == "flip" || o->metric == "ssim-below") && !std::isfinite(flip))
                throw InputError("--metric " + o->metric +
                                 " compares colour: give --layers beauty");
            const double value = o->metric == "rmse"         ? m.rmse
                                 : o->metric == "relmse"     ? m.relmse
                                 : o->metric == "max"        ? m.max_error
                                 : o->metric == "flip"       ? flip
                                 : o->metric == "ssim-below" ? ssim
                                                             : m.psnr;
            const bool below = o->metric == "psnr-below" || o->metric == "ssim-below";
            const bool fail = below ? value < *o->fail_above : value > *o->fail_above;
            if (fail) {
                std::fprintf(stderr, "relief diff: FAIL: %s = %.6g, threshold %.6g\n",
                             o->metric.c_str(), value, *o->fail_above);
                return 1;
            }
        }
        return 0;
    };
}

}  // namespace relief::tools
