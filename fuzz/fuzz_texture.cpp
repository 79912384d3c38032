// fuzz/fuzz_texture.cpp: texture loading (renderer/shading/texture.cpp) and image reading
// (renderer/film/image_diff.cpp's read_image, as relief diff, height2normal and lint read
// images) on any bytes, named by the format their first bytes claim (PNG, JPEG, EXR, TIFF,
// HDR), as the files users give Relief are.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "fuzz/fuzz_common.h"
#include "renderer/film/image_diff.h"
#include "renderer/shading/texture.h"
#include "renderer/util/error.h"

namespace {

const char* extension_for(const uint8_t* d, size_t n) {
    auto starts = [&](const char* magic, size_t len) {
        return n >= len && std::memcmp(d, magic, len) == 0;
    };
    if (starts("\x89PNG", 4)) return ".png";
    if (starts("\xFF\xD8", 2)) return ".jpg";
    if (starts("\x76\x2F\x31\x01", 4)) return ".exr";
    if (starts("II*", 3) || starts("MM\0*", 4)) return ".tif";
    if (starts("#?", 2)) return ".hdr";
    return ".png";
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path =
        relief::fuzz::write_input(std::string("texture") + extension_for(data, size), data, size);
    try {
        relief::TextureStore store;
        const relief::TextureId id = store.add(relief::TextureDesc{path});
        (void)store.sample(id, relief::vec2(0.25f, 0.75f), relief::vec2(0.01f, 0.0f),
                           relief::vec2(0.0f, 0.01f));
    } catch (const relief::InputError&) {
    }
    try {
        (void)relief::read_image(path, 4096, 1LL << 22);
    } catch (const relief::InputError&) {
    }
    return 0;
}
