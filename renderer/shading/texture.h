// renderer/shading/texture.h: image textures through OpenImageIO's TextureSystem.
//
// Every lookup carries uv derivatives (du/dx, dv/dx, du/dy, dv/dy) so filtered lookups with
// ray differentials need no interface change. Wrap modes are always set explicitly (never the
// file's default, which maketx writes as black). UVs are glTF's: (0,0) is the image's
// top-left, which is also OIIO's (s,t) convention, so nothing is flipped.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "renderer/math/math.h"

namespace relief {

/// A texture parameter's uv set and where the parameter was given (its JSON path).
struct UvRead {
    int set = 0;
    std::string path;
};

using TextureId = int;
inline constexpr TextureId kNoTexture = -1;

/// How many TEXCOORD_n sets a mesh keeps (glTF asks for at least two).
inline constexpr int kMaxUvSets = 4;

enum class Wrap { Repeat, Mirror, Clamp, Black };

/// What to load and how to read it.
struct TextureDesc {
    std::string path;  ///< absolute or relative to the working directory
    Wrap wrap_s = Wrap::Repeat;
    Wrap wrap_t = Wrap::Repeat;
    bool srgb = false;  ///< decode the sRGB transfer function (base colour only)
};

/// Size limits applied before any pixel is read (absurd headers are rejected).
inline constexpr int kMaxTextureSize = 32768;
inline constexpr long long kMaxTexturePixels = 1LL << 28;

/// Owns the OIIO TextureSystem and the table of registered textures. Thread-safe lookups.
class TextureStore {
  public:
    TextureStore();
    ~TextureStore();
    TextureStore(const TextureStore&) = delete;
    TextureStore& operator=(const TextureStore&) = delete;

    /// Registers a texture after checking that the file exists and its header is sane.
    /// Identical descriptions share one id. Throws InputError naming the file on failure.
    TextureId add(const TextureDesc& desc);

    /// Registers an image computed in memory (procedural maps): `pixels` holds width x height
    /// x channels floats, row by row from the top. It is written once as a tiled, MIP-mapped
    /// float texture in temp_dir(); `name` stands for the file in messages. Stored raw (linear).
    TextureId add_image(const std::string& name, int width, int height, int channels,
                        const std::vector<float>& pixels, Wrap wrap_s, Wrap wrap_t);

    /// Filtered RGBA lookup. Missing channels: grey images fill RGB, alpha defaults to 1.
    /// On a read failure returns magenta and records the error (see take_errors()). The
    /// same lookup as the thread's last one (same store, texture, uv and derivatives) returns
    /// its value without looking again.
    vec4 sample(TextureId id, vec2 uv, vec2 duv_dx, vec2 duv_dy) const;

    /// Full-resolution pixels of a texture, all its channels interleaved, rows from the top
    /// (heights for bump mapping read them once; lookups then need no TextureSystem).
    void read_pixels(TextureId id, int& width, int& height, int& channels,
                     std::vector<float>& pixels) const;
    /// Full-resolution linear RGB pixels of a texture (for environment importance sampling).
    void read_rgb(TextureId id, int& width, int& height, std::vector<float>& rgb) const;

    const TextureDesc& desc(TextureId id) const { return m_descs.at(size_t(id)); }
    int channels(TextureId id) const { return m_channels.at(size_t(id)); }
    size_t size() const { return m_descs.size(); }

    /// A private folder for images that only exist in memory (GLB buffers, data: URIs),
    /// created on first use and removed with the store.
    const std::string& temp_dir();

    /// Read errors met during rendering (each once), for the final report.
    std::vector<std::string> take_errors() const;

  private:
    /// sample() without its memory of the thread's last lookup.
    vec4 lookup(TextureId id, vec2 uv, vec2 duv_dx, vec2 duv_dy) const;
    struct Impl;
    std::unique_ptr<Impl> m_impl;
    std::vector<TextureDesc> m_descs;
    std::vector<int> m_channels;
    std::string m_temp_dir;
    uint64_t m_serial = 0;  ///< distinct for every store made in this process
};

}  // namespace relief
