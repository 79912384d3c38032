// renderer/film/film.h: the image being rendered (beauty + AOV layers) and its EXR/PNG output.
#pragma once

#include <map>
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

/// Per-pixel accumulation. Beauty and coverage are averaged over all samples; attribute layers
/// over the samples that hit geometry (0 where none did).
class Film {
  public:
    Film(int width, int height);
    int width() const { return m_width; }
    int height() const { return m_height; }

    /// Adds a sample to pixel (x, y). Not thread-safe per pixel; tiles own their pixels.
    void add(int x, int y, const SampleRecord& s);
    /// add() of samples[0, count) to pixel (x, y), in that order (the same sums, bit for bit),
    /// with the pixel's sums held in registers between them.
    void add(int x, int y, const SampleRecord* samples, int count);
    /// Divides the sums (call once, after all samples).
    void resolve();
    /// Sets the beauty's alpha to 1 everywhere (an opaque image: `--background black`).
    void make_opaque();

    /// Every layer, beauty first, and its channels (channel-major per pixel).
    static const std::vector<Layer>& layers();
    /// Interleaved float pixels of all channels of all layers (layers() order).
    const std::vector<float>& pixels() const { return m_pixels; }
    int channel_count() const { return m_channels; }
    /// What rendering and writing a width x height image takes at most: the film (every
    /// channel, sample and hit counts) and its float EXR copy and PNG preview.
    static double bytes_needed(int width, int height);
    /// Value of channel `c` (index into the flattened channel list) at (x, y).
    float at(int x, int y, int c) const {
        return m_pixels[(size_t(y) * m_width + x) * m_channels + c];
    }

  private:
    int m_width, m_height, m_channels;
    std::vector<float> m_pixels;
    std::vector<float> m_samples;  ///< samples per pixel
    std::vector<float> m_hits;     ///< hit samples per pixel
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
/// With `rows` (begin, end), only those rows are written: an EXR whose data window is that
/// band of the full display window (a band of `relief render --tile`).
void write_exr(const Film& film, const std::string& path, bool half,
               const std::map<std::string, std::string>& metadata,
               const ExrCameraMatrices* camera = nullptr, std::pair<int, int> rows = {0, -1});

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
