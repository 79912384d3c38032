// fuzz/fuzz_scene_file.cpp: the scene reader (renderer/scene/scene_file.cpp) on any bytes, in
// a folder holding the glTF fixtures (so that objects can load real files). Bad input must end
// in an InputError; a crash, a sanitizer report, any other exception or a hang is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz/fuzz_common.h"
#include "renderer/scene/scene_file.h"
#include "renderer/util/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    relief::fuzz::scratch(RELIEF_FUZZ_FIXTURES "/gltf");
    const std::string path = (relief::fuzz::scratch() / "scene.json").string();
    try {
        relief::parse_scene_file(std::string(reinterpret_cast<const char*>(data), size), path);
    } catch (const relief::InputError&) {
    }
    return 0;
}
