// materials/detail/height_detail.h: the height-based techniques built from one shared height
// field, so that a material carrying its relief as a height renders in every detail mode
// (docs/user-guide.md, "Detail modes"): each plugin file implements its own factory, and each
// plugin's as_mode() uses the others'.
#pragma once

#include <memory>

#include "renderer/shading/height_source.h"
#include "renderer/shading/plugin.h"

namespace relief {

/// bump_map on this height (`footprint`: finite differences over the pixel footprint).
std::shared_ptr<const DetailPlugin> make_bump_detail(std::shared_ptr<const HeightSource> height,
                                                     float strength, bool footprint);
/// The tangent-space normal map height2normal would bake from this height (the `normal` mode).
std::shared_ptr<const DetailPlugin> make_height_normal_detail(
    std::shared_ptr<const HeightSource> height, float strength);
/// parallax on this height with the defaults of its schema, except `method` ("offset_limited"
/// for the `parallax` mode, "pom" for the `pom` mode, or any method name).
std::shared_ptr<const DetailPlugin> make_parallax_detail(std::shared_ptr<const HeightSource> height,
                                                         const std::string& method);

/// displacement on this height with the defaults of its schema (adaptive tessellation).
std::shared_ptr<const DetailPlugin> make_displacement_detail(
    std::shared_ptr<const HeightSource> height);

/// A height as the technique of another detail mode (`normal`, `bump`, `parallax` as offset
/// limiting, `pom`, `displacement`), with each technique's defaults; nullptr for other modes.
/// `strength` scales the slopes of the normal and bump techniques. The as_mode() of every
/// height-carrying plugin.
inline std::shared_ptr<const DetailPlugin> height_as_mode(
    const std::shared_ptr<const HeightSource>& height, const std::string& mode,
    float strength = 1.0f) {
    if (mode == "normal") return make_height_normal_detail(height, strength);
    if (mode == "bump") return make_bump_detail(height, strength, height->is_image());
    if (mode == "parallax") return make_parallax_detail(height, "offset_limited");
    if (mode == "pom") return make_parallax_detail(height, "pom");
    if (mode == "displacement") return make_displacement_detail(height);
    return nullptr;
}

}  // namespace relief
