// materials/detail/height_detail.h: the height-based techniques built from one shared height
// field, so that a material carrying its relief as a height renders in every detail mode
// (DESIGN.md "Detail modes"): each plugin file implements its own factory, and each plugin's
// as_mode() uses the others'.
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

}  // namespace relief
