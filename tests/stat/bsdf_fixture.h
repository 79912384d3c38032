// tests/stat/bsdf_fixture.h: building BSDF plugins through the registry for statistical tests.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "renderer/math/chi2.h"
#include "renderer/shading/plugin.h"
#include "renderer/shading/texture.h"

namespace relief::stat {

/// The texture store every test plugin and shading point uses (one per test program).
TextureStore& test_texture_store();

/// Creates the named BSDF plugin from JSON parameters through relief::create_plugin; throws
/// std::runtime_error listing the problems when the parameters are rejected.
std::shared_ptr<const BsdfPlugin> make_bsdf(const std::string& name, const nlohmann::json& params);

/// A flat shading point at the origin facing +z, with uv (0.5, 0.5) and the test store.
ShadingPoint flat_shading_point();

/// A plugin together with the instance that its setup() filled at flat_shading_point().
struct BsdfUnderTest {
    std::shared_ptr<const BsdfPlugin> plugin;
    BsdfInstance instance;
};
BsdfUnderTest setup_bsdf(const std::string& name, const nlohmann::json& params);

/// Unit direction at polar angle theta (degrees) from +z, in the xz-plane (phi = 0).
vec3 direction_at_theta(float theta_degrees);

/// Monte Carlo estimate of the directional albedo  integral f(wo, wi) cos(theta_i) d wi  from
/// the plugin's own sampler (failed samples count as 0), with its standard error per channel.
struct AlbedoEstimate {
    Color mean{0.0f};
    Color standard_error{0.0f};
};
AlbedoEstimate estimate_albedo(const BsdfUnderTest& bsdf, const vec3& wo, int n_samples,
                               uint64_t seed);

}  // namespace relief::stat
