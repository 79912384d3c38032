// renderer/conformance/plugin_checks.h: the conformance checks every plugin gets, built in or
// loaded from a library, without writing a test (`relief plugins --check [NAME]`,
// docs/extending.md). Each plugin is instantiated with its defaults and with variants drawn from
// its own schema, and held to what the renderer relies on.
//
// BSDFs, at outgoing directions 0, 50 and 80 degrees from the normal:
//  - finite: eval, pdf and sample give finite, non-negative values, unit directions;
//  - consistent: a sample's f and pdf are eval's and pdf's for its direction;
//  - reciprocal: f(wo, wi) = f(wi, wo);
//  - energy: the white-furnace albedo, integral f cos d wi estimated from the plugin's own
//    samples, is at most 1 (plus four standard errors and 1e-3);
//  - chi-square: sample() draws directions with the density pdf() claims (Pearson's test on a
//    hemisphere grid, renderer/math/chi2.h, at family-wise significance 0.01 over the run).
// Detail plugins, on a flat textured patch seen from 0 to 89 degrees:
//  - finite: position, uv and normals stay finite, the shading normal unit length;
//  - hemisphere: after the renderer's normal policy (bend), the shading normal faces the viewer
//    and lies on the surface's side;
//  - identity: with PluginInfo::identity_param at 0 the shading point is unchanged;
//  - modes: mode() is a --detail mode the schema lists, as_mode(m) gives a technique of mode m or
//    none, and only the displacement mode builds geometry.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace relief {

struct PluginCheckResult {
    std::string plugin;
    std::string origin;                 ///< "" built in, else the library
    int checks = 0;                     ///< individual checks run
    std::vector<std::string> failures;  ///< one line each, with the variant and direction
    double seconds = 0.0;
    bool ok() const { return failures.empty(); }
};

/// Runs the checks of the plugin `name`, or of every plugin when empty. Synthetic texture images
/// for the textured variants are written under `scratch_folder`. `progress` (optional) is told
/// each plugin's name before its checks. Throws InputError for an unknown name.
std::vector<PluginCheckResult> check_plugins(
    const std::string& name, const std::string& scratch_folder,
    const std::function<void(const std::string&)>& progress = {});

}  // namespace relief
