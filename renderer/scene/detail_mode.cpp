// renderer/scene/detail_mode.cpp
#include "renderer/scene/detail_mode.h"

#include "renderer/util/error.h"

namespace relief {

const std::vector<std::string>& detail_modes() {
    static const std::vector<std::string> kModes = {"none",     "normal", "bump",
                                                    "parallax", "pom",    "displacement"};
    return kModes;
}

void apply_detail_mode(Scene& scene, const std::string& mode) {
    if (mode.empty()) return;
    const auto& modes = detail_modes();
    if (std::find(modes.begin(), modes.end(), mode) == modes.end()) {
        throw InputError("--detail " + mode + ": unknown detail mode; expected one of " +
                         join_names(modes));
    }
    if (mode == "none") {
        for (Material& m : scene.materials) m.detail.clear();
        return;
    }
    // The techniques other than "none" are detail plugins that later work adds (issues 3-6);
    // until a plugin provides the mode, asking for it is refused rather than ignored.
    throw InputError("--detail " + mode +
                     ": this build has no plugin for that mode yet; available: none");
}

}  // namespace relief
