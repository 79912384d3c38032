// renderer/scene/detail_mode.cpp
#include "renderer/scene/detail_mode.h"

#include <sstream>

#include "renderer/shading/plugin.h"
#include "renderer/util/error.h"

namespace relief {

const std::vector<std::string>& detail_modes() {
    static const std::vector<std::string> kModes = {"none",     "normal", "bump",
                                                    "parallax", "pom",    "displacement"};
    return kModes;
}

std::vector<std::string> apply_detail_mode(Scene& scene, const std::string& mode) {
    std::vector<std::string> notes;
    if (mode.empty()) return notes;
    const auto& modes = detail_modes();
    if (std::find(modes.begin(), modes.end(), mode) == modes.end()) {
        throw InputError("--detail " + mode + ": unknown detail mode; expected one of " +
                         join_names(modes));
    }
    if (mode == "none") {
        for (Material& m : scene.materials) m.detail.clear();
        return notes;
    }
    // Keep the detail plugins that implement the mode; a mode no linked plugin implements is
    // refused rather than ignored.
    std::vector<std::string> available = {"none"};
    for (const PluginInfo& info : PluginRegistry::instance().list()) {
        if (info.kind != PluginKind::Detail) continue;
        std::istringstream modes_of(info.detail_mode);
        for (std::string m; modes_of >> m;)
            if (std::find(available.begin(), available.end(), m) == available.end())
                available.push_back(m);
    }
    if (std::find(available.begin(), available.end(), mode) == available.end())
        throw InputError("--detail " + mode + ": this build has no plugin for that mode yet; " +
                         "available: " + join_names(available));
    for (Material& m : scene.materials) {
        const bool has_mode = std::any_of(m.detail.begin(), m.detail.end(),
                                          [&](const auto& d) { return mode == d->mode(); });
        if (!has_mode) {
            // The material carries its relief in another form: convert it (a height becomes a
            // normal map of the same relief), else the material has no detail in this mode.
            for (const auto& d : m.detail)
                if (auto converted = d->as_mode(mode)) {
                    m.detail = {converted};
                    break;
                }
        }
        const bool had_detail = !m.detail.empty();
        std::erase_if(m.detail, [&](const std::shared_ptr<const DetailPlugin>& d) {
            return mode != d->mode();
        });
        if (had_detail && m.detail.empty()) {
            const bool height_mode =
                mode == "bump" || mode == "parallax" || mode == "pom" || mode == "displacement";
            notes.push_back("material \"" + m.name + "\" renders without detail in --detail " +
                            mode + ": its relief cannot take that form" +
                            (height_mode ? " (the mode needs a height source; relief "
                                           "normal2height integrates one from a normal map)"
                                         : ""));
        }
    }
    return notes;
}

}  // namespace relief
