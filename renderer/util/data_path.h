// renderer/util/data_path.h: where the shared assets live that some shipped scenes use (the
// Khronos glTF samples and the ambientCG texture sets: docs/scene-format.md#shared-data).
#pragma once

#include <string>

namespace relief {

/// The folder of the shared assets: the environment variable RELIEF_DATA when it is set, else
/// the build's default (CMake's RELIEF_DATA_DIR, the data folder beside the source tree).
std::string data_folder();

/// A file name as written in a scene file, with a leading "$RELIEF_DATA/" replaced by
/// data_folder(). Other names are returned as they are. Throws InputError, saying what to set
/// and what the folder must hold, when the folder does not exist.
std::string expand_data_path(const std::string& file);

}  // namespace relief
