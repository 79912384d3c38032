// renderer/util/image_size.h: refusing absurd image sizes from a file's header, before any
// pixel is decoded or any buffer allocated for it.
#pragma once

#include <string>

#include "renderer/util/error.h"

namespace relief {

/// InputError naming `path` when the data window (width x height) or the display window
/// (full_width x full_height: what OIIO's texture conversion allocates) has a side outside
/// 1..max_side or more than max_pixels pixels, or when the image is a volume (depth > 1).
inline void check_image_size(const std::string& path, int width, int height, int full_width,
                             int full_height, int depth, int max_side, long long max_pixels) {
    auto fits = [&](int w, int h) {
        return w >= 1 && h >= 1 && w <= max_side && h <= max_side && (long long)w * h <= max_pixels;
    };
    const std::string limits = " (1.." + std::to_string(max_side) + " per side, at most " +
                               std::to_string(max_pixels) + " pixels)";
    if (!fits(width, height) || depth > 1)
        throw InputError(path + ": image size " + std::to_string(width) + "x" +
                         std::to_string(height) + (depth > 1 ? "x" + std::to_string(depth) : "") +
                         " is outside the accepted range" + limits);
    if (!fits(full_width, full_height))
        throw InputError(path + ": display window " + std::to_string(full_width) + "x" +
                         std::to_string(full_height) + " is outside the accepted range" + limits);
}

}  // namespace relief
