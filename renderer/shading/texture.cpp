// renderer/shading/texture.cpp: TextureStore on OpenImageIO's TextureSystem.
#include "renderer/shading/texture.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/texture.h>
#include <tbb/enumerable_thread_specific.h>

#include <atomic>
#include <filesystem>
#include <mutex>
#include <set>
#include <type_traits>

#include "renderer/util/atomic_file.h"
#include "renderer/util/error.h"
#include "renderer/util/image_end.h"
#include "renderer/util/image_read.h"
#include "renderer/util/image_size.h"
#include "renderer/util/lookups.h"

namespace relief {

namespace fs = std::filesystem;
using OIIO::TextureOpt;

namespace {

/// A texture's finest level in memory, for point lookups (a zero footprint: bilinear, no MIP),
/// which need no cache, no tile and no filter setup: stored as the file stores it (8- and
/// 16-bit values as integers, decoded through a table: linear, or sRGB for base colours, so
/// texels are decoded before they are filtered, as the TextureSystem's linear copy is),
/// floats otherwise. The lookup is OIIO's bilinear one: texel centres at (i + 0.5) / size,
/// the four texels around uv weighted by their distances, each index wrapped by its mode.
class PointTexels {
  public:
    void set(const ImagePixels& image, Wrap wrap_s, Wrap wrap_t, bool srgb) {
        m_width = image.width;
        m_height = image.height;
        m_channels = int(image.channels.size());
        m_wrap_s = wrap_s;
        m_wrap_t = wrap_t;
        const int decoded = srgb ? std::min(m_channels, 3) : 0;  // channels with sRGB values
        if (image.bits == 8 || image.bits == 16) {
            const int levels = image.bits == 8 ? 256 : 65536;
            m_linear.resize(size_t(levels));
            m_srgb.resize(size_t(levels));
            for (int k = 0; k < levels; ++k) {
                m_linear[size_t(k)] = float(k) / float(levels - 1);
                m_srgb[size_t(k)] = srgb_to_linear(m_linear[size_t(k)]);
            }
            if (!decoded) m_srgb = m_linear;
            const float scale = float(levels - 1);
            auto quantize = [&](float v) { return uint32_t(std::lround(v * scale)); };
            if (image.bits == 8) {
                m_u8.resize(image.pixels.size());
                for (size_t i = 0; i < image.pixels.size(); ++i)
                    m_u8[i] = uint8_t(quantize(image.pixels[i]));
            } else {
                m_u16.resize(image.pixels.size());
                for (size_t i = 0; i < image.pixels.size(); ++i)
                    m_u16[i] = uint16_t(quantize(image.pixels[i]));
            }
        } else {
            m_f32 = image.pixels;
            for (size_t i = 0; i < m_f32.size(); ++i)
                if (int(i % size_t(m_channels)) < decoded) m_f32[i] = srgb_to_linear(m_f32[i]);
        }
        m_decoded = decoded;
    }
    void set(int width, int height, int channels, const std::vector<float>& pixels, Wrap wrap_s,
             Wrap wrap_t) {
        ImagePixels image;
        image.width = width;
        image.height = height;
        image.channels.resize(size_t(channels));
        image.pixels = pixels;
        set(image, wrap_s, wrap_t, false);
    }

    /// The bilinear value at uv: `n` = channels() values into `out`.
    void lookup(vec2 uv, float* out) const {
        int x[2], y[2];
        float wx[2], wy[2];
        axis(uv.x, m_width, m_wrap_s, x, wx);
        axis(uv.y, m_height, m_wrap_t, y, wy);
        // The four texels' offsets and weights (a black border's texel weighs nothing).
        size_t at[4];
        float w[4];
        for (int j = 0; j < 2; ++j)
            for (int i = 0; i < 2; ++i) {
                const bool inside = x[i] >= 0 && y[j] >= 0;
                at[2 * j + i] =
                    inside ? (size_t(y[j]) * size_t(m_width) + size_t(x[i])) * size_t(m_channels)
                           : 0;
                w[2 * j + i] = inside ? wx[i] * wy[j] : 0.0f;
            }
        if (!m_u8.empty())
            filter_channels(m_u8.data(), at, w, out);
        else if (!m_u16.empty())
            filter_channels(m_u16.data(), at, w, out);
        else
            filter_channels(m_f32.data(), at, w, out);
    }

  private:
    /// filter() with the usual channel counts known to the compiler, which then unrolls the
    /// channels (the same sums in the same order).
    template <typename T>
    void filter_channels(const T* texels, const size_t* at, const float* w, float* out) const {
        switch (m_channels) {
            case 1:
                return filter<1>(texels, at, w, out);
            case 3:
                return filter<3>(texels, at, w, out);
            case 4:
                return filter<4>(texels, at, w, out);
            default:
                return filter<0>(texels, at, w, out);
        }
    }
    /// The weighted sum of the four texels at `at`, channel by channel, decoded through the
    /// channel's table (integer storage) or as stored (floats). `C`: the channel count, or 0
    /// for m_channels.
    template <int C, typename T>
    void filter(const T* texels, const size_t* at, const float* w, float* out) const {
        const int channels = C > 0 ? C : m_channels;
        for (int c = 0; c < channels; ++c) {
            float sum = 0.0f;
            if constexpr (std::is_same_v<T, float>) {
                for (int k = 0; k < 4; ++k) sum += w[k] * texels[at[k] + size_t(c)];
            } else {
                const float* table = c < m_decoded ? m_srgb.data() : m_linear.data();
                for (int k = 0; k < 4; ++k) sum += w[k] * table[texels[at[k] + size_t(c)]];
            }
            out[c] = sum;
        }
    }
    /// The two texel indices along one axis around `coord` (in [0, 1) over the image) and
    /// their weights; an index of -1 is outside a black-bordered image.
    static void axis(float coord, int size, Wrap wrap, int* index, float* weight) {
        if (!std::isfinite(coord)) coord = 0.0f;
        // Far outside [0, 1) a repeating or mirrored texture is taken back by whole periods
        // first (mirroring repeats every two), so that the texel index fits an int.
        if (wrap == Wrap::Repeat) coord -= std::floor(coord);
        if (wrap == Wrap::Mirror) coord -= 2.0f * std::floor(0.5f * coord);
        coord = std::clamp(coord, -2.0f, 3.0f);
        const float t = coord * float(size) - 0.5f;
        const float t0 = std::floor(t);
        const float f = t - t0;
        weight[0] = 1.0f - f;
        weight[1] = f;
        for (int k = 0; k < 2; ++k) index[k] = wrap_index(int(t0) + k, size, wrap);
    }
    static int wrap_index(int i, int size, Wrap wrap) {
        switch (wrap) {
            case Wrap::Repeat:
                // axis() took coord into [0, 1), so i lies in [-1, size]: no division.
                return i < 0 ? i + size : i >= size ? i - size : i;
            case Wrap::Mirror: {
                if (i < 0) i = -i - 1;
                const int period = i / size;
                i -= period * size;
                return period & 1 ? size - 1 - i : i;
            }
            case Wrap::Clamp:
                return std::clamp(i, 0, size - 1);
            case Wrap::Black:
                return i >= 0 && i < size ? i : -1;
        }
        return 0;
    }

    int m_width = 0, m_height = 0, m_channels = 0, m_decoded = 0;
    Wrap m_wrap_s = Wrap::Repeat, m_wrap_t = Wrap::Repeat;
    std::vector<uint8_t> m_u8;
    std::vector<uint16_t> m_u16;
    std::vector<float> m_f32;
    std::vector<float> m_linear, m_srgb;  ///< decoding tables of the integer values
};

}  // namespace

struct TextureStore::Impl {
    OIIO::TextureSystem* system = nullptr;
    /// This store's own per-thread lookup state. OIIO's implicit thread-local state
    /// (get_perthread_info()) outlives a destroyed TextureSystem and crashes the next store's
    /// lookups on the same threads, so each store creates and destroys its own.
    tbb::enumerable_thread_specific<OIIO::TextureSystem::Perthread*> thread_info;
    std::vector<OIIO::TextureSystem::TextureHandle*> handles;
    std::vector<std::string> files;   ///< what OIIO reads (a converted copy for sRGB images)
    std::vector<PointTexels> texels;  ///< each texture's finest level, for point lookups
    mutable std::mutex error_mutex;
    mutable std::set<std::string> errors;
};

TextureStore::TextureStore() : m_impl(std::make_unique<Impl>()) {
    static std::atomic<uint64_t> serials{0};
    m_serial = ++serials;
    // A private (unshared) system so that tests and renders do not see each other's state.
    m_impl->system = OIIO::TextureSystem::create(false);
    m_impl->system->attribute("automip", 1);
    m_impl->system->attribute("autotile", 64);
    m_impl->system->attribute("accept_untiled", 1);
    m_impl->system->attribute("accept_unmipped", 1);
    m_impl->system->attribute("max_memory_MB", 2048.0f);
}

TextureStore::~TextureStore() {
    for (OIIO::TextureSystem::Perthread* info : m_impl->thread_info)
        if (info) m_impl->system->destroy_thread_info(info);
    m_impl->thread_info.clear();
    OIIO::TextureSystem::destroy(m_impl->system, true);
    if (!m_temp_dir.empty()) {
        std::error_code ec;
        fs::remove_all(m_temp_dir, ec);
    }
}

const std::string& TextureStore::temp_dir() {
    if (m_temp_dir.empty()) m_temp_dir = make_temp_folder("relief");
    return m_temp_dir;
}

static OIIO::TextureOpt::Wrap to_oiio(Wrap w) {
    switch (w) {
        case Wrap::Repeat:
            return TextureOpt::WrapPeriodic;
        case Wrap::Mirror:
            return TextureOpt::WrapMirror;
        case Wrap::Clamp:
            return TextureOpt::WrapClamp;
        case Wrap::Black:
            return TextureOpt::WrapBlack;
    }
    return TextureOpt::WrapPeriodic;
}

TextureId TextureStore::add(const TextureDesc& desc) {
    for (size_t i = 0; i < m_descs.size(); ++i) {
        const TextureDesc& d = m_descs[i];
        if (d.path == desc.path && d.wrap_s == desc.wrap_s && d.wrap_t == desc.wrap_t &&
            d.srgb == desc.srgb)
            return TextureId(i);
    }
    std::error_code ec;
    if (!fs::is_regular_file(desc.path, ec))
        throw InputError(
            desc.path + ": " +
            (fs::exists(desc.path, ec) ? "not a regular file" : "image file not found"));

    // A JPEG cut off part-way decodes without an error (libjpeg only warns and fills the rest
    // with grey), so its end is checked on the bytes.
    check_not_cut_off(desc.path);
    // Every pixel is read once now, after the header is checked (absurd sizes are refused): a
    // truncated file must fail here, not in the middle of a render.
    const ImagePixels image = read_image_pixels(desc.path, [&](const ImagePixels& h) {
        check_image_size(desc.path, h.width, h.height, h.full_width, h.full_height, h.depth,
                         kMaxTextureSize, kMaxTexturePixels);
        if (h.channels.size() < 1 || h.channels.size() > 4)
            throw InputError(desc.path + ": " + std::to_string(h.channels.size()) +
                             " channels; textures need 1 to 4");
    });
    const int nchannels = int(image.channels.size());

    std::string file = desc.path;
    if (desc.srgb) {
        // OIIO 2.4 filters stored values; decode sRGB before filtering by converting the image
        // once into a linear, tiled, MIP-mapped half-float texture.
        OIIO::ImageBuf buf(
            OIIO::ImageSpec(image.width, image.height, nchannels, OIIO::TypeDesc::FLOAT));
        buf.set_pixels(buf.roi(), OIIO::TypeDesc::FLOAT, image.pixels.data());
        const int colour_channels = std::min(nchannels, 3);
        const OIIO::ROI roi = buf.roi();
        for (OIIO::ImageBuf::Iterator<float> it(buf, roi); !it.done(); ++it)
            for (int c = 0; c < colour_channels; ++c) it[c] = srgb_to_linear(it[c]);
        OIIO::ImageSpec config;
        config.attribute("maketx:filtername", "box");
        config.attribute("wrapmodes", "periodic,periodic");
        config.format = OIIO::TypeDesc::HALF;
        file = (fs::path(temp_dir()) / ("tex" + std::to_string(m_descs.size()) + ".exr")).string();
        if (!OIIO::ImageBufAlgo::make_texture(OIIO::ImageBufAlgo::MakeTxTexture, buf, file, config))
            throw InputError(desc.path +
                             ": cannot convert to a linear texture: " + OIIO::geterror());
    }
    OIIO::TextureSystem::Perthread*& thread_info = m_impl->thread_info.local();
    if (!thread_info) thread_info = m_impl->system->create_thread_info();
    OIIO::TextureSystem::TextureHandle* handle =
        m_impl->system->get_texture_handle(OIIO::ustring(file), thread_info);
    if (!handle) throw InputError(desc.path + ": cannot open as a texture");
    m_impl->handles.push_back(handle);
    m_impl->files.push_back(file);
    m_impl->texels.emplace_back().set(image, desc.wrap_s, desc.wrap_t, desc.srgb);
    m_descs.push_back(desc);
    m_channels.push_back(nchannels);
    return TextureId(m_descs.size() - 1);
}

TextureId TextureStore::add_image(const std::string& name, int width, int height, int channels,
                                  const std::vector<float>& pixels, Wrap wrap_s, Wrap wrap_t) {
    if (width <= 0 || height <= 0 || channels < 1 || channels > 4 ||
        pixels.size() != size_t(width) * size_t(height) * size_t(channels))
        throw InputError(name + ": inconsistent in-memory image");
    OIIO::ImageBuf buf(OIIO::ImageSpec(width, height, channels, OIIO::TypeDesc::FLOAT));
    buf.set_pixels(buf.roi(), OIIO::TypeDesc::FLOAT, pixels.data());
    OIIO::ImageSpec config;
    config.attribute("maketx:filtername", "box");
    config.format = OIIO::TypeDesc::FLOAT;
    const std::string file =
        (fs::path(temp_dir()) / ("image" + std::to_string(m_descs.size()) + ".exr")).string();
    if (!OIIO::ImageBufAlgo::make_texture(OIIO::ImageBufAlgo::MakeTxTexture, buf, file, config))
        throw InputError(name + ": cannot write the texture: " + OIIO::geterror());
    OIIO::TextureSystem::Perthread*& thread_info = m_impl->thread_info.local();
    if (!thread_info) thread_info = m_impl->system->create_thread_info();
    OIIO::TextureSystem::TextureHandle* handle =
        m_impl->system->get_texture_handle(OIIO::ustring(file), thread_info);
    if (!handle) throw InputError(name + ": cannot open as a texture");
    TextureDesc desc;
    desc.path = name;
    desc.wrap_s = wrap_s;
    desc.wrap_t = wrap_t;
    m_impl->handles.push_back(handle);
    m_impl->files.push_back(file);
    m_impl->texels.emplace_back().set(width, height, channels, pixels, wrap_s, wrap_t);
    m_descs.push_back(desc);
    m_channels.push_back(channels);
    return TextureId(m_descs.size() - 1);
}

namespace {

/// The last lookup of this thread: a hit reads one texture for several parameters (glTF's
/// metallic and roughness share a texture, and so may occlusion), and those read it once.
struct LastLookup {
    uint64_t store = 0;  ///< TextureStore::m_serial (a new store may reuse a freed one's address)
    TextureId id = kNoTexture;
    vec2 uv{0.0f}, duv_dx{0.0f}, duv_dy{0.0f};
    vec4 value{0.0f};
};
thread_local LastLookup t_last_lookup;

}  // namespace

vec4 TextureStore::sample(TextureId id, vec2 uv, vec2 duv_dx, vec2 duv_dy) const {
    LastLookup& last = t_last_lookup;
    if (last.store == m_serial && last.id == id && last.uv == uv && last.duv_dx == duv_dx &&
        last.duv_dy == duv_dy)
        return last.value;
    const vec4 value = counted_lookup(t_lookups.texture, t_lookups.texture_ns,
                                      [&] { return lookup(id, uv, duv_dx, duv_dy); });
    last.store = m_serial;
    last.id = id;
    last.uv = uv;
    last.duv_dx = duv_dx;
    last.duv_dy = duv_dy;
    last.value = value;
    return value;
}

vec4 TextureStore::lookup(TextureId id, vec2 uv, vec2 duv_dx, vec2 duv_dy) const {
    const TextureDesc& d = m_descs[size_t(id)];
    TextureOpt opt;
    opt.swrap = to_oiio(d.wrap_s);
    opt.twrap = to_oiio(d.wrap_t);
    const int n = m_channels[size_t(id)];
    float result[4] = {0, 0, 0, 1};
    bool ok = true;
    if (duv_dx == vec2(0.0f) && duv_dy == vec2(0.0f)) {
        // A zero footprint is a point lookup (TextureFilter::Point, and rays without
        // differentials): bilinear on the finest level, from memory.
        m_impl->texels[size_t(id)].lookup(uv, result);
    } else {
        OIIO::TextureSystem::Perthread*& thread_info = m_impl->thread_info.local();
        if (!thread_info) thread_info = m_impl->system->create_thread_info();
        ok = m_impl->system->texture(m_impl->handles[size_t(id)], thread_info, opt, uv.x, uv.y,
                                     duv_dx.x, duv_dx.y, duv_dy.x, duv_dy.y, n, result);
    }
    if (!ok) {
        const std::string message = m_impl->system->geterror();
        std::lock_guard<std::mutex> lock(m_impl->error_mutex);
        m_impl->errors.insert(d.path + ": " + message);
        return vec4(1, 0, 1, 1);
    }
    if (n == 1) return vec4(result[0], result[0], result[0], 1.0f);
    if (n == 2) return vec4(result[0], result[0], result[0], result[1]);
    return vec4(result[0], result[1], result[2], n == 4 ? result[3] : 1.0f);
}

void TextureStore::read_pixels(TextureId id, int& width, int& height, int& channels,
                               std::vector<float>& pixels) const {
    ImagePixels image;
    try {
        image = read_image_pixels(m_impl->files[size_t(id)]);
    } catch (const InputError& e) {
        throw InputError(m_descs[size_t(id)].path + ": cannot read image: " + e.what());
    }
    width = image.width;
    height = image.height;
    channels = int(image.channels.size());
    pixels = std::move(image.pixels);
}

void TextureStore::read_rgb(TextureId id, int& width, int& height, std::vector<float>& rgb) const {
    int n = 0;
    std::vector<float> all;
    read_pixels(id, width, height, n, all);
    rgb.resize(size_t(width) * height * 3);
    for (size_t i = 0; i < size_t(width) * height; ++i)
        for (int c = 0; c < 3; ++c) rgb[i * 3 + c] = all[i * n + (n >= 3 ? c : 0)];
}

std::vector<std::string> TextureStore::take_errors() const {
    std::lock_guard<std::mutex> lock(m_impl->error_mutex);
    return {m_impl->errors.begin(), m_impl->errors.end()};
}

}  // namespace relief
