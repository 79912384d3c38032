// renderer/shading/plugin_library.h: loading plugin libraries (shared libraries built with
// renderer/shading/plugin_sdk.h) into the plugin registry: from RELIEF_PLUGIN_PATH, from
// `--plugins DIR` and from a scene file's "plugins" list.
#pragma once

#include <string>
#include <vector>

namespace relief {

/// Loads one plugin library and registers its plugins. Loading a file again (by any spelling)
/// does nothing. Throws InputError naming the file (and `where`, e.g. a JSON path or an option,
/// when not empty) when the file is missing, is not a shared library, misses a symbol, is not
/// a Relief plugin library, was built for another API version or interface layout, or names
/// a plugin that exists already; then none of its plugins is registered.
void load_plugin_library(const std::string& file, const std::string& where = "");

/// Every `*.so` in `folder`, in name order. Throws InputError when the folder does not exist.
void load_plugin_folder(const std::string& folder, const std::string& where = "");

/// The folders of RELIEF_PLUGIN_PATH (colon-separated; empty entries are skipped).
void load_plugin_path_from_environment();

/// The libraries loaded so far, as loaded (canonical paths).
std::vector<std::string> loaded_plugin_libraries();

}  // namespace relief
