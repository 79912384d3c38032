// renderer/util/image_read.h: every pixel of an image file, as floats, straight from the file.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace relief {

/// The first subimage's first MIP level of `path`: its size, channel names and pixels (rows
/// from the top, channels interleaved). Read through OIIO's ImageInput, not an ImageBuf on
/// the file name: an ImageBuf keeps the header in OIIO's process-wide ImageCache, keyed by the
/// name, so a file rewritten under the same name (a compare unit rendered again) would be
/// decoded with the older header's size, past the end of its buffer. `check_size` runs on the
/// header before any pixel is decoded (absurd sizes are refused there). InputError naming
/// the file when it cannot be read or decoded.
struct ImagePixels {
    int width = 0, height = 0, full_width = 0, full_height = 0, depth = 1;
    std::vector<std::string> channels;
    /// Bits per channel value as stored in the file: 8 or 16 for integer images (the floats
    /// are then exactly k / 255 or k / 65535), 32 for anything else.
    int bits = 32;
    std::vector<float> pixels;
};
ImagePixels read_image_pixels(
    const std::string& path, const std::function<void(const ImagePixels& header)>& check_size = {});

}  // namespace relief
