// renderer/shading/plugin_docs.cpp
#include "renderer/shading/plugin_docs.h"

#include "renderer/shading/plugin.h"

namespace relief {

namespace {

std::string range_text(const ParamSpec& p) {
    if (p.type == ParamType::Enum) {
        std::string s;
        for (const std::string& e : p.enum_values) s += (s.empty() ? "" : " | ") + e;
        return s;
    }
    const bool numeric = p.type == ParamType::Int || p.type == ParamType::Float ||
                         p.type == ParamType::Rgb || p.type == ParamType::FloatTexture ||
                         p.type == ParamType::ColorTexture || p.type == ParamType::Vec3;
    if (!numeric) return "";
    char buf[64];
    const bool lo = p.min > -1e299, hi = p.max < 1e299;
    if (lo && hi)
        std::snprintf(buf, sizeof buf, "[%g, %g]", p.min, p.max);
    else if (lo)
        std::snprintf(buf, sizeof buf, ">= %g", p.min);
    else if (hi)
        std::snprintf(buf, sizeof buf, "<= %g", p.max);
    else
        return "";
    return buf;
}

std::string default_text(const ParamSpec& p) {
    return p.default_value.is_null() ? "(required)" : p.default_value.dump();
}

const char* kind_text(PluginKind k) { return k == PluginKind::Bsdf ? "bsdf" : "detail"; }

std::string needs_text(const DetailNeeds& n) {
    std::string s;
    if (n.tangents) s += "tangents";
    if (n.height) s += std::string(s.empty() ? "" : ", ") + "height";
    if (n.geometry) s += std::string(s.empty() ? "" : ", ") + "geometry processing";
    return s;
}

}  // namespace

std::string plugins_text() {
    std::string out;
    for (const PluginInfo& info : PluginRegistry::instance().list()) {
        out += info.name + " (" + kind_text(info.kind) + "): " + info.summary + "\n";
        const std::string origin = PluginRegistry::instance().origin(info.name);
        out += "  from: " + (origin.empty() ? std::string("built into Relief") : origin) + "\n";
        const std::string needs = needs_text(info.needs);
        if (!needs.empty()) out += "  needs: " + needs + "\n";
        for (const ParamSpec& p : info.params) {
            out += "  " + p.name + " : " + param_type_name(p.type) + " = " + default_text(p);
            const std::string r = range_text(p);
            if (!r.empty()) out += "  " + r;
            out += "\n      " + p.doc + "\n";
        }
        out += "\n";
    }
    return out;
}

std::string plugins_markdown() {
    std::string out =
        "# Plugin reference\n\n"
        "Generated from the plugins' schemas by `relief plugins --markdown`; a test keeps this\n"
        "file identical to that output. A texture-capable parameter (`float or texture`,\n"
        "`color or texture`) takes a constant or a texture object, see\n"
        "[scene-format.md](scene-format.md).\n\n";
    for (const PluginInfo& info : PluginRegistry::instance().list()) {
        out += "## `" + info.name + "` (" + kind_text(info.kind) + ")\n\n" + info.summary + "\n\n";
        const std::string origin = PluginRegistry::instance().origin(info.name);
        if (!origin.empty()) out += "From the plugin library `" + origin + "`.\n\n";
        const std::string needs = needs_text(info.needs);
        if (!needs.empty()) out += "Needs: " + needs + ".\n\n";
        if (info.params.empty()) {
            out += "No parameters.\n\n";
            continue;
        }
        out += "| parameter | type | default | range | meaning |\n|---|---|---|---|---|\n";
        for (const ParamSpec& p : info.params)
            out += "| `" + p.name + "` | " + param_type_name(p.type) + " | `" + default_text(p) +
                   "` | " + range_text(p) + " | " + p.doc + " |\n";
        out += "\n";
    }
    return out;
}

}  // namespace relief
