// tests/plugin_libraries/wrong_layout.cpp: a library with the right API version whose headers
// laid the interface out differently (another fingerprint).
#include "renderer/shading/plugin_abi.h"

extern "C" __attribute__((visibility("default"))) const relief::PluginLibraryInfo*
relief_plugin_library() {
    static const relief::PluginLibraryInfo info{RELIEF_PLUGIN_API_VERSION,
                                                relief::plugin_abi_fingerprint() ^ 1u, "", nullptr};
    return &info;
}
