// renderer/scene/detail_mode.h: the `--detail MODE` switch (docs/user-guide.md, "Detail modes").
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "renderer/scene/scene.h"
#include "renderer/shading/plugin.h"
#include "renderer/shading/terminator.h"

namespace relief {

/// Every mode of the comparison contract, in order.
const std::vector<std::string>& detail_modes();

/// A detail mode with the fixes it is rendered with: "MODE[+OPTION...]" (`--detail`,
/// `relief compare --modes`), each option a normal policy (`leave`, `flip`, `bend`,
/// `microfacet`), a terminator term of the BSDFs (`chiang`, `conty`, `noterminator`), a texture
/// filter (`point`, `footprint`) or a normal-map filtering (`toksvig`, `lean`, `unfiltered`),
/// e.g. "normal+chiang" or "normal+lean+point". Unset options keep the scene's settings.
struct DetailVariant {
    std::string mode;
    std::optional<NormalPolicy> policy;
    std::optional<Terminator> terminator;
    std::optional<TextureFilter> texture_filter;
    std::optional<NormalFiltering> filtering;
};

/// Parses a variant; an unknown option is an InputError naming it and the choices. The mode
/// itself is not checked here: callers check it against detail_modes() with their own message.
DetailVariant parse_detail_variant(const std::string& text);

/// Sets the variant's render settings (policy, texture filter) on `settings`.
void apply_variant_settings(const DetailVariant& variant, RenderSettings& settings);

/// Replaces every material's detail stack by the technique of `mode` ("" keeps the scene as
/// authored; "none" removes all detail), a DetailVariant: its terminator goes to every
/// material's BSDF (a note names the BSDFs that have none), its normal-map filtering to every
/// normal map of the mode (a note names the materials that have none), its settings to
/// scene.settings. A mode
/// whose plugin is not part of this build is an InputError that says which modes are available.
/// Returns one note per material whose relief cannot take that form (e.g. only a normal map, and
/// `pom` needs a height), for the user.
std::vector<std::string> apply_detail_mode(Scene& scene, const std::string& mode);

}  // namespace relief
