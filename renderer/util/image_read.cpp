// renderer/util/image_read.cpp
#include "renderer/util/image_read.h"

#include <OpenImageIO/imageio.h>

#include "renderer/util/error.h"

namespace relief {

namespace {

/// OIIO's messages can span lines ("PNG read error: ...\nPNG library error"): one line.
std::string one_line(std::string text) {
    while (!text.empty() && text.back() == '\n') text.pop_back();
    for (size_t at = text.find('\n'); at != std::string::npos; at = text.find('\n', at))
        text.replace(at, 1, "; ");
    return text;
}

}  // namespace

ImagePixels read_image_pixels(const std::string& path,
                              const std::function<void(const ImagePixels& header)>& check_size) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) throw InputError(path + ": cannot read image: " + one_line(OIIO::geterror()));
    const OIIO::ImageSpec& spec = in->spec();
    ImagePixels img;
    img.width = spec.width;
    img.height = spec.height;
    img.full_width = spec.full_width;
    img.full_height = spec.full_height;
    img.depth = spec.depth;
    img.channels = spec.channelnames;
    if (spec.channelformats.empty() && spec.format == OIIO::TypeDesc::UINT8)
        img.bits = 8;
    else if (spec.channelformats.empty() && spec.format == OIIO::TypeDesc::UINT16)
        img.bits = 16;
    if (check_size) check_size(img);
    if (spec.nchannels < 1 || spec.width < 1 || spec.height < 1)
        throw InputError(path + ": the image has no pixels");
    img.pixels.resize(size_t(spec.width) * size_t(spec.height) * size_t(spec.depth) *
                      size_t(spec.nchannels));
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, img.pixels.data())) {
        std::string why = one_line(in->geterror());
        if (why.empty()) why = "its pixels do not decode";
        throw InputError(path + ": cannot read image: " + why);
    }
    // Some readers report a premature end only through the error state.
    if (in->has_error())
        throw InputError(path + ": cannot read image: " + one_line(in->geterror()));
    in->close();
    return img;
}

}  // namespace relief
