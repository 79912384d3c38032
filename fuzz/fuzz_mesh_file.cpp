// fuzz/fuzz_mesh_file.cpp: the OBJ and PLY readers (renderer/scene/obj_loader.cpp,
// ply_loader.cpp) as `relief render` loads a file. The input is a .ply when it starts with
// "ply", else an .obj beside the fixtures' MTL files and images (tests/fixtures/mesh).
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "fuzz/fuzz_common.h"
#include "renderer/scene/load.h"
#include "renderer/util/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    relief::fuzz::scratch(RELIEF_FUZZ_FIXTURES "/mesh");
    const bool ply = size >= 3 && std::memcmp(data, "ply", 3) == 0;
    const std::string path = relief::fuzz::write_input(ply ? "model.ply" : "model.obj", data, size);
    try {
        relief::load_scene(path);
    } catch (const relief::InputError&) {
    }
    return 0;
}
