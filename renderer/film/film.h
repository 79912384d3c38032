// renderer/film/film.h: the image being rendered (beauty + AOV layers) and its EXR/PNG output.
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "renderer/math/math.h"

namespace relief {

/// What one camera sample records: radiance, coverage and first-hit attributes.
struct SampleRecord {
    Color radiance{0.0f};
    float coverage = 0.0f;  ///< 1 when the camera ray hit (visible) geometry
    vec3 normal{0.0f}, geonormal{0.0f}, tangent{0.0f}, position{0.0f};
    vec2 uv{0.0f};
    float depth = 0.0f;      ///< camera distance of the visible point
    float pom_depth = 0.0f;  ///< parallax/POM: how far beyond the base hit that point lies
    Color albedo{0.0f};
};

/// One named layer of the output, e.g. {"normal", {"X","Y","Z"}}; "" is the beauty layer.
struct Layer {
    std::string name;
    std::vector<std::string> channels;
};

/// 128-bit integers (GCC and Clang's extension), for exact sums.
__extension__ using int128 = __int128;
__extension__ using uint128 = unsigned __int128;

/// The exact sums of one pixel's samples, channel by channel (beauty and coverage over every
/// sample, the attribute layers over the samples that hit), so that sums of parts of the
/// samples add up to the same bits in any order and grouping: the parts of `relief render
/// --spp-range` merge to exactly the pixel one process renders. (Float sums would depend on
/// where a range starts.) The samples come in blocks of kBlock consecutive samples, block k
/// holding samples [k kBlock, (k + 1) kBlock) of the pixel (the last one may be short): a
/// block is summed in float, in order, and its sums are added in 64.64 fixed point (a 128-bit
/// integer: 2^-64 steps, magnitudes clamped to 2^40), where order does not matter. Parts must
/// therefore start and end on block boundaries. With spp at most 2^20 no sum can overflow:
/// 2^20 * 2^40 * 2^64 < 2^127.
struct PixelSums {
    static constexpr int kChannels = 4 + 19;  ///< beauty RGBA, then the attribute layers
    static constexpr int kBlock = 16;         ///< samples summed in float before fixed point
    int128 sum[kChannels] = {};
    uint32_t samples = 0;  ///< samples added
    uint32_t hits = 0;     ///< of them, samples that hit geometry (coverage > 0)

    /// Adds one block: `count` (at most kBlock) consecutive samples starting at a multiple
    /// of kBlock.
    void add_block(const SampleRecord* s, int count);
    /// add_block() of `count` samples starting at a multiple of kBlock, block by block.
    void add(const SampleRecord* s, int count) {
        for (int k = 0; k < count; k += kBlock) add_block(s + k, std::min(kBlock, count - k));
    }
    void add(const PixelSums& other);
    /// The means (0 where no sample, or no hit for the attributes), in layers() order.
    void resolve(float out[kChannels]) const;

    /// `v` in 64.64 fixed point: truncated toward zero below 2^-64, clamped to +-2^40; 0 for a
    /// NaN (the renderer adds NaN samples as black before they get here).
    static int128 to_fixed(float v);
    /// `fixed` / 2^64 / `count` as a float, within a float's rounding (0 when count is 0).
    static float mean(int128 fixed, uint32_t count);
};

/// The rows [begin, end) a film holds; end -1 means to the bottom of the image.
using RowRange = std::pair<int, int>;

/// The pixels of an image, or of a band of its rows: the means of every layer, and with
/// `keep_sums`, the exact sums they come from (for a part that covers a range of samples).
class Film {
  public:
    Film(int width, int height, RowRange rows = {0, -1}, bool keep_sums = false);
    int width() const { return m_width; }
    /// The whole image's height (the film may hold only rows [row_begin(), row_end())).
    int height() const { return m_height; }
    int row_begin() const { return m_row_begin; }
    int row_end() const { return m_row_end; }
    int rows() const { return m_row_end - m_row_begin; }

    /// Makes the film hold rows `rows` instead, keeping its memory (for the next band of a
    /// render; at most as many rows as it was made with). Their pixels are not cleared.
    void set_rows(RowRange rows);
    /// Sets pixel (x, y), a row this film holds, to the means of `sums` (and keeps the sums).
    /// Not thread-safe per pixel; tiles own their pixels.
    void set(int x, int y, const PixelSums& sums);
    bool keeps_sums() const { return !m_sums.empty(); }
    /// The sums set at (x, y); only when keeps_sums().
    const PixelSums& sums(int x, int y) const { return m_sums[index(x, y)]; }
    /// Sets the beauty's alpha to 1 everywhere (an opaque image: `--background black`).
    void make_opaque();

    /// Every layer, beauty first, and its channels (channel-major per pixel).
    static const std::vector<Layer>& layers();
    /// The EXR names of every channel in that order: "R", ..., "normal.X", ...
    static const std::vector<std::string>& channel_names();
    /// Interleaved float pixels of all channels of all layers (layers() order), of the rows
    /// the film holds.
    const std::vector<float>& pixels() const { return m_pixels; }
    std::vector<float>& pixels() { return m_pixels; }
    int channel_count() const { return m_channels; }
    /// What rendering and writing `rows` rows of a `width`-wide image takes at most: the film
    /// (every channel, and the exact sums with `keep_sums`), its PNG preview and the EXR
    /// library's conversion buffer.
    static double bytes_needed(int width, int rows, bool keep_sums = false);
    /// Value of channel `c` (index into the flattened channel list) at (x, y), a row the film
    /// holds.
    float at(int x, int y, int c) const { return m_pixels[index(x, y) * m_channels + c]; }

  private:
    size_t index(int x, int y) const { return size_t(y - m_row_begin) * m_width + x; }
    int m_width, m_height, m_row_begin, m_row_end, m_channels;
    std::vector<float> m_pixels;
    std::vector<PixelSums> m_sums;
};

/// The camera of a render as OpenEXR's standard attributes hold it, in glm's column-vector
/// form: worldToCamera (camera space: +x right, +y up, +z the viewing direction, left-handed)
/// and worldToNDC (after dividing by w: x right and y down across the display window, (0, 0)
/// its top-left corner and (1, 1) its bottom-right one).
struct ExrCameraMatrices {
    mat4 world_to_camera{1.0f};
    mat4 world_to_ndc{1.0f};
};

/// Writes the film as one layered EXR (temporary file then rename), with `metadata` as string
/// attributes in the header ("relief:scene", ...) and, when given, the camera's matrices.
/// `half` selects the pixel type of the beauty and the directions; position and depth are
/// always 32-bit float (half keeps 11 bits: 4 mm steps 10 m away), and with half a layer
/// holding a value beyond half's range (65504) is written as float, not as infinities.
/// A film of a band of rows is written as an EXR whose data window is that band of the full
/// display window (a band of `relief render --tile`).
void write_exr(const Film& film, const std::string& path, bool half,
               const std::map<std::string, std::string>& metadata,
               const ExrCameraMatrices* camera = nullptr);

/// Which channels of an EXR of `film` are 32-bit float, the others being half (write_exr's
/// rule): all without `half`; with it, position and depth, and the layers holding a value
/// beyond half's range.
std::vector<bool> exr_float_channels(const Film& film, bool half);
/// The rule for an image written band by band, before its values are known: with `half`,
/// only the unit directions (normal, geonormal, tangent) are half.
std::vector<bool> streamed_exr_float_channels(bool half);

/// An EXR written band by band, top to bottom, holding one band in memory at a time. It
/// writes `file` (a temporary file of write_atomically) and names `path` in its errors. With
/// `rows`, the file holds only those rows of the image (its data window).
class ExrWriter {
  public:
    ExrWriter(const std::string& file, const std::string& path, int width, int height,
              const std::vector<bool>& float_channels,
              const std::map<std::string, std::string>& metadata,
              const ExrCameraMatrices* camera = nullptr, RowRange rows = {0, -1});
    ~ExrWriter();
    ExrWriter(const ExrWriter&) = delete;
    ExrWriter& operator=(const ExrWriter&) = delete;
    /// Writes the film's rows, which must start where the last band ended.
    void write(const Film& band);
    /// Writes float pixels of rows [y, y + rows) laid out as Film::pixels().
    void write(int y, int rows, const float* pixels);
    /// Finishes the file; throws (naming `path`) when it could not be written whole.
    void close();

  private:
    struct Impl;
    std::unique_ptr<Impl> m;
};

/// Writes the bands of a render on a thread of its own while the next band renders: hand()
/// takes a finished band (swapping the film with a spare of the same size, which the render
/// goes on with) and returns at once unless the previous band is still being written. The
/// write's exceptions come back from the next hand() or from finish().
class BackgroundBandWriter {
  public:
    BackgroundBandWriter(const Film& like, std::function<void(const Film&)> write);
    ~BackgroundBandWriter();
    BackgroundBandWriter(const BackgroundBandWriter&) = delete;
    BackgroundBandWriter& operator=(const BackgroundBandWriter&) = delete;
    void hand(Film& band);
    /// Waits for the last band to be written.
    void finish();

  private:
    struct Impl;
    std::unique_ptr<Impl> m;
};

/// An sRGB 8-bit PNG preview of the beauty written band by band, top to bottom, into `file`
/// (a temporary file of write_atomically); errors name `path`.
class PngPreviewWriter {
  public:
    PngPreviewWriter(const std::string& file, const std::string& path, int width, int height,
                     float exposure);
    ~PngPreviewWriter();
    PngPreviewWriter(const PngPreviewWriter&) = delete;
    PngPreviewWriter& operator=(const PngPreviewWriter&) = delete;
    void write(const Film& band);
    void close();

  private:
    struct Impl;
    std::unique_ptr<Impl> m;
};

/// Writes interleaved float pixels with the given channel names (format from the extension),
/// through a temporary file and a rename.
void write_float_image(const std::string& path, int width, int height,
                       const std::vector<std::string>& channels, const float* pixels);
/// Writes interleaved float pixels quantised to `bits` (8 or 16) unsigned integers per channel
/// (values clamped to [0, 1], rounded), for PNG and TIFF; temporary file + rename.
void write_unorm_image(const std::string& path, int width, int height,
                       const std::vector<std::string>& channels, const float* pixels, int bits);
/// Writes interleaved 8-bit RGB pixels (format from the extension), temporary file + rename.
void write_rgb8_image(const std::string& path, int width, int height, const unsigned char* rgb);

/// Writes an sRGB 8-bit PNG preview of the beauty layer at the given exposure (stops).
void write_png_preview(const Film& film, const std::string& path, float exposure);

}  // namespace relief
