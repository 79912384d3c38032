// renderer/conformance/plugin_checks.cpp: see plugin_checks.h.
#include "renderer/conformance/plugin_checks.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "renderer/film/film.h"
#include "renderer/integrators/surface.h"
#include "renderer/math/chi2.h"
#include "renderer/math/sampling.h"
#include "renderer/scene/detail_mode.h"
#include "renderer/scene/scene.h"
#include "renderer/shading/plugin.h"
#include "renderer/util/error.h"

namespace relief {

namespace {

using nlohmann::json;

constexpr float kThetasDegrees[] = {0.0f, 50.0f, 80.0f};
constexpr int kChi2Samples = 100000;
constexpr int kEnergySamples = 100000;
constexpr double kFamilyAlpha = 0.01;  // chi-square: a correct sampler fails 1 % of runs

/// One parameter set of a plugin: the defaults, or one parameter changed.
struct Variant {
    std::string label;
    json params = json::object();
};

bool bounded(const ParamSpec& p) { return p.min > -1e5 && p.max < 1e5 && p.max > p.min; }

std::string number_text(double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%g", v);
    return text;
}

/// The defaults, then each parameter at 10 % and 90 % of its range (numbers and colours), at its
/// other enum values and its other boolean. `texture` (a file): the textured variants of detail
/// plugins; `white`: every colour at its greatest value (BSDFs' furnace).
std::vector<Variant> variants_of(const PluginInfo& info, const std::string& texture) {
    std::vector<Variant> out{{"defaults", json::object()}};
    for (const ParamSpec& p : info.params) {
        const auto add = [&](const std::string& value_text, json value) {
            Variant v{p.name + " = " + value_text, json::object()};
            v.params[p.name] = std::move(value);
            out.push_back(std::move(v));
        };
        switch (p.type) {
            case ParamType::Float:
            case ParamType::Int:
            case ParamType::FloatTexture:
                if (!bounded(p)) break;
                for (double f : {0.1, 0.9}) {
                    double v = p.min + f * (p.max - p.min);
                    if (p.type == ParamType::Int) v = std::round(v);
                    add(number_text(v), p.type == ParamType::Int ? json(long(v)) : json(v));
                }
                break;
            case ParamType::Rgb:
            case ParamType::ColorTexture:
                if (!bounded(p)) break;
                for (double f : {0.1, 0.9}) {
                    const double v = p.min + f * (p.max - p.min);
                    add("[" + number_text(v) + " x 3]", json::array({v, v, v}));
                }
                break;
            case ParamType::Enum:
                for (const std::string& e : p.enum_values)
                    if (json(e) != p.default_value) add("\"" + e + "\"", json(e));
                break;
            case ParamType::Bool:
                if (p.default_value.is_boolean())
                    add(p.default_value.get<bool>() ? "false" : "true",
                        json(!p.default_value.get<bool>()));
                break;
            default:
                break;
        }
    }
    if (info.kind == PluginKind::Bsdf) {
        Variant white{"every colour at its greatest", json::object()};
        for (const ParamSpec& p : info.params)
            if ((p.type == ParamType::Rgb || p.type == ParamType::ColorTexture) && bounded(p))
                white.params[p.name] = json::array({p.max, p.max, p.max});
        if (!white.params.empty()) out.push_back(white);
    } else {
        Variant textured{"every texture parameter given an image", json::object()};
        for (const ParamSpec& p : info.params)
            if (p.type == ParamType::FloatTexture || p.type == ParamType::ColorTexture)
                textured.params[p.name] = json{{"texture", texture}};
        if (!textured.params.empty()) out.push_back(textured);
    }
    return out;
}

/// A smooth 64 x 64 RGB image: a plausible normal map (blue-dominant), and varied heights.
std::string write_check_texture(const std::string& folder) {
    const int n = 64;
    std::vector<unsigned char> rgb(size_t(n) * n * 3);
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const float a = 2.0f * kPi * float(x) / 32.0f, b = 2.0f * kPi * float(y) / 16.0f;
            const float v[3] = {0.5f + 0.3f * std::sin(a) * std::cos(b),
                                0.5f + 0.3f * std::cos(a + 0.5f * b), 0.85f + 0.1f * std::sin(b)};
            for (int c = 0; c < 3; ++c)
                rgb[(size_t(y) * n + size_t(x)) * 3 + size_t(c)] =
                    (unsigned char)(std::lround(255.0f * v[c]));
        }
    const std::string file = (std::filesystem::path(folder) / "check_texture.png").string();
    write_rgb8_image(file, n, n, rgb.data());
    return file;
}

/// The patch the checks shade: two triangles in z = 0 over [-1, 1]^2, uv over [0, 1]^2, with
/// vertex normals and tangents.
const Mesh& check_mesh() {
    static const Mesh mesh = [] {
        Mesh m;
        m.name = "conformance patch";
        m.positions = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
        m.normals.assign(4, vec3(0, 0, 1));
        m.tangents.assign(4, vec4(1, 0, 0, 1));
        m.uvs = {{{0, 0}, {1, 0}, {1, 1}, {0, 1}}};
        m.indices = {0, 1, 2, 0, 2, 3};
        return m;
    }();
    return mesh;
}

ShadingPoint patch_point(const TextureStore& textures, vec2 uv, const vec3& wo) {
    ShadingPoint sp;
    sp.p = vec3(2.0f * uv.x - 1.0f, 2.0f * uv.y - 1.0f, 0.0f);
    sp.wo = wo;
    sp.n_geometric = sp.n_smooth = sp.n_shading = sp.n_object = vec3(0, 0, 1);
    sp.tangent = sp.t_object = vec4(1, 0, 0, 1);
    sp.dpdu = vec3(2, 0, 0);
    sp.dpdv = vec3(0, 2, 0);
    sp.uv[0] = uv;
    sp.duv_dx[0] = vec2(1e-3f, 0.0f);
    sp.duv_dy[0] = vec2(0.0f, 1e-3f);
    sp.uv_count = 1;
    sp.mesh = &check_mesh();
    sp.prim = uv.y > uv.x ? 1 : 0;
    sp.textures = &textures;
    sp.build_frame();
    return sp;
}

bool finite(const vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
bool finite_non_negative(const Color& c) {
    return finite(c) && c.x >= 0.0f && c.y >= 0.0f && c.z >= 0.0f;
}
std::string vec_text(const vec3& v) {
    return "(" + number_text(v.x) + ", " + number_text(v.y) + ", " + number_text(v.z) + ")";
}
bool close(float a, float b, float rel) {
    return std::abs(a - b) <= rel * std::max(std::abs(a), std::abs(b)) + 1e-6f;
}

uint64_t seed_of(const std::string& text, uint64_t salt) {
    uint64_t h = 1469598103934665603ull ^ salt;
    for (char c : text) h = (h ^ uint64_t((unsigned char)c)) * 1099511628211ull;
    return h;
}

/// One BSDF variant at one outgoing direction; `chi2_level` the per-test significance.
void check_bsdf_at(const BsdfPlugin& bsdf, const BsdfInstance& b, const std::string& where,
                   const vec3& wo, double chi2_level, PluginCheckResult& r) {
    const auto fail = [&](const std::string& check, const std::string& what) {
        r.failures.push_back(check + " (" + where + "): " + what);
    };
    TestRng rng(seed_of(r.plugin + where, 1));
    // finite: eval and pdf anywhere on the sphere.
    ++r.checks;
    for (int k = 0; k < 2000; ++k) {
        const vec3 wi = sample_uniform_sphere(rng.next_vec2());
        const Color f = bsdf.eval(b, wo, wi);
        const float p = bsdf.pdf(b, wo, wi);
        if (!finite_non_negative(f) || !std::isfinite(p) || p < 0.0f) {
            fail("finite",
                 "eval " + vec_text(f) + ", pdf " + number_text(p) + " at wi " + vec_text(wi));
            break;
        }
    }
    // consistent: each sample against eval and pdf of its direction.
    ++r.checks;
    int delta = 0, valid = 0;
    for (int k = 0; k < 2000; ++k) {
        const float u_lobe = rng.next_float();
        const BsdfSample s = bsdf.sample(b, wo, u_lobe, rng.next_vec2());
        if (!(s.pdf > 0.0f)) continue;
        ++valid;
        if (!finite_non_negative(s.f) || !std::isfinite(s.pdf) || !finite(s.wi) ||
            std::abs(glm::length(s.wi) - 1.0f) > 1e-3f) {
            fail("finite", "sample gave wi " + vec_text(s.wi) + ", f " + vec_text(s.f) + ", pdf " +
                               number_text(s.pdf));
            break;
        }
        if (s.wi.z <= 0.0f) {
            fail("consistent",
                 "a sample below the surface, wi " + vec_text(s.wi) + " (BSDF plugins reflect)");
            break;
        }
        if (s.delta) {
            ++delta;
            continue;
        }
        const Color f = bsdf.eval(b, wo, s.wi);
        const float p = bsdf.pdf(b, wo, s.wi);
        if (!close(s.f.x, f.x, 2e-3f) || !close(s.f.y, f.y, 2e-3f) || !close(s.f.z, f.z, 2e-3f) ||
            !close(s.pdf, p, 2e-3f)) {
            fail("consistent", "sample gave f " + vec_text(s.f) + ", pdf " + number_text(s.pdf) +
                                   " for wi " + vec_text(s.wi) + "; eval gives " + vec_text(f) +
                                   ", pdf " + number_text(p));
            break;
        }
    }
    // reciprocal.
    ++r.checks;
    for (int k = 0; k < 500; ++k) {
        const vec3 a = sample_cosine_hemisphere(rng.next_vec2());
        const vec3 c = sample_cosine_hemisphere(rng.next_vec2());
        const Color fac = bsdf.eval(b, a, c), fca = bsdf.eval(b, c, a);
        if (!close(fac.x, fca.x, 1e-3f) || !close(fac.y, fca.y, 1e-3f) ||
            !close(fac.z, fca.z, 1e-3f)) {
            fail("reciprocal", "f(" + vec_text(a) + ", " + vec_text(c) + ") = " + vec_text(fac) +
                                   " but the reverse is " + vec_text(fca));
            break;
        }
    }
    // energy: the white-furnace albedo from the plugin's own samples.
    ++r.checks;
    dvec3 sum(0.0), sum2(0.0);
    for (int k = 0; k < kEnergySamples; ++k) {
        const float u_lobe = rng.next_float();
        const BsdfSample s = bsdf.sample(b, wo, u_lobe, rng.next_vec2());
        if (!(s.pdf > 0.0f) || !finite(s.f)) continue;
        const dvec3 w = dvec3(s.f) * double(std::max(0.0f, s.wi.z)) / double(s.pdf);
        sum += w;
        sum2 += w * w;
    }
    const double n = double(kEnergySamples);
    for (int c = 0; c < 3; ++c) {
        const double mean = sum[c] / n;
        const double se = std::sqrt(std::max(0.0, sum2[c] / n - mean * mean) / n);
        if (mean > 1.0 + 4.0 * se + 1e-3) {
            fail("energy", "reflects " + number_text(mean) + " +- " + number_text(se) +
                               " of the light in channel " + std::to_string(c) +
                               " (at most 1 conserves energy)");
            break;
        }
    }
    // chi-square of sample() against pdf(), unless the lobes are all delta.
    if (valid == 0 || delta == valid) return;
    ++r.checks;
    Chi2Config config;
    config.n_samples = kChi2Samples;
    config.seed = seed_of(r.plugin + where, 2);
    const Chi2Result x = chi2_test(
        [&](TestRng& g) {
            const float u_lobe = g.next_float();
            const BsdfSample s = bsdf.sample(b, wo, u_lobe, g.next_vec2());
            return DirectionSample{s.wi, s.pdf > 0.0f && !s.delta};
        },
        [&](const vec3& wi) { return double(bsdf.pdf(b, wo, wi)); }, config);
    if (x.below_horizon > 0 || x.in_empty_cell > 0 || !(x.p_value > chi2_level))
        fail("chi-square", "sample() does not draw the density pdf() gives: chi2 " +
                               number_text(x.statistic) + " with " + std::to_string(x.dof) +
                               " degrees of freedom, p = " + number_text(x.p_value) + " < " +
                               number_text(chi2_level) + ", pdf integrates to " +
                               number_text(x.density_mass) + "; largest terms " + x.worst_cells);
}

void check_detail(const DetailPlugin& d, const PluginInfo& info, const TextureStore& textures,
                  const std::string& where, bool identity, PluginCheckResult& r) {
    const auto fail = [&](const std::string& check, const std::string& what) {
        r.failures.push_back(check + " (" + where + "): " + what);
    };
    int finite_bad = 0, hemisphere_bad = 0, identity_bad = 0;
    std::string finite_text, hemisphere_text, identity_text;
    r.checks += identity ? 1 : 2;
    for (int iu = 0; iu < 6; ++iu)
        for (int iv = 0; iv < 6; ++iv)
            for (float theta : {0.0f, 30.0f, 60.0f, 80.0f, 89.0f})
                for (float phi : {0.0f, 2.0f}) {
                    const vec2 uv((float(iu) + 0.37f) / 6.0f, (float(iv) + 0.61f) / 6.0f);
                    const float t = glm::radians(theta);
                    const vec3 wo(std::sin(t) * std::cos(phi), std::sin(t) * std::sin(phi),
                                  std::cos(t));
                    const ShadingPoint before = patch_point(textures, uv, wo);
                    ShadingPoint sp = before;
                    d.apply(sp);
                    const std::string at = "uv " + number_text(uv.x) + ", " + number_text(uv.y) +
                                           ", viewed at " + number_text(theta) + " deg";
                    if (identity) {
                        if (glm::length(sp.p - before.p) > 1e-5f ||
                            glm::length(sp.uv[0] - before.uv[0]) > 1e-6f ||
                            glm::length(sp.n_shading - before.n_shading) > 1e-5f || sp.discarded) {
                            if (identity_bad++ == 0)
                                identity_text =
                                    at + ": p " + vec_text(sp.p) + ", n " + vec_text(sp.n_shading);
                        }
                        continue;
                    }
                    if (sp.discarded) continue;  // allowed: no surface here (a uv border)
                    const float len = glm::length(sp.n_shading);
                    if (!finite(sp.p) || !std::isfinite(sp.uv[0].x + sp.uv[0].y) ||
                        !finite(sp.n_geometric) || !finite(sp.n_shading) ||
                        std::abs(len - 1.0f) > 1e-3f || !std::isfinite(sp.depth_offset)) {
                        if (finite_bad++ == 0)
                            finite_text = at + ": p " + vec_text(sp.p) + ", shading normal " +
                                          vec_text(sp.n_shading) + " (length " + number_text(len) +
                                          ")";
                        continue;
                    }
                    if (sp.shell.technique) {
                        for (float a : {10.0f, 45.0f, 85.0f}) {
                            const float ta = glm::radians(a);
                            const vec3 wi(std::sin(ta), 0.0f, std::cos(ta));
                            vec3 exit;
                            const float v = d.shell_transmission(sp, wi, exit);
                            if (!(v >= 0.0f && v <= 1.0f) || !finite(exit)) {
                                if (finite_bad++ == 0)
                                    finite_text = at + ": shell_transmission " + number_text(v) +
                                                  ", exit " + vec_text(exit);
                            }
                        }
                    }
                    if (!(glm::dot(sp.wo, sp.n_geometric) > 0.0f)) continue;  // a back-facing facet
                    finish_shading_point(NormalPolicy::Bend, sp);
                    if (!(glm::dot(sp.n_shading, sp.wo) > -1e-4f) ||
                        !(glm::dot(sp.n_shading, sp.n_geometric) > -1e-4f)) {
                        if (hemisphere_bad++ == 0)
                            hemisphere_text = at + ": shading normal " + vec_text(sp.n_shading) +
                                              " against wo " + vec_text(sp.wo) +
                                              " and the surface's " + vec_text(sp.n_geometric);
                    }
                }
    if (identity_bad)
        fail("identity", std::to_string(identity_bad) + " shading points changed with " +
                             info.identity_param + " = 0, e.g. " + identity_text);
    if (finite_bad)
        fail("finite", std::to_string(finite_bad) + " shading points, e.g. " + finite_text);
    if (hemisphere_bad)
        fail("hemisphere", std::to_string(hemisphere_bad) +
                               " shading normals face away after the normal policy, e.g. " +
                               hemisphere_text);
}

void check_modes(const DetailPlugin& d, const PluginInfo& info, PluginCheckResult& r) {
    ++r.checks;
    const auto& modes = detail_modes();
    const std::string mode = d.mode() ? d.mode() : "";
    const auto fail = [&](const std::string& what) { r.failures.push_back("modes: " + what); };
    if (std::find(modes.begin(), modes.end(), mode) == modes.end())
        fail("mode() is \"" + mode + "\", not one of " + join_names(modes));
    if (!info.detail_mode.empty() &&
        (" " + info.detail_mode + " ").find(" " + mode + " ") == std::string::npos)
        fail("mode() is \"" + mode + "\" but the schema's detail_mode lists \"" + info.detail_mode +
             "\"");
    if ((d.displacement() != nullptr) != (mode == "displacement"))
        fail(d.displacement() ? "displacement() builds geometry in mode \"" + mode + "\""
                              : "mode \"displacement\" without displacement()");
    for (const std::string& m : modes) {
        const auto other = d.as_mode(m);
        if (other && std::string(other->mode()) != m)
            fail("as_mode(\"" + m + "\") gives a technique of mode \"" + other->mode() + "\"");
    }
}

}  // namespace

std::vector<PluginCheckResult> check_plugins(
    const std::string& name, const std::string& scratch_folder,
    const std::function<void(const std::string&)>& progress) {
    const PluginRegistry& registry = PluginRegistry::instance();
    std::vector<PluginInfo> infos;
    for (const PluginInfo& info : registry.list())
        if (name.empty() || info.name == name) infos.push_back(info);
    if (infos.empty()) {
        std::vector<std::string> names;
        for (const PluginInfo& info : registry.list()) names.push_back(info.name);
        throw InputError("no plugin \"" + name + "\" to check; expected one of " +
                         join_names(names));
    }
    const std::string texture = write_check_texture(scratch_folder);
    // Every instance first: the chi-square level is corrected for the number of tests run.
    struct Instance {
        const PluginInfo* info;
        std::string label;
        std::shared_ptr<Plugin> plugin;
        bool identity = false;
    };
    TextureStore textures;
    std::vector<std::vector<Instance>> instances(infos.size());
    std::vector<PluginCheckResult> results(infos.size());
    int chi2_tests = 0;
    for (size_t i = 0; i < infos.size(); ++i) {
        const PluginInfo& info = infos[i];
        results[i].plugin = info.name;
        results[i].origin = registry.origin(info.name);
        std::vector<Variant> variants = variants_of(info, texture);
        if (info.kind == PluginKind::Detail && !info.identity_param.empty()) {
            // Textured when the plugin has textures (variants_of adds that one last).
            const bool textured = variants.back().label.rfind("every texture", 0) == 0;
            Variant identity = textured ? variants.back() : variants.front();
            identity.label = info.identity_param + " = 0 (" + identity.label + ")";
            identity.params[info.identity_param] = 0.0;
            variants.push_back(identity);
        }
        for (size_t v = 0; v < variants.size(); ++v) {
            ProblemList problems;
            auto plugin = create_plugin(info.name, info.kind, variants[v].params, "<check>",
                                        "params", scratch_folder, textures, problems);
            if (!plugin) {
                // A combination the plugin refuses (e.g. a minimum above another parameter's
                // maximum): not checked, and not a failure of the defaults.
                if (v == 0)
                    results[i].failures.push_back(
                        "the defaults are refused: " +
                        (problems.empty() ? std::string("no plugin") : problems.items().front()));
                continue;
            }
            const bool identity = info.kind == PluginKind::Detail && !info.identity_param.empty() &&
                                  v + 1 == variants.size();
            instances[i].push_back({&info, variants[v].label, plugin, identity});
            if (info.kind == PluginKind::Bsdf) chi2_tests += int(std::size(kThetasDegrees));
        }
    }
    const double chi2_level = sidak_significance(kFamilyAlpha, std::max(1, chi2_tests));
    for (size_t i = 0; i < infos.size(); ++i) {
        if (progress) progress(infos[i].name);
        const auto start = std::chrono::steady_clock::now();
        PluginCheckResult& r = results[i];
        try {
            for (const Instance& in : instances[i]) {
                if (auto bsdf = std::dynamic_pointer_cast<const BsdfPlugin>(in.plugin)) {
                    BsdfInstance b;
                    bsdf->setup(patch_point(textures, vec2(0.5f), vec3(0, 0, 1)), b);
                    for (float theta : kThetasDegrees) {
                        const float t = glm::radians(theta);
                        check_bsdf_at(*bsdf, b, in.label + ", wo at " + number_text(theta) + " deg",
                                      vec3(std::sin(t), 0.0f, std::cos(t)), chi2_level, r);
                    }
                } else if (auto detail = std::dynamic_pointer_cast<const DetailPlugin>(in.plugin)) {
                    if (&in == &instances[i].front()) check_modes(*detail, *in.info, r);
                    check_detail(*detail, *in.info, textures, in.label, in.identity, r);
                }
            }
        } catch (const std::exception& e) {
            r.failures.push_back(std::string("threw: ") + e.what());
        }
        r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    return results;
}

}  // namespace relief
