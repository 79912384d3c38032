// renderer/compare/pictures.cpp
#include "renderer/compare/pictures.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "renderer/film/film.h"
#include "renderer/math/math.h"

namespace relief {

FloatImage display_linear(const FloatImage& rgb, float exposure) {
    FloatImage out = rgb;
    const float scale = std::exp2(exposure);
    for (float& v : out.data) v = std::clamp(v * scale, 0.0f, 1.0f);
    return out;
}

FloatImage display_srgb(const FloatImage& rgb, float exposure) {
    FloatImage out = display_linear(rgb, exposure);
    for (float& v : out.data) v = linear_to_srgb(v);
    return out;
}

void heat_colour(float t, unsigned char rgb[3]) {
    // Stops chosen for this project: increasing lightness, hue from purple to yellow.
    static const float kStops[5][3] = {
        {0.00f, 0.00f, 0.02f}, {0.27f, 0.06f, 0.46f}, {0.74f, 0.20f, 0.42f},
        {0.98f, 0.52f, 0.30f}, {0.99f, 0.97f, 0.72f},
    };
    t = std::isfinite(t) ? std::clamp(t, 0.0f, 1.0f) : 1.0f;
    const float f = t * 4.0f;
    const int i = std::min(int(f), 3);
    const float w = f - float(i);
    for (int c = 0; c < 3; ++c)
        rgb[c] =
            (unsigned char)std::lround(255.0f * ((1.0f - w) * kStops[i][c] + w * kStops[i + 1][c]));
}

namespace {

/// Labels need a font; without one the bar is still drawn (the report states the scale).
void label(OIIO::ImageBuf& buf, int x, int y, const std::string& text,
           OIIO::ImageBufAlgo::TextAlignX align) {
    static const std::string font = [] {
        const char* kFont = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
        std::error_code ec;
        return std::filesystem::exists(kFont, ec) ? std::string(kFont) : std::string();
    }();
    const float white[3] = {1.0f, 1.0f, 1.0f};
    OIIO::ImageBufAlgo::render_text(buf, x, y, text, 12, font, white, align,
                                    OIIO::ImageBufAlgo::TextAlignY::Baseline);
}

}  // namespace

void write_heatmap(const std::string& path, const FloatImage& error, float scale_max,
                   const std::string& title) {
    const int w = error.width, h = error.height, bar = 34;
    const int total_h = h + bar;
    std::vector<unsigned char> rgb(size_t(w) * total_h * 3, 0);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            heat_colour(error.at(x, y) / scale_max, &rgb[(size_t(y) * w + x) * 3]);
    const int x0 = 8, x1 = std::max(x0 + 2, w - 8);
    for (int y = h + 4; y < h + 14; ++y)
        for (int x = x0; x < x1; ++x)
            heat_colour(float(x - x0) / float(x1 - 1 - x0), &rgb[(size_t(y) * w + x) * 3]);
    OIIO::ImageSpec spec(w, total_h, 3, OIIO::TypeDesc::UINT8);
    OIIO::ImageBuf buf(spec, rgb.data());
    OIIO::ImageBuf copy;
    copy.copy(buf);
    char hi[32], mid[32];
    std::snprintf(hi, sizeof hi, "%g", double(scale_max));
    std::snprintf(mid, sizeof mid, "%g", double(scale_max) / 2.0);
    using Align = OIIO::ImageBufAlgo::TextAlignX;
    label(copy, x0 + 2, h + 28, "0", Align::Left);
    label(copy, (x0 + x1) / 2, h + 28, mid, Align::Center);
    label(copy, x1, h + 28, hi, Align::Right);
    if (w >= 200) label(copy, x0 + (x1 - x0) / 4, h + 28, title, Align::Center);
    std::vector<unsigned char> out(rgb.size());
    copy.get_pixels(copy.roi(), OIIO::TypeDesc::UINT8, out.data());
    write_rgb8_image(path, w, total_h, out.data());
}

void write_silhouette_picture(const std::string& path, const SilhouetteAnalysis& a) {
    const int w = a.reference.width, h = a.reference.height;
    std::vector<unsigned char> rgb(size_t(w) * h * 3);
    for (size_t i = 0; i < size_t(w) * h; ++i) {
        const bool r = a.reference.v[i], t = a.test.v[i], band = a.band.v[i];
        unsigned char c[3] = {0, 0, 0};
        if (r && t)
            c[0] = c[1] = c[2] = band ? 180 : 110;
        else if (r)
            c[0] = 230, c[1] = 40, c[2] = 40;
        else if (t)
            c[0] = 40, c[1] = 220, c[2] = 230;
        else if (band)
            c[0] = 90, c[1] = 80, c[2] = 10;
        std::copy(c, c + 3, &rgb[i * 3]);
    }
    write_rgb8_image(path, w, h, rgb.data());
}

}  // namespace relief
