// renderer/shading/texture.cpp: TextureStore on OpenImageIO's TextureSystem.
#include "renderer/shading/texture.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/texture.h>
#include <tbb/enumerable_thread_specific.h>
#include <unistd.h>

#include <filesystem>
#include <mutex>
#include <set>

#include "renderer/util/error.h"
#include "renderer/util/image_end.h"
#include "renderer/util/image_read.h"
#include "renderer/util/image_size.h"

namespace relief {

namespace fs = std::filesystem;
using OIIO::TextureOpt;

struct TextureStore::Impl {
    OIIO::TextureSystem* system = nullptr;
    /// This store's own per-thread lookup state. OIIO's implicit thread-local state
    /// (get_perthread_info()) outlives a destroyed TextureSystem and crashes the next store's
    /// lookups on the same threads, so each store creates and destroys its own.
    tbb::enumerable_thread_specific<OIIO::TextureSystem::Perthread*> thread_info;
    std::vector<OIIO::TextureSystem::TextureHandle*> handles;
    std::vector<std::string> files;  ///< what OIIO reads (a converted copy for sRGB images)
    mutable std::mutex error_mutex;
    mutable std::set<std::string> errors;
};

TextureStore::TextureStore() : m_impl(std::make_unique<Impl>()) {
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
    if (m_temp_dir.empty()) {
        std::string pattern = (fs::temp_directory_path() / "relief-XXXXXX").string();
        if (!mkdtemp(pattern.data()))
            throw InputError("cannot create a temporary folder in " +
                             fs::temp_directory_path().string());
        m_temp_dir = pattern;
    }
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
    m_descs.push_back(desc);
    m_channels.push_back(channels);
    return TextureId(m_descs.size() - 1);
}

vec4 TextureStore::sample(TextureId id, vec2 uv, vec2 duv_dx, vec2 duv_dy) const {
    const TextureDesc& d = m_descs[size_t(id)];
    TextureOpt opt;
    opt.swrap = to_oiio(d.wrap_s);
    opt.twrap = to_oiio(d.wrap_t);
    // A zero footprint is a point lookup (TextureFilter::Point, and rays without differentials):
    // bilinear on the finest level. (OIIO's default would be bicubic there.)
    if (duv_dx == vec2(0.0f) && duv_dy == vec2(0.0f)) {
        opt.interpmode = TextureOpt::InterpBilinear;
        opt.mipmode = TextureOpt::MipModeNoMIP;
    }
    const int n = m_channels[size_t(id)];
    float result[4] = {0, 0, 0, 1};
    OIIO::TextureSystem::Perthread*& thread_info = m_impl->thread_info.local();
    if (!thread_info) thread_info = m_impl->system->create_thread_info();
    const bool ok =
        m_impl->system->texture(m_impl->handles[size_t(id)], thread_info, opt, uv.x, uv.y, duv_dx.x,
                                duv_dx.y, duv_dy.x, duv_dy.y, n, result);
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
