// renderer/film/film.cpp
#include "renderer/film/film.h"

#include <OpenImageIO/imageio.h>

#include <filesystem>
#include <stdexcept>

#include "renderer/util/atomic_file.h"

namespace relief {

const std::vector<Layer>& Film::layers() {
    static const std::vector<Layer> kLayers = {
        {"", {"R", "G", "B", "A"}},    {"normal", {"X", "Y", "Z"}}, {"geonormal", {"X", "Y", "Z"}},
        {"tangent", {"X", "Y", "Z"}},  {"uv", {"U", "V"}},          {"depth", {"Z"}},
        {"position", {"X", "Y", "Z"}}, {"albedo", {"R", "G", "B"}},
    };
    return kLayers;
}

Film::Film(int width, int height) : m_width(width), m_height(height), m_channels(0) {
    for (const Layer& l : layers()) m_channels += int(l.channels.size());
    m_pixels.assign(size_t(width) * height * m_channels, 0.0f);
    m_samples.assign(size_t(width) * height, 0.0f);
    m_hits.assign(size_t(width) * height, 0.0f);
}

void Film::add(int x, int y, const SampleRecord& s) {
    const size_t i = size_t(y) * m_width + x;
    float* p = &m_pixels[i * m_channels];
    p[0] += s.radiance.r;
    p[1] += s.radiance.g;
    p[2] += s.radiance.b;
    p[3] += s.coverage;
    m_samples[i] += 1.0f;
    if (s.coverage <= 0.0f) return;
    m_hits[i] += 1.0f;
    const float attrs[] = {s.normal.x,    s.normal.y,  s.normal.z,   s.geonormal.x, s.geonormal.y,
                           s.geonormal.z, s.tangent.x, s.tangent.y,  s.tangent.z,   s.uv.x,
                           s.uv.y,        s.depth,     s.position.x, s.position.y,  s.position.z,
                           s.albedo.r,    s.albedo.g,  s.albedo.b};
    for (size_t c = 0; c < std::size(attrs); ++c) p[4 + c] += attrs[c];
}

void Film::resolve() {
    for (size_t i = 0; i < m_samples.size(); ++i) {
        float* p = &m_pixels[i * m_channels];
        const float inv_n = m_samples[i] > 0.0f ? 1.0f / m_samples[i] : 0.0f;
        for (int c = 0; c < 4; ++c) p[c] *= inv_n;
        const float inv_h = m_hits[i] > 0.0f ? 1.0f / m_hits[i] : 0.0f;
        for (int c = 4; c < m_channels; ++c) p[c] *= inv_h;
    }
}

void write_exr(const Film& film, const std::string& path, bool half,
               const std::map<std::string, std::string>& metadata) {
    OIIO::ImageSpec spec(film.width(), film.height(), film.channel_count(),
                         half ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT);
    spec.channelnames.clear();
    for (const Layer& l : Film::layers())
        for (const std::string& c : l.channels)
            spec.channelnames.push_back(l.name.empty() ? c : l.name + "." + c);
    spec.alpha_channel = 3;
    spec.z_channel = -1;
    spec.attribute("compression", "zip");
    for (const auto& [key, value] : metadata) spec.attribute(key, value);
    write_atomically(path, [&](const std::string& tmp) {
        auto out = OIIO::ImageOutput::create("openexr");
        if (!out) throw std::runtime_error("no OpenEXR writer: " + OIIO::geterror());
        if (!out->open(tmp, spec) ||
            !out->write_image(OIIO::TypeDesc::FLOAT, film.pixels().data()) || !out->close())
            throw std::runtime_error("cannot write " + path + ": " + out->geterror());
    });
}

void write_png_preview(const Film& film, const std::string& path, float exposure) {
    const float scale = std::exp2(exposure);
    std::vector<unsigned char> rgb(size_t(film.width()) * film.height() * 3);
    for (int y = 0; y < film.height(); ++y)
        for (int x = 0; x < film.width(); ++x)
            for (int c = 0; c < 3; ++c) {
                const float v = linear_to_srgb(std::clamp(film.at(x, y, c) * scale, 0.0f, 1.0f));
                rgb[(size_t(y) * film.width() + x) * 3 + c] =
                    static_cast<unsigned char>(std::lround(v * 255.0f));
            }
    OIIO::ImageSpec spec(film.width(), film.height(), 3, OIIO::TypeDesc::UINT8);
    write_atomically(path, [&](const std::string& tmp) {
        auto out = OIIO::ImageOutput::create("png");
        if (!out) throw std::runtime_error("no PNG writer: " + OIIO::geterror());
        if (!out->open(tmp, spec) || !out->write_image(OIIO::TypeDesc::UINT8, rgb.data()) ||
            !out->close())
            throw std::runtime_error("cannot write " + path + ": " + out->geterror());
    });
}

}  // namespace relief
