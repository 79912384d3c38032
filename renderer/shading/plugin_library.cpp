// renderer/shading/plugin_library.cpp: dlopen, the entry point, the checks, the registration.
//
// A library is opened with RTLD_NOW (a missing symbol is an error now, not a crash at the
// first call) and RTLD_LOCAL (its symbols stay its own; two libraries may use the same names
// inside), and is never closed: its plugins' code and the instances created from it live as
// long as the registry. Its references to Relief's functions resolve against the program,
// which exports them (tools/CMakeLists.txt).
#include "renderer/shading/plugin_library.h"

#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <mutex>

#include "renderer/shading/plugin_abi.h"
#include "renderer/util/error.h"

namespace relief {

namespace {

std::mutex g_mutex;
std::vector<std::string> g_loaded;  // canonical paths

std::string located(const std::string& file, const std::string& where) {
    return where.empty() ? file : file + " (" + where + ")";
}

}  // namespace

void load_plugin_library(const std::string& file, const std::string& where) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const std::string name = located(file, where);
    if (!fs::exists(file, ec)) throw InputError("plugin library " + name + ": no such file");
    if (!fs::is_regular_file(file, ec)) throw InputError("plugin library " + name + ": not a file");
    const std::string canonical = fs::canonical(file, ec).string();
    std::lock_guard<std::mutex> lock(g_mutex);
    if (std::find(g_loaded.begin(), g_loaded.end(), canonical) != g_loaded.end()) return;
    void* handle = dlopen(canonical.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
        const char* why = dlerror();
        throw InputError("plugin library " + name +
                         ": cannot load it: " + (why ? why : "unknown error") +
                         " (a plugin library is a shared object built with Relief's plugin SDK; "
                         "an undefined symbol means it was built against another Relief)");
    }
    // dlsym, not a symbol the program might define: the library's own entry point.
    const auto entry =
        reinterpret_cast<PluginLibraryEntryPoint>(dlsym(handle, RELIEF_PLUGIN_ENTRY_POINT));
    if (!entry) {
        dlclose(handle);
        throw InputError("plugin library " + name + " is not a Relief plugin library: it has no `" +
                         RELIEF_PLUGIN_ENTRY_POINT +
                         "` entry point (include renderer/shading/plugin_sdk.h in its sources)");
    }
    const PluginLibraryInfo* info = entry();
    if (!info || info->api_version != RELIEF_PLUGIN_API_VERSION) {
        const int version = info ? info->api_version : 0;
        const std::string built = info && info->relief_version && *info->relief_version
                                      ? std::string(" (Relief ") + info->relief_version + ")"
                                      : "";
        dlclose(handle);
        throw InputError("plugin library " + name + " was built for plugin API version " +
                         std::to_string(version) + built + "; this Relief (" + RELIEF_VERSION +
                         ") has plugin API version " + std::to_string(RELIEF_PLUGIN_API_VERSION) +
                         ": rebuild the library against this Relief's plugin SDK");
    }
    if (info->abi != plugin_abi_fingerprint() || !info->register_plugins) {
        dlclose(handle);
        throw InputError("plugin library " + name +
                         " was built against headers whose plugin interface has another layout "
                         "than this Relief's (same API version " +
                         std::to_string(RELIEF_PLUGIN_API_VERSION) +
                         ", another layout fingerprint): rebuild it against this Relief's "
                         "plugin SDK");
    }
    // From here on the library's code runs: its plugins are registered all or none, and the
    // library stays loaded (a failed registration leaves no entry pointing into it, but its
    // static objects may already point into the program).
    info->register_plugins(PluginRegistry::instance(), canonical.c_str());
    g_loaded.push_back(canonical);
}

void load_plugin_folder(const std::string& folder, const std::string& where) {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (!fs::is_directory(folder, ec))
        throw InputError("plugin folder " + located(folder, where) + ": no such folder");
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(folder, ec))
        if (e.path().extension() == ".so" && e.is_regular_file(ec)) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const std::string& f : files) load_plugin_library(f, where);
}

void load_plugin_path_from_environment() {
    const char* path = std::getenv("RELIEF_PLUGIN_PATH");
    if (!path) return;
    std::string list(path);
    size_t start = 0;
    while (start <= list.size()) {
        const size_t end = std::min(list.find(':', start), list.size());
        const std::string folder = list.substr(start, end - start);
        if (!folder.empty()) load_plugin_folder(folder, "RELIEF_PLUGIN_PATH");
        start = end + 1;
    }
}

std::vector<std::string> loaded_plugin_libraries() {
    std::lock_guard<std::mutex> lock(g_mutex);
    return g_loaded;
}

}  // namespace relief
