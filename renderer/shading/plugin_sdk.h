// renderer/shading/plugin_sdk.h: the one header a plugin library outside Relief's tree includes
// (docs/extending.md). It brings the BSDF and detail interfaces (plugin.h), the parameter schema
// (params.h), texture parameters (texture_param.h), sampling warps (sampling.h, microfacet.h), the
// shared height field and its techniques (height_source.h, height_detail.h), and
// makes RELIEF_REGISTER_PLUGIN(T) register T when Relief loads the library, not at the library's
// static initialisation: Relief first checks the API version and layout fingerprint
// (plugin_abi.h), and a library built against other headers registers nothing.
//
//     #include "renderer/shading/plugin_sdk.h"
//     class MyBsdf : public relief::BsdfPlugin { ... static relief::PluginInfo info(); ... };
//     RELIEF_REGISTER_PLUGIN(MyBsdf);
//
// Built as a shared library (CMake: add_library(my MODULE ...), target_link_libraries(my
// PRIVATE Relief::plugin_sdk)) it links against nothing: its references to Relief resolve
// against the `relief` program (or the Python module) that loads it.
#pragma once

#include <vector>

#include "materials/detail/height_detail.h"
#include "renderer/math/sampling.h"
#include "renderer/shading/height_source.h"
#include "renderer/shading/microfacet.h"
#include "renderer/shading/plugin.h"
#include "renderer/shading/plugin_abi.h"
#include "renderer/shading/texture_param.h"

#ifndef RELIEF_VERSION  // Relief::plugin_sdk defines it; "" when built without it
#define RELIEF_VERSION ""
#endif
#define RELIEF_PLUGIN_HIDDEN __attribute__((visibility("hidden")))

namespace relief::sdk {

/// This library's plugins, until Relief asks for them (hidden: every library has its own).
RELIEF_PLUGIN_HIDDEN inline std::vector<PluginEntry>& pending_plugins() {
    static std::vector<PluginEntry> entries;
    return entries;
}

struct RELIEF_PLUGIN_HIDDEN PendingPlugin {
    explicit PendingPlugin(PluginEntry entry) { pending_plugins().push_back(std::move(entry)); }
};

RELIEF_PLUGIN_HIDDEN inline void register_pending(PluginRegistry& registry, const char* origin) {
    registry.add_library(origin, pending_plugins());
}

}  // namespace relief::sdk

/// The library's entry point (weak: every source file that includes this header defines it,
/// and the linker keeps one).
extern "C" __attribute__((weak, visibility("default"))) const ::relief::PluginLibraryInfo*
relief_plugin_library() {
    static const ::relief::PluginLibraryInfo info{RELIEF_PLUGIN_API_VERSION,
                                                  ::relief::plugin_abi_fingerprint(),
                                                  RELIEF_VERSION, &::relief::sdk::register_pending};
    return &info;
}

#undef RELIEF_REGISTER_PLUGIN
#define RELIEF_REGISTER_PLUGIN(T)                                                       \
    static const ::relief::sdk::PendingPlugin relief_pending_##T(::relief::PluginEntry{ \
        &T::info,                                                                       \
        [](const ::relief::Params& p) {                                                 \
            return std::shared_ptr<::relief::Plugin>(std::make_shared<T>(p));           \
        },                                                                              \
        ""})
