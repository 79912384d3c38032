// tests/plugin_libraries/wrong_version.cpp: a library whose entry point reports another plugin
// API version, as one built against a future Relief's SDK would.
#include "renderer/shading/plugin_abi.h"

extern "C" __attribute__((visibility("default"))) const relief::PluginLibraryInfo*
relief_plugin_library() {
    static const relief::PluginLibraryInfo info{RELIEF_PLUGIN_API_VERSION + 41,
                                                relief::plugin_abi_fingerprint(), "9.9.9", nullptr};
    return &info;
}
