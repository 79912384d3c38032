// tests/stat/bsdf_fixture.cpp
#include "tests/stat/bsdf_fixture.h"

#include <stdexcept>

namespace relief::stat {

TextureStore& test_texture_store() {
    static TextureStore store;
    return store;
}

std::shared_ptr<const BsdfPlugin> make_bsdf(const std::string& name, const nlohmann::json& params) {
    ProblemList problems;
    const std::shared_ptr<Plugin> plugin = create_plugin(
        name, PluginKind::Bsdf, params, "<test>", "bsdf", ".", test_texture_store(), problems);
    problems.throw_if_any("creating BSDF '" + name + "'");
    auto bsdf = std::dynamic_pointer_cast<const BsdfPlugin>(plugin);
    if (!bsdf) throw std::runtime_error("plugin '" + name + "' is not a BSDF");
    return bsdf;
}

ShadingPoint flat_shading_point() {
    ShadingPoint sp;
    sp.p = vec3(0.0f);
    sp.wo = vec3(0.0f, 0.0f, 1.0f);
    sp.n_geometric = sp.n_smooth = sp.n_shading = vec3(0.0f, 0.0f, 1.0f);
    sp.dpdu = vec3(1.0f, 0.0f, 0.0f);
    sp.dpdv = vec3(0.0f, 1.0f, 0.0f);
    sp.uv[0] = vec2(0.5f);
    sp.duv_dx[0] = vec2(1e-3f, 0.0f);
    sp.duv_dy[0] = vec2(0.0f, 1e-3f);
    sp.uv_count = 1;
    sp.textures = &test_texture_store();
    sp.build_frame();
    return sp;
}

BsdfUnderTest setup_bsdf(const std::string& name, const nlohmann::json& params) {
    BsdfUnderTest b;
    b.plugin = make_bsdf(name, params);
    b.plugin->setup(flat_shading_point(), b.instance);
    return b;
}

vec3 direction_at_theta(float theta_degrees) {
    const float theta = theta_degrees * kPi / 180.0f;
    return vec3(std::sin(theta), 0.0f, std::cos(theta));
}

AlbedoEstimate estimate_albedo(const BsdfUnderTest& bsdf, const vec3& wo, int n_samples,
                               uint64_t seed) {
    TestRng rng(seed);
    dvec3 sum(0.0), sum2(0.0);
    for (int k = 0; k < n_samples; ++k) {
        const float u_lobe = rng.next_float();
        const BsdfSample s = bsdf.plugin->sample(bsdf.instance, wo, u_lobe, rng.next_vec2());
        if (!(s.pdf > 0.0f)) continue;
        const dvec3 weight = dvec3(s.f) * double(s.wi.z) / double(s.pdf);
        sum += weight;
        sum2 += weight * weight;
    }
    const double n = double(n_samples);
    const dvec3 mean = sum / n;
    const dvec3 variance = glm::max(sum2 / n - mean * mean, dvec3(0.0)) / (n - 1.0);
    AlbedoEstimate e;
    e.mean = Color(mean);
    e.standard_error = Color(glm::sqrt(variance));
    return e;
}

}  // namespace relief::stat
