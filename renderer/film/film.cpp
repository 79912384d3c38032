// renderer/film/film.cpp
#include "renderer/film/film.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <exception>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <utility>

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

const std::vector<std::string>& Film::channel_names() {
    static const std::vector<std::string> kNames = [] {
        std::vector<std::string> names;
        for (const Layer& l : layers())
            for (const std::string& c : l.channels)
                names.push_back(l.name.empty() ? c : l.name + "." + c);
        return names;
    }();
    return kNames;
}

Film::Film(int width, int height, RowRange rows, bool keep_sums)
    : m_width(width), m_height(height), m_channels(0) {
    m_row_begin = std::clamp(rows.first, 0, height);
    m_row_end = rows.second < 0 ? height : std::clamp(rows.second, m_row_begin, height);
    for (const Layer& l : layers()) m_channels += int(l.channels.size());
    assert(m_channels == PixelSums::kChannels);
    const size_t count = size_t(width) * size_t(m_row_end - m_row_begin);
    m_pixels.assign(count * m_channels, 0.0f);
    if (keep_sums) m_sums.assign(count, PixelSums{});
}

void Film::set_rows(RowRange rows) {
    const size_t capacity = m_pixels.size() / size_t(m_channels);
    m_row_begin = std::clamp(rows.first, 0, m_height);
    m_row_end = rows.second < 0 ? m_height : std::clamp(rows.second, m_row_begin, m_height);
    const size_t count = size_t(m_width) * size_t(m_row_end - m_row_begin);
    if (count > capacity) throw std::logic_error("Film::set_rows: more rows than the film holds");
    m_pixels.resize(count * size_t(m_channels));
    if (!m_sums.empty()) m_sums.resize(count);
}

double Film::bytes_needed(int width, int rows, bool keep_sums) {
    const double per_pixel = PixelSums::kChannels * 4.0 +           // the means
                             (keep_sums ? sizeof(PixelSums) : 0) +  // the exact sums
                             PixelSums::kChannels * 4.0 + 3.0;      // EXR conversion, PNG
    return per_pixel * double(width) * double(rows);
}

int128 PixelSums::to_fixed(float v) {
    uint32_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    const int exponent = int((bits >> 23) & 0xffu);
    if (exponent == 0 || exponent == 0xff) return 0;  // zero, subnormals (< 2^-126), NaN, Inf
    // v = m 2^(exponent - 150) with m the 24-bit significand, so v 2^64 = m 2^(exponent - 86).
    constexpr int kMaxExponent = 127 + 40;  // |v| >= 2^41 is clamped to 2^40
    const int64_t m = exponent > kMaxExponent ? int64_t(1) << 23 : (bits & 0x7fffffu) | 0x800000u;
    const int shift = std::min(exponent, kMaxExponent) - 86;
    int128 fixed = 0;
    if (shift >= 0)
        fixed = int128(m) << shift;
    else if (shift > -24)
        fixed = m >> -shift;  // truncation toward zero of the magnitude
    return (bits >> 31) ? -fixed : fixed;
}

float PixelSums::mean(int128 fixed, uint32_t count) {
    if (count == 0) return 0.0f;
    // |fixed| / 2^64 = hi + lo / 2^64, with hi < 2^61 exact in a double and lo rounded to 53
    // bits (of the magnitude, so that small values keep their precision). A libgcc 128-bit
    // conversion would cost 6 times as much, for a rounding that never shows in a float.
    const uint128 magnitude = fixed < 0 ? uint128(-fixed) : uint128(fixed);
    const double value = double(uint64_t(magnitude >> 64)) + double(uint64_t(magnitude)) * 0x1p-64;
    return float((fixed < 0 ? -value : value) / double(count));
}

void PixelSums::add_block(const SampleRecord* samples_in, int count) {
    constexpr int kAttrs = kChannels - 4;
    float sums[kChannels] = {};
    uint32_t block_hits = 0;
    for (int k = 0; k < count; ++k) {
        const SampleRecord& s = samples_in[k];
        sums[0] += s.radiance.r;
        sums[1] += s.radiance.g;
        sums[2] += s.radiance.b;
        sums[3] += s.coverage;
        if (s.coverage <= 0.0f) continue;
        ++block_hits;
        const float attrs[kAttrs] = {s.normal.x,    s.normal.y,    s.normal.z,   s.geonormal.x,
                                     s.geonormal.y, s.geonormal.z, s.tangent.x,  s.tangent.y,
                                     s.tangent.z,   s.uv.x,        s.uv.y,       s.depth,
                                     s.position.x,  s.position.y,  s.position.z, s.albedo.r,
                                     s.albedo.g,    s.albedo.b,    s.pom_depth};
        for (int c = 0; c < kAttrs; ++c) sums[4 + c] += attrs[c];
    }
    // A block without a hit adds nothing to the attributes (their sums are zeros).
    const int channels = block_hits ? kChannels : 4;
    for (int c = 0; c < channels; ++c) sum[c] += to_fixed(sums[c]);
    samples += uint32_t(count);
    hits += block_hits;
}

void PixelSums::add(const PixelSums& other) {
    for (int c = 0; c < kChannels; ++c) sum[c] += other.sum[c];
    samples += other.samples;
    hits += other.hits;
}

void PixelSums::resolve(float out[kChannels]) const {
    for (int c = 0; c < 4; ++c) out[c] = mean(sum[c], samples);
    for (int c = 4; c < kChannels; ++c) out[c] = mean(sum[c], hits);
}

void Film::set(int x, int y, const PixelSums& sums) {
    const size_t i = index(x, y);
    sums.resolve(&m_pixels[i * m_channels]);
    if (!m_sums.empty()) m_sums[i] = sums;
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

std::vector<bool> exr_float_channels(const Film& film, bool half) {
    const size_t nc = size_t(film.channel_count());
    std::vector<bool> full(nc, !half);
    if (!half) return full;
    // A layer with a value beyond half's range (65504: a position or depth 70 km away, a very
    // bright light) would turn into infinities: that layer is written as float.
    const std::vector<float>& px = film.pixels();
    const size_t count = px.size() / nc;
    size_t first = 0;
    for (const Layer& l : Film::layers()) {
        const size_t n = l.channels.size();
        bool fits = l.name != "position" && l.name != "depth";
        for (size_t i = 0; i < count && fits; ++i)
            for (size_t c = first; c < first + n; ++c)
                fits = fits && std::abs(px[i * nc + c]) <= 65504.0f;
        for (size_t c = first; c < first + n; ++c) full[c] = !fits;
        first += n;
    }
    return full;
}

std::vector<bool> streamed_exr_float_channels(bool half) {
    std::vector<bool> full;
    for (const Layer& l : Film::layers()) {
        const bool direction = l.name == "normal" || l.name == "geonormal" || l.name == "tangent";
        full.insert(full.end(), l.channels.size(), !(half && direction));
    }
    return full;
}

namespace {

/// `why` with the temporary file's name replaced by the output's (OIIO names the file it
/// writes; the user knows the output).
std::string name_output(std::string why, const std::string& file, const std::string& path) {
    for (size_t at = why.find(file); at != std::string::npos; at = why.find(file, at))
        why.replace(at, file.size(), path);
    return why;
}

}  // namespace

struct ExrWriter::Impl {
    std::string file, path;
    std::unique_ptr<OIIO::ImageOutput> out;
    int width = 0, next_row = 0, end_row = 0, channels = 0;
    [[noreturn]] void fail() const {
        throw std::runtime_error("cannot write " + path + ": " +
                                 name_output(out->geterror(), file, path) +
                                 " (is the disk full, or a file size limit reached?)");
    }
};

ExrWriter::ExrWriter(const std::string& file, const std::string& path, int width, int height,
                     const std::vector<bool>& float_channels,
                     const std::map<std::string, std::string>& metadata,
                     const ExrCameraMatrices* camera, RowRange rows)
    : m(std::make_unique<Impl>()) {
    m->file = file;
    m->path = path;
    m->width = width;
    m->channels = PixelSums::kChannels;
    OIIO::ImageSpec spec(width, height, m->channels, OIIO::TypeDesc::HALF);
    spec.channelnames = Film::channel_names();
    spec.channelformats.clear();
    bool all_float = true, all_half = true;
    for (bool f : float_channels) all_float = all_float && f, all_half = all_half && !f;
    if (all_float)
        spec.set_format(OIIO::TypeDesc::FLOAT);
    else if (!all_half)
        for (bool f : float_channels)
            spec.channelformats.push_back(f ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::HALF);
    spec.alpha_channel = 3;
    spec.z_channel = -1;
    spec.attribute("compression", "zip");
    for (const auto& [key, value] : metadata) spec.attribute(key, value);
    m->next_row = std::clamp(rows.first, 0, height);
    m->end_row = rows.second < 0 ? height : std::clamp(rows.second, m->next_row, height);
    spec.full_width = width;
    spec.full_height = height;
    spec.y = m->next_row;
    spec.height = m->end_row - m->next_row;
    if (camera) {
        // Imath's matrices multiply row vectors (p M): the transpose of glm's column-vector
        // matrix, which has the same memory layout.
        spec.attribute("worldToCamera", OIIO::TypeMatrix44, &camera->world_to_camera[0][0]);
        spec.attribute("worldToNDC", OIIO::TypeMatrix44, &camera->world_to_ndc[0][0]);
    }
    m->out = OIIO::ImageOutput::create(path);
    if (!m->out) throw std::runtime_error("cannot write " + path + ": " + OIIO::geterror());
    if (!m->out->open(file, spec)) m->fail();
}

ExrWriter::~ExrWriter() = default;

void ExrWriter::write(int y, int rows, const float* pixels) {
    if (y != m->next_row || y + rows > m->end_row)
        throw std::logic_error("ExrWriter: rows out of order");
    if (rows > 0 && !m->out->write_scanlines(y, y + rows, 0, OIIO::TypeDesc::FLOAT, pixels))
        m->fail();
    m->next_row += rows;
}

void ExrWriter::write(const Film& band) {
    write(band.row_begin(), band.rows(), band.pixels().data());
}

void ExrWriter::close() {
    if (m->next_row != m->end_row) throw std::logic_error("ExrWriter: rows missing");
    if (!m->out->close()) m->fail();
}

void write_exr(const Film& film, const std::string& path, bool half,
               const std::map<std::string, std::string>& metadata,
               const ExrCameraMatrices* camera) {
    write_atomically(path, [&](const std::string& tmp) {
        ExrWriter w(tmp, path, film.width(), film.height(), exr_float_channels(film, half),
                    metadata, camera, {film.row_begin(), film.row_end()});
        w.write(film);
        w.close();
    });
}

struct BackgroundBandWriter::Impl {
    std::function<void(const Film&)> write;
    Film spare;
    std::mutex mutex;
    std::condition_variable changed;
    bool busy = false, done = false;
    std::exception_ptr error;
    std::thread thread;
    explicit Impl(const Film& like)
        : spare(like.width(), like.height(), {like.row_begin(), like.row_end()},
                like.keeps_sums()) {}
    void run() {
        std::unique_lock<std::mutex> lock(mutex);
        for (;;) {
            changed.wait(lock, [&] { return busy || done; });
            if (!busy) return;
            lock.unlock();
            try {
                if (!error) write(spare);
            } catch (...) {
                error = std::current_exception();
            }
            lock.lock();
            busy = false;
            changed.notify_all();
        }
    }
    /// Waits until no band is being written; rethrows a failed write.
    void wait_idle(std::unique_lock<std::mutex>& lock) {
        changed.wait(lock, [&] { return !busy; });
        if (error) std::rethrow_exception(std::exchange(error, nullptr));
    }
};

BackgroundBandWriter::BackgroundBandWriter(const Film& like, std::function<void(const Film&)> write)
    : m(std::make_unique<Impl>(like)) {
    m->write = std::move(write);
    m->thread = std::thread([this] { m->run(); });
}

BackgroundBandWriter::~BackgroundBandWriter() {
    {
        std::lock_guard<std::mutex> lock(m->mutex);
        m->done = true;
    }
    m->changed.notify_all();
    m->thread.join();
}

void BackgroundBandWriter::hand(Film& band) {
    std::unique_lock<std::mutex> lock(m->mutex);
    m->wait_idle(lock);
    std::swap(m->spare, band);
    m->busy = true;
    m->changed.notify_all();
}

void BackgroundBandWriter::finish() {
    std::unique_lock<std::mutex> lock(m->mutex);
    m->wait_idle(lock);
}

struct PngPreviewWriter::Impl {
    std::string file, path;
    std::unique_ptr<OIIO::ImageOutput> out;
    int width = 0, height = 0, next_row = 0;
    float scale = 1.0f;
    std::vector<unsigned char> rgb;
    [[noreturn]] void fail() const {
        throw std::runtime_error("cannot write " + path + ": " +
                                 name_output(out->geterror(), file, path) +
                                 " (is the disk full, or a file size limit reached?)");
    }
};

PngPreviewWriter::PngPreviewWriter(const std::string& file, const std::string& path, int width,
                                   int height, float exposure)
    : m(std::make_unique<Impl>()) {
    m->file = file;
    m->path = path;
    m->width = width;
    m->height = height;
    m->scale = std::exp2(exposure);
    m->out = OIIO::ImageOutput::create(path);
    if (!m->out) throw std::runtime_error("cannot write " + path + ": " + OIIO::geterror());
    if (!m->out->open(file, OIIO::ImageSpec(width, height, 3, OIIO::TypeDesc::UINT8))) m->fail();
}

PngPreviewWriter::~PngPreviewWriter() = default;

void PngPreviewWriter::write(const Film& band) {
    if (band.row_begin() != m->next_row)
        throw std::logic_error("PngPreviewWriter: rows out of order");
    m->rgb.resize(size_t(band.width()) * 3);
    for (int y = band.row_begin(); y < band.row_end(); ++y) {
        for (int x = 0; x < band.width(); ++x)
            for (int c = 0; c < 3; ++c) {
                const float v = linear_to_srgb(std::clamp(band.at(x, y, c) * m->scale, 0.0f, 1.0f));
                m->rgb[size_t(x) * 3 + c] = static_cast<unsigned char>(std::lround(v * 255.0f));
            }
        if (!m->out->write_scanline(y, 0, OIIO::TypeDesc::UINT8, m->rgb.data())) m->fail();
    }
    m->next_row = band.row_end();
}

void PngPreviewWriter::close() {
    if (m->next_row != m->height) throw std::logic_error("PngPreviewWriter: rows missing");
    if (!m->out->close()) m->fail();
    // OIIO's PNG writer does not report a failed write: on a full disk the file comes out cut
    // off and close() still succeeds. Its end is checked before the rename, so a bad file never
    // replaces a good one.
    if (image_cut_off(m->file, "png"))
        throw std::runtime_error("cannot write " + m->path +
                                 ": the file came out incomplete (is the disk full, or a file "
                                 "size limit reached?)");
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
    write_atomically(path, [&](const std::string& tmp) {
        PngPreviewWriter w(tmp, path, film.width(), film.height(), exposure);
        w.write(film);
        w.close();
    });
}

}  // namespace relief
