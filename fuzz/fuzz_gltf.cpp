// fuzz/fuzz_gltf.cpp: the glTF/GLB loader with its checks (renderer/scene/gltf_loader.cpp,
// gltf_validate.cpp), as `relief render model.gltf` loads a file: validation, decoding, tangent
// generation. The input is a .glb when it starts with GLB's magic, else a .gltf beside the
// fixtures' buffers and images.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "fuzz/fuzz_common.h"
#include "renderer/scene/load.h"
#include "renderer/util/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    relief::fuzz::scratch(RELIEF_FUZZ_FIXTURES "/gltf");
    const bool glb = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
    const std::string path =
        relief::fuzz::write_input(glb ? "model.glb" : "model.gltf", data, size);
    try {
        relief::load_scene(path);
    } catch (const relief::InputError&) {
    }
    return 0;
}
