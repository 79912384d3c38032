// renderer/film/image_diff.cpp
#include "renderer/film/image_diff.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "renderer/util/error.h"
#include "renderer/util/image_end.h"
#include "renderer/util/image_read.h"
#include "renderer/util/image_size.h"

namespace relief {

int ImageData::channel_index(const std::string& name) const {
    const auto it = std::find(channels.begin(), channels.end(), name);
    return it == channels.end() ? -1 : int(it - channels.begin());
}

ImageData read_image(const std::string& path, int max_side, long long max_pixels) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        throw InputError(path + ": image file not found");
    check_not_cut_off(path);
    ImagePixels read = read_image_pixels(path, [&](const ImagePixels& h) {
        check_image_size(path, h.width, h.height, h.full_width, h.full_height, h.depth, max_side,
                         max_pixels);
    });
    ImageData img;
    img.path = path;
    img.width = read.width;
    img.height = read.height;
    img.channels = std::move(read.channels);
    img.pixels = std::move(read.pixels);
    return img;
}

std::vector<std::string> resolve_layers(const ImageData& image,
                                        const std::vector<std::string>& layers) {
    std::vector<std::string> out;
    for (const std::string& layer : layers) {
        if (layer == "beauty") {
            for (const char* c : {"R", "G", "B"}) {
                if (image.channel_index(c) < 0)
                    throw InputError(image.path + ": has no channel " + c + " (beauty layer)");
                out.push_back(c);
            }
            continue;
        }
        if (image.channel_index(layer) >= 0) {
            out.push_back(layer);
            continue;
        }
        const size_t before = out.size();
        for (const std::string& c : image.channels)
            if (c.rfind(layer + ".", 0) == 0) out.push_back(c);
        if (out.size() == before) {
            std::string names;
            for (const std::string& c : image.channels) names += (names.empty() ? "" : ", ") + c;
            throw InputError(image.path + ": has no layer or channel \"" + layer +
                             "\"; its channels are " + names);
        }
    }
    // Each channel once, in the order first named ("R,beauty" must not count R twice).
    std::vector<std::string> unique;
    for (const std::string& c : out)
        if (std::find(unique.begin(), unique.end(), c) == unique.end()) unique.push_back(c);
    return unique;
}

DiffMetrics compare_images(const ImageData& test, const ImageData& reference,
                           const std::vector<std::string>& channels,
                           std::vector<float>* error_image) {
    if (test.width != reference.width || test.height != reference.height)
        throw InputError(test.path + " is " + std::to_string(test.width) + "x" +
                         std::to_string(test.height) + " but " + reference.path + " is " +
                         std::to_string(reference.width) + "x" + std::to_string(reference.height));
    std::vector<int> ti, ri;
    for (const std::string& c : channels) {
        ti.push_back(test.channel_index(c));
        ri.push_back(reference.channel_index(c));
        if (ti.back() < 0) throw InputError(test.path + ": has no channel " + c);
        if (ri.back() < 0) throw InputError(reference.path + ": has no channel " + c);
    }
    DiffMetrics m;
    const size_t nc = channels.size(), tn = test.channels.size(), rn = reference.channels.size();
    if (error_image) error_image->assign(size_t(test.width) * test.height * nc, 0.0f);
    double sum_sq = 0.0, sum_rel = 0.0;
    for (int y = 0; y < test.height; ++y)
        for (int x = 0; x < test.width; ++x) {
            const size_t p = size_t(y) * test.width + x;
            for (size_t c = 0; c < nc; ++c) {
                const double a = test.pixels[p * tn + size_t(ti[c])];
                const double b = reference.pixels[p * rn + size_t(ri[c])];
                const double d = std::abs(a - b);
                const double d_safe = std::isfinite(d) ? d : 1e30;
                sum_sq += d_safe * d_safe;
                sum_rel += relmse_term(b + d_safe, b);  // |a - b| = d_safe, finite
                if (d_safe > m.max_error || m.values == 0) {
                    m.max_error = d_safe;
                    m.max_x = x;
                    m.max_y = y;
                    m.max_channel = channels[c];
                }
                ++m.values;
                if (error_image) (*error_image)[p * nc + c] = float(d_safe);
            }
        }
    const double n = double(std::max<size_t>(m.values, 1));
    m.rmse = std::sqrt(sum_sq / n);
    m.relmse = sum_rel / n;
    m.psnr = m.rmse > 0.0 ? 20.0 * std::log10(1.0 / m.rmse) : INFINITY;
    return m;
}

}  // namespace relief
