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

DetailVariant parse_detail_variant(const std::string& text) {
    DetailVariant v;
    size_t start = 0;
    for (bool first = true;; first = false) {
        const size_t plus = text.find('+', start);
        const std::string part =
            text.substr(start, plus == std::string::npos ? plus : plus - start);
        if (first) {
            v.mode = part;
        } else if (NormalPolicy p; parse_normal_policy(part, p)) {
            v.policy = p;
        } else if (Terminator t; part != "none" && parse_terminator(part, t)) {
            v.terminator = t;  // ("none" alone would read as the mode's name)
        } else if (part == "noterminator") {
            v.terminator = Terminator::None;
        } else if (TextureFilter f; parse_texture_filter(part, f)) {
            v.texture_filter = f;
        } else if (part == "toksvig" || part == "lean") {
            v.filtering = part == "lean" ? NormalFiltering::Lean : NormalFiltering::Toksvig;
        } else if (part == "unfiltered") {
            v.filtering = NormalFiltering::None;
        } else {
            throw InputError("--detail " + text + ": unknown option \"" + part +
                             "\" after the mode; expected a normal policy (" +
                             join_names(normal_policy_names()) +
                             "), a terminator (chiang, conty, noterminator), a texture filter "
                             "(point, footprint) or a normal-map filtering (toksvig, lean, "
                             "unfiltered)");
        }
        if (plus == std::string::npos) break;
        start = plus + 1;
    }
    return v;
}

void apply_variant_settings(const DetailVariant& variant, RenderSettings& settings) {
    if (variant.policy) settings.normal_policy = *variant.policy;
    if (variant.texture_filter) settings.texture_filter = *variant.texture_filter;
}

namespace {

/// Keeps in every material's detail stack the technique of `mode` (converting the relief
/// where it takes another form), with a note per material left without detail.
void select_mode(Scene& scene, const std::string& mode, std::vector<std::string>& notes) {
    if (mode == "none") {
        for (Material& m : scene.materials) m.detail.clear();
        return;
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
}

}  // namespace

std::vector<std::string> apply_detail_mode(Scene& scene, const std::string& text) {
    std::vector<std::string> notes;
    if (text.empty()) return notes;
    const DetailVariant variant = parse_detail_variant(text);
    apply_variant_settings(variant, scene.settings);
    if (variant.terminator) {
        std::vector<std::string> without;
        for (Material& m : scene.materials) {
            if (auto b = m.bsdf->with_terminator(*variant.terminator))
                m.bsdf = b;
            else
                without.push_back(m.name);
        }
        if (!without.empty())
            notes.push_back("--detail " + text + ": the BSDFs of " + join_names(without) +
                            " have no terminator term; they render without one");
    }
    const std::string& mode = variant.mode;
    const auto& modes = detail_modes();
    if (std::find(modes.begin(), modes.end(), mode) == modes.end()) {
        throw InputError("--detail " + mode + ": unknown detail mode; expected one of " +
                         join_names(modes));
    }
    select_mode(scene, mode, notes);
    if (variant.filtering) {
        std::vector<std::string> without;
        for (Material& m : scene.materials) {
            bool filtered = false;
            for (auto& d : m.detail)
                if (auto copy = d->with_filtering(*variant.filtering, *scene.textures)) {
                    d = copy;
                    filtered = true;
                }
            if (!filtered && !m.detail.empty()) without.push_back(m.name);
        }
        if (!without.empty())
            notes.push_back("--detail " + text + ": the detail of " + join_names(without) +
                            " has no normal map to filter; it renders unfiltered");
    }
    return notes;
}

}  // namespace relief
