// renderer/shading/plugin_abi.h: what Relief and a plugin library check of each other before
// the library registers anything: the plugin API version and a fingerprint of the interface's
// layout, both compiled into each side from its own copy of the headers.
#pragma once

#include <cstdint>

#include "renderer/shading/height_source.h"
#include "renderer/shading/plugin.h"

/// The plugin interface's version: raised whenever a change to the headers a plugin includes
/// (plugin.h, params.h, shading_point.h, height_source.h, ...) breaks plugins built before it.
#define RELIEF_PLUGIN_API_VERSION 1

namespace relief {

/// The sizes of the types that cross between Relief and a plugin, and the C++ library's ABI,
/// folded into one number (FNV-1a): a plugin compiled against headers whose layouts differ from
/// Relief's has another fingerprint even when nobody raised the version.
constexpr uint64_t plugin_abi_fingerprint() {
    const uint64_t parts[] = {
        sizeof(ShadingPoint),
        sizeof(ReliefShell),
        sizeof(BsdfInstance),
        sizeof(BsdfSample),
        sizeof(PluginInfo),
        sizeof(ParamSpec),
        sizeof(PluginEntry),
        sizeof(Params),
        sizeof(TextureParam),
        sizeof(HeightSample),
        sizeof(HeightSource),
        sizeof(DisplacementSpec),
        sizeof(DetailNeeds),
        sizeof(nlohmann::json),
        sizeof(std::string),
        alignof(ShadingPoint),
        uint64_t(BsdfInstance::kMaxFloats),
        uint64_t(kMaxUvSets),
#ifdef _GLIBCXX_USE_CXX11_ABI
        uint64_t(_GLIBCXX_USE_CXX11_ABI) + 100,
#endif
    };
    uint64_t h = 14695981039346656037ull;
    for (uint64_t p : parts) {
        h ^= p;
        h *= 1099511628211ull;
    }
    return h;
}

/// What a plugin library's entry point `relief_plugin_library` returns (plugin_sdk.h defines it).
/// Its first three fields keep their places in every version, so that any Relief can read them.
struct PluginLibraryInfo {
    int api_version = 0;
    uint64_t abi = 0;
    const char* relief_version = "";  ///< the Relief whose headers built the library
    /// Hands the library's plugins to the registry (PluginRegistry::add_library); called only
    /// when the version and fingerprint match.
    void (*register_plugins)(PluginRegistry& registry, const char* origin) = nullptr;
};

/// The entry point's name and type.
#define RELIEF_PLUGIN_ENTRY_POINT "relief_plugin_library"
using PluginLibraryEntryPoint = const PluginLibraryInfo* (*)();

}  // namespace relief
