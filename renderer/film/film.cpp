// renderer/film/film.cpp
#include "renderer/film/film.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cassert>
#include <filesystem>
#include <stdexcept>

#include "renderer/util/atomic_file.h"
#include "renderer/util/image_end.h"

namespace relief {

const std::vector<Layer>& Film::layers() {
    static const std::vector<Layer> kLayers = {
        {"", {"R", "G", "B", "A"}},    {"normal", {"X", "Y", "Z"}}, {"geonormal", {"X", "Y", "Z"}},
        {"tangent", {"X", "Y", "Z"}},  {"uv", {"U", "V"}},          {"depth", {"Z"}},
        {"position", {"X", "Y", "Z"}}, {"albedo", {"R", "G", "B"}}, {"pom_depth", {"Z"}},
    };
    return kLayers;
}

Film::Film(int width, int height) : m_width(width), m_height(height), m_channels(0) {
    for (const Layer& l : layers()) m_channels += int(l.channels.size());
    assert(m_channels == 4 + 19);  // beauty and coverage, then add()'s attributes
    m_pixels.assign(size_t(width) * height * m_channels, 0.0f);
    m_samples.assign(size_t(width) * height, 0.0f);
    m_hits.assign(size_t(width) * height, 0.0f);
}

double Film::bytes_needed(int width, int height) {
    int channels = 0;
    for (const Layer& l : layers()) channels += int(l.channels.size());
    const double per_pixel = (channels + 2) * 4.0 + channels * 4.0 + 3.0;
    return per_pixel * double(width) * double(height);
}

void Film::add(int x, int y, const SampleRecord& s) { add(x, y, &s, 1); }

void Film::add(int x, int y, const SampleRecord* samples, int count) {
    const size_t i = size_t(y) * m_width + x;
    float* p = &m_pixels[i * m_channels];
    constexpr int kAttrs = 19;  // the attribute layers' channels, in the layers' order
    float sums[4 + kAttrs];
    for (int c = 0; c < 4 + kAttrs; ++c) sums[c] = p[c];
    float n = m_samples[i], hits = m_hits[i];
    for (int k = 0; k < count; ++k) {
        const SampleRecord& s = samples[k];
        sums[0] += s.radiance.r;
        sums[1] += s.radiance.g;
        sums[2] += s.radiance.b;
        sums[3] += s.coverage;
        n += 1.0f;
        if (s.coverage <= 0.0f) continue;
        hits += 1.0f;
        const float attrs[kAttrs] = {s.normal.x,    s.normal.y,    s.normal.z,   s.geonormal.x,
                                     s.geonormal.y, s.geonormal.z, s.tangent.x,  s.tangent.y,
                                     s.tangent.z,   s.uv.x,        s.uv.y,       s.depth,
                                     s.position.x,  s.position.y,  s.position.z, s.albedo.r,
                                     s.albedo.g,    s.albedo.b,    s.pom_depth};
        for (int c = 0; c < kAttrs; ++c) sums[4 + c] += attrs[c];
    }
    for (int c = 0; c < 4 + kAttrs; ++c) p[c] = sums[c];
    m_samples[i] = n;
    m_hits[i] = hits;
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

namespace {

/// Opens, writes and closes `path` (via a temporary file) with `spec`.
void write_spec(const std::string& path, const OIIO::ImageSpec& spec, OIIO::TypeDesc type,
                const void* pixels) {
    write_atomically(path, [&](const std::string& tmp) {
        auto out = OIIO::ImageOutput::create(path);
        if (!out) throw std::runtime_error("cannot write " + path + ": " + OIIO::geterror());
        if (!out->open(tmp, spec) || !out->write_image(type, pixels) || !out->close()) {
            // OIIO names the temporary file; the user knows the output's name.
            std::string why = out->geterror();
            for (size_t at = why.find(tmp); at != std::string::npos; at = why.find(tmp, at))
                why.replace(at, tmp.size(), path);
            throw std::runtime_error("cannot write " + path + ": " + why +
                                     " (is the disk full, or a file size limit reached?)");
        }
        // OIIO's PNG (and JPEG) writers do not report a failed write: on a full disk the file
        // comes out cut off and close() still succeeds. Their ends are checked before the
        // rename, so a bad file never replaces a good one. (EXR and TIFF report their errors.)
        if (image_cut_off(tmp, out->format_name()))
            throw std::runtime_error("cannot write " + path +
                                     ": the file came out incomplete (is the disk full, or a "
                                     "file size limit reached?)");
    });
}

}  // namespace

void Film::make_opaque() {
    for (size_t i = 3; i < m_pixels.size(); i += size_t(m_channels)) m_pixels[i] = 1.0f;
}

void write_exr(const Film& film, const std::string& path, bool half,
               const std::map<std::string, std::string>& metadata, const ExrCameraMatrices* camera,
               std::pair<int, int> rows) {
    OIIO::ImageSpec spec(film.width(), film.height(), film.channel_count(),
                         half ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT);
    spec.channelnames.clear();
    for (const Layer& l : Film::layers())
        for (const std::string& c : l.channels)
            spec.channelnames.push_back(l.name.empty() ? c : l.name + "." + c);
    if (half) {
        // A layer with a value beyond half's range (65504: a position or depth 70 km away, a
        // very bright light) would turn into infinities: that layer is written as float.
        const std::vector<float>& px = film.pixels();
        const size_t nc = size_t(film.channel_count()), count = px.size() / nc;
        spec.channelformats.assign(nc, OIIO::TypeDesc::HALF);
        size_t first = 0;
        for (const Layer& l : Film::layers()) {
            const size_t n = l.channels.size();
            bool fits = l.name != "position" && l.name != "depth";
            for (size_t i = 0; i < count && fits; ++i)
                for (size_t c = first; c < first + n; ++c)
                    fits = fits && std::abs(px[i * nc + c]) <= 65504.0f;
            if (!fits)
                for (size_t c = first; c < first + n; ++c)
                    spec.channelformats[c] = OIIO::TypeDesc::FLOAT;
            first += n;
        }
    }
    spec.alpha_channel = 3;
    spec.z_channel = -1;
    spec.attribute("compression", "zip");
    for (const auto& [key, value] : metadata) spec.attribute(key, value);
    const int row_begin = std::clamp(rows.first, 0, film.height());
    const int row_end =
        rows.second < 0 ? film.height() : std::clamp(rows.second, row_begin, film.height());
    spec.full_width = film.width();
    spec.full_height = film.height();
    spec.y = row_begin;
    spec.height = row_end - row_begin;
    if (camera) {
        // Imath's matrices multiply row vectors (p M): the transpose of glm's column-vector
        // matrix, which has the same memory layout.
        spec.attribute("worldToCamera", OIIO::TypeMatrix44, &camera->world_to_camera[0][0]);
        spec.attribute("worldToNDC", OIIO::TypeMatrix44, &camera->world_to_ndc[0][0]);
    }
    write_spec(path, spec, OIIO::TypeDesc::FLOAT,
               film.pixels().data() +
                   size_t(row_begin) * size_t(film.width()) * size_t(film.channel_count()));
}

void write_float_image(const std::string& path, int width, int height,
                       const std::vector<std::string>& channels, const float* pixels) {
    OIIO::ImageSpec spec(width, height, int(channels.size()), OIIO::TypeDesc::FLOAT);
    spec.channelnames = channels;
    spec.alpha_channel = -1;
    write_spec(path, spec, OIIO::TypeDesc::FLOAT, pixels);
}

void write_unorm_image(const std::string& path, int width, int height,
                       const std::vector<std::string>& channels, const float* pixels, int bits) {
    if (bits != 8 && bits != 16)
        throw std::invalid_argument("write_unorm_image: bits must be 8 or 16");
    OIIO::ImageSpec spec(width, height, int(channels.size()),
                         bits == 8 ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::UINT16);
    spec.channelnames = channels;
    spec.alpha_channel = -1;
    // OIIO converts float to unsigned integers by clamping to [0, 1] and rounding.
    write_spec(path, spec, OIIO::TypeDesc::FLOAT, pixels);
}

void write_rgb8_image(const std::string& path, int width, int height, const unsigned char* rgb) {
    write_spec(path, OIIO::ImageSpec(width, height, 3, OIIO::TypeDesc::UINT8),
               OIIO::TypeDesc::UINT8, rgb);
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
    write_rgb8_image(path, film.width(), film.height(), rgb.data());
}

}  // namespace relief
