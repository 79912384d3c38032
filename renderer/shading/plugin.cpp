// renderer/shading/plugin.cpp: the plugin registry and plugin creation with located errors.
#include "renderer/shading/plugin.h"

namespace relief {

PluginRegistry& PluginRegistry::instance() {
    static PluginRegistry registry;
    return registry;
}

void PluginRegistry::add(PluginEntry entry) {
    const std::string name = entry.info().name;
    m_entries[name] = std::move(entry);
}

void PluginRegistry::add_library(const std::string& origin, std::vector<PluginEntry> entries) {
    if (entries.empty())
        throw InputError("plugin library " + origin +
                         " registers no plugins (RELIEF_REGISTER_PLUGIN in its sources)");
    std::map<std::string, size_t> seen;
    for (size_t i = 0; i < entries.size(); ++i) {
        const std::string name = entries[i].info().name;
        if (name.empty())
            throw InputError("plugin library " + origin + ": a plugin has an empty name");
        if (const auto it = m_entries.find(name); it != m_entries.end())
            throw InputError("plugin library " + origin + ": its plugin \"" + name +
                             "\" has the name of " +
                             (it->second.origin.empty() ? std::string("a plugin built into Relief")
                                                        : "a plugin of " + it->second.origin) +
                             "; rename it (no plugin of this library was loaded)");
        if (!seen.emplace(name, i).second)
            throw InputError("plugin library " + origin + " registers \"" + name + "\" twice");
    }
    for (PluginEntry& entry : entries) {
        entry.origin = origin;
        const std::string name = entry.info().name;
        m_entries[name] = std::move(entry);
    }
}

std::string PluginRegistry::origin(const std::string& name) const {
    const auto it = m_entries.find(name);
    return it == m_entries.end() ? "" : it->second.origin;
}

const PluginEntry* PluginRegistry::find(const std::string& name) const {
    const auto it = m_entries.find(name);
    return it == m_entries.end() ? nullptr : &it->second;
}

std::vector<PluginInfo> PluginRegistry::list() const {
    std::vector<PluginInfo> out;
    for (const auto& [name, entry] : m_entries) out.push_back(entry.info());
    return out;
}

std::vector<std::string> PluginRegistry::names(PluginKind kind) const {
    std::vector<std::string> out;
    for (const auto& [name, entry] : m_entries)
        if (entry.info().kind == kind) out.push_back(name);
    return out;
}

std::shared_ptr<Plugin> create_plugin(const std::string& name, PluginKind kind,
                                      const nlohmann::json& params, const std::string& file,
                                      const std::string& path, const std::string& base_dir,
                                      TextureStore& textures, ProblemList& problems,
                                      std::vector<UvRead>* uv_reads) {
    const PluginRegistry& registry = PluginRegistry::instance();
    const PluginEntry* entry = registry.find(name);
    const char* kind_name = kind == PluginKind::Bsdf ? "BSDF" : "detail";
    if (!entry || entry->info().kind != kind) {
        problems.add(file, join_path(path, "type"),
                     "unknown " + std::string(kind_name) + " plugin \"" + name +
                         "\"; expected one of " + join_names(registry.names(kind)));
        return nullptr;
    }
    const PluginInfo info = entry->info();
    const size_t before = problems.size();
    const Params p(info, params, file, path, base_dir, textures, problems);
    if (problems.size() != before) return nullptr;
    if (uv_reads)
        for (const ParamSpec& spec : info.params)
            if ((spec.type == ParamType::FloatTexture || spec.type == ParamType::ColorTexture) &&
                p.get_texture(spec.name).has_texture())
                uv_reads->push_back(
                    {p.get_texture(spec.name).uv_set, join_path(join_path(path, spec.name), "uv")});
    try {
        return entry->create(p);
    } catch (const ParamError& e) {
        problems.add(file, join_path(path, e.param()), e.what());
    } catch (const InputError& e) {
        problems.add(file, path, e.what());
    }
    return nullptr;
}

}  // namespace relief
