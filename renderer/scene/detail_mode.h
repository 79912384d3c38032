// renderer/scene/detail_mode.h: the `--detail MODE` switch (DESIGN.md, "Detail modes").
#pragma once

#include <string>
#include <vector>

#include "renderer/scene/scene.h"

namespace relief {

/// Every mode of the comparison contract, in order.
const std::vector<std::string>& detail_modes();

/// Replaces every material's detail stack by the technique of `mode` ("" keeps the scene as
/// authored; "none" removes all detail). A mode whose plugin is not part of this build is an
/// InputError that says which modes are available. Returns one note per material whose relief
/// cannot take that form (e.g. only a normal map, and `pom` needs a height), for the user.
std::vector<std::string> apply_detail_mode(Scene& scene, const std::string& mode);

}  // namespace relief
