// renderer/util/data_path.cpp
#include "renderer/util/data_path.h"

#include <cstdlib>
#include <filesystem>

#include "renderer/util/error.h"

namespace relief {

namespace {
constexpr const char* kPrefix = "$RELIEF_DATA/";
}

std::string data_folder() {
    if (const char* env = std::getenv("RELIEF_DATA"); env && *env) return env;
    return RELIEF_DATA_DIR;
}

std::string expand_data_path(const std::string& file) {
    const std::string prefix = kPrefix;
    if (file.compare(0, prefix.size(), prefix) != 0) return file;
    const std::string folder = data_folder();
    std::error_code ec;
    if (!std::filesystem::is_directory(folder, ec))
        throw InputError(
            file + ": the shared data folder " + folder +
            " does not exist; set RELIEF_DATA to the folder that holds the shared assets "
            "(gltf/: the Khronos glTF sample models, textures/: the ambientCG texture sets; "
            "docs/scene-format.md, \"Shared data\")");
    return (std::filesystem::path(folder) / file.substr(prefix.size())).string();
}

}  // namespace relief
