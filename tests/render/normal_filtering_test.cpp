// tests/render/normal_filtering_test.cpp: normal-map filtering under minification (normal_map
// `filtering`: Toksvig, LEAN) and gltf_pbr's widened, texel-averaged GGX layer.
//
// What is checked: the variance a filtered lookup reports is the map's slope variance inside the
// footprint (known in closed form for the maps built here); a point lookup reports almost none;
// a flat map changes nothing, bit for bit; and on a glossy plane seen at a grazing angle, where
// every pixel covers dozens of texels, 4 spp with filtering is closer to a point-sampled
// high-spp reference than 4 spp without (the sparkle of the unfiltered image is its error).
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <iostream>
#include <random>

#include "renderer/film/film.h"
#include "renderer/integrators/surface.h"
#include "renderer/scene/detail_mode.h"
#include "tests/render/render_fixture.h"

namespace relief::test {
namespace {

namespace fs = std::filesystem;

/// Writes a float RGB normal map (tangent space, encoded 0.5 n + 0.5) of `size` x `size` texels
/// whose texel (x, y) holds normal(u, v) at the texel centre; returns its path.
template <class NormalFn>
std::string write_normal_map(const std::string& name, int size, NormalFn normal) {
    std::vector<float> rgb(size_t(size) * size * 3);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            const vec3 n = normal((float(x) + 0.5f) / float(size), (float(y) + 0.5f) / float(size));
            for (int c = 0; c < 3; ++c) rgb[(size_t(y) * size + x) * 3 + c] = 0.5f * n[c] + 0.5f;
        }
    const fs::path dir =
        fs::temp_directory_path() / ("relief-filtering-test-" + std::to_string(getpid()));
    fs::create_directories(dir);
    const std::string path = (dir / (name + ".exr")).string();
    write_float_image(path, size, size, {"R", "G", "B"}, rgb.data());
    return path;
}

constexpr float kTwoPi = 6.2831853f;

/// Slopes a cos(2 pi 64 u) along u only: per-axis slope variance (E|s|^2 - |E s|^2) / 2 = a^2 / 4
/// over whole periods.
std::string sine_map(float a) {
    return write_normal_map("sine", 1024, [a](float u, float) {
        return glm::normalize(vec3(-a * std::cos(kTwoPi * 64.0f * u), 0.0f, 1.0f));
    });
}

/// A unit plane with the given normal map and filtering under a gltf_pbr layer.
Scene filtered_plane(const std::string& map, const std::string& filtering, float roughness,
                     float plane_size = 1.0f, float uv_scale = 1.0f) {
    Scene scene = empty_scene();
    const int material = add_material(
        scene, "gltf_pbr",
        {{"base_color", {0.9, 0.9, 0.9, 1.0}}, {"metallic", 1.0}, {"roughness", roughness}});
    add_detail(scene, material, "normal_map",
               {{"texture", {{"texture", map}}}, {"filtering", filtering}});
    Mesh plane = make_plane(plane_size, 1);
    for (vec2& uv : plane.uvs[0]) uv *= uv_scale;
    plane.material = material;
    scene.meshes.push_back(plane);
    return scene;
}

/// The shading point of a ray straight down at the plane's centre, its detail re-applied with
/// a square uv footprint of side `footprint` (0: a point lookup).
ShadingPoint shade_centre(const Scene& scene, float footprint) {
    Accel accel(scene);
    Ray ray;
    ray.origin = vec3(0.013f, 1.0f, 0.021f);
    ray.dir = vec3(0.0f, -1.0f, 0.0f);
    Hit hit;
    EXPECT_TRUE(accel.intersect(ray, hit));
    ShadingPoint sp;
    make_shading_point(scene, ray, nullptr, hit, NormalPolicy::Leave, sp);
    sp.duv_dx[0] = vec2(footprint, 0.0f);
    sp.duv_dy[0] = vec2(0.0f, footprint);
    sp.n_shading = glm::normalize(sp.n_smooth);
    sp.normal_variance = 0.0f;
    for (const auto& d : sp.material->detail) d->apply(sp);
    return sp;
}

// LEAN's moments give the slope variance itself: a footprint of half the map (32 periods)
// reports a^2 / 4 within 3 % (the OIIO filter's weights over the footprint are not a box, so
// part periods at its edges count a little); Toksvig's Gaussian fit of the mean normal's length
// is an approximation of the same, within 5 % at these slopes (measured: 2.7 % low). Their mean
// normal is the plane's.
TEST(NormalFiltering, WideFootprintReportsTheMapsSlopeVariance) {
    const float a = 0.3f;
    const std::string map = sine_map(a);
    const double expected = a * a / 4.0;
    for (const char* filtering : {"lean", "toksvig"}) {
        const Scene scene = filtered_plane(map, filtering, 0.2f);
        const ShadingPoint wide = shade_centre(scene, 0.5f);
        std::cout << filtering << ": variance " << wide.normal_variance << " (expected " << expected
                  << ")\n";
        EXPECT_NEAR(wide.normal_variance, expected,
                    (std::string(filtering) == "lean" ? 0.03 : 0.05) * expected);
        EXPECT_GT(glm::dot(wide.n_shading, vec3(0, 1, 0)), 0.999f) << filtering;
    }
}

// A point lookup blends at most four neighbouring texels: what it reports is the spread of that
// blend, a small fraction of the map's (at most (pi a 64 / 1024)^2 / 8 here, 0.0017 of 0.0225).
TEST(NormalFiltering, PointLookupReportsAlmostNoVariance) {
    const float a = 0.3f;
    const std::string map = sine_map(a);
    for (const char* filtering : {"lean", "toksvig"}) {
        const ShadingPoint point = shade_centre(filtered_plane(map, filtering, 0.2f), 0.0f);
        EXPECT_LT(point.normal_variance, 0.1 * a * a / 4.0) << filtering;
    }
}

// Identity: a flat map filtered is no map, to the bit, in the shading normal and in the BSDF.
TEST(NormalFiltering, FlatMapChangesNothing) {
    const std::string flat =
        write_normal_map("flat", 64, [](float, float) { return vec3(0.0f, 0.0f, 1.0f); });
    const Scene none = filtered_plane(flat, "none", 0.3f);
    const ShadingPoint reference = shade_centre(none, 0.5f);
    BsdfInstance b_reference;
    reference.material->bsdf->setup(reference, b_reference);
    for (const char* filtering : {"lean", "toksvig"}) {
        // The scene outlives the shading point, whose material points into it.
        const Scene scene = filtered_plane(flat, filtering, 0.3f);
        const ShadingPoint sp = shade_centre(scene, 0.5f);
        EXPECT_EQ(sp.normal_variance, 0.0f) << filtering;
        EXPECT_EQ(sp.n_shading, reference.n_shading) << filtering;
        BsdfInstance b;
        sp.material->bsdf->setup(sp, b);
        const vec3 wo = glm::normalize(vec3(0.3f, -0.2f, 0.8f));
        for (int i = 0; i < 8; ++i) {
            const float t = 0.7f * float(i);
            const vec3 wi = glm::normalize(vec3(std::cos(t), std::sin(t), 0.4f + 0.1f * i));
            EXPECT_EQ(sp.material->bsdf->eval(b, wo, wi),
                      reference.material->bsdf->eval(b_reference, wo, wi))
                << filtering;
        }
    }
}

/// relMSE (epsilon 0.01) of the beauty of `test` against `reference`.
double beauty_relmse(const Film& test, const Film& reference) {
    double sum = 0.0;
    size_t n = 0;
    for (const char* channel : {"R", "G", "B"}) {
        const int c = film_channel(channel);
        for (int y = 0; y < test.height(); ++y)
            for (int x = 0; x < test.width(); ++x) {
                const double r = reference.at(x, y, c), d = test.at(x, y, c) - r;
                sum += d * d / (r * r + 0.01);
                ++n;
            }
    }
    return sum / double(n);
}

// A glossy metal plane (roughness 0.2) carrying a normal map of 24 random plane waves (slopes
// near Gaussian, 0.3 per axis), tiled 16 times over 8 m, seen 10 cm above it towards a low sun:
// at every pixel the footprint spans 8 to 70 texels. 4 spp with each filtering against a
// 1024-spp point-sampled reference. Measured (this size): relMSE unfiltered 1.86, lean 0.67,
// toksvig 0.63. The threshold asks for half the unfiltered error; the unfiltered image is the
// truth's mean with sparkle, which high spp averages away and 4 spp cannot.
TEST(NormalFiltering, GrazingGlossyPlaneAt4SppIsCloserToTheTruthFiltered) {
    std::mt19937 rng(7);
    std::uniform_int_distribution<int> wave(-24, 24);
    std::uniform_real_distribution<float> phase(0.0f, kTwoPi);
    struct Wave {
        vec2 k;
        float phase;
    };
    std::vector<Wave> waves;
    while (waves.size() < 24) {
        const vec2 k(float(wave(rng)), float(wave(rng)));
        if (glm::length(k) >= 8.0f) waves.push_back({k, phase(rng)});
    }
    // Amplitude so that each slope component has standard deviation 0.3.
    double k2 = 0.0;
    for (const Wave& w : waves) k2 += 0.5 * double(w.k.x * w.k.x) * kTwoPi * kTwoPi;
    const float amplitude = 0.3f / float(std::sqrt(k2));
    const std::string map = write_normal_map("waves", 512, [&](float u, float v) {
        vec2 g(0.0f);
        for (const Wave& w : waves)
            g += amplitude * kTwoPi * w.k * std::cos(kTwoPi * glm::dot(w.k, vec2(u, v)) + w.phase);
        return glm::normalize(vec3(-g.x, g.y, 1.0f));
    });
    const auto render_with = [&](const std::string& filtering, int spp, TextureFilter filter) {
        Scene scene = filtered_plane(map, filtering, 0.2f, 8.0f, 16.0f);
        scene.cameras = {look_at(vec3(0.0f, 0.1f, 3.0f), vec3(0.0f, 0.0f, -2.0f), 40.0f)};
        add_sun_and_sky(scene, vec3(0.0f, -0.35f, 1.0f), 3.0f, 0.2f);
        scene.settings.width = 128;
        scene.settings.height = 64;
        scene.settings.spp = spp;
        scene.settings.max_depth = 3;
        scene.settings.filter = FilterKind::Box;
        scene.settings.texture_filter = filter;
        return render_scene(scene);
    };
    const Film reference = render_with("none", 1024, TextureFilter::Point);
    const double unfiltered =
        beauty_relmse(render_with("none", 4, TextureFilter::Footprint), reference);
    std::cout << "relMSE at 4 spp: unfiltered " << unfiltered;
    for (const char* filtering : {"lean", "toksvig"}) {
        const double e =
            beauty_relmse(render_with(filtering, 4, TextureFilter::Footprint), reference);
        std::cout << ", " << filtering << " " << e;
        EXPECT_LT(e, 0.5 * unfiltered) << filtering;
    }
    std::cout << "\n";
}

// `--detail normal+lean` filters every normal map of the scene: it renders bit for bit what the
// scene with `filtering: lean` on its normal map renders. A material whose detail has no normal
// map is named in a note; `+unfiltered` undoes the scene's filtering.
TEST(NormalFiltering, DetailVariantFiltersEveryNormalMap) {
    const DetailVariant v = parse_detail_variant("normal+toksvig+point");
    EXPECT_EQ(v.filtering, NormalFiltering::Toksvig);
    EXPECT_EQ(v.texture_filter, TextureFilter::Point);
    EXPECT_EQ(parse_detail_variant("normal+unfiltered").filtering, NormalFiltering::None);
    EXPECT_FALSE(parse_detail_variant("normal").filtering);

    const std::string map = sine_map(0.3f);
    const auto scene_with = [&](const std::string& filtering) {
        Scene scene = filtered_plane(map, filtering, 0.2f, 8.0f, 16.0f);
        scene.cameras = {look_at(vec3(0.0f, 0.3f, 3.0f), vec3(0.0f, 0.0f, -2.0f), 40.0f)};
        add_sun_and_sky(scene, vec3(0.0f, -0.35f, 1.0f), 3.0f, 0.2f);
        scene.settings.width = 48;
        scene.settings.height = 24;
        scene.settings.spp = 4;
        return scene;
    };
    const auto same = [](const Film& a, const Film& b) {
        size_t differ = 0;
        for (size_t i = 0; i < a.pixels().size(); ++i)
            differ += std::memcmp(&a.pixels()[i], &b.pixels()[i], sizeof(float)) != 0;
        return differ;
    };
    Scene variant = scene_with("none");
    EXPECT_TRUE(apply_detail_mode(variant, "normal+lean").empty());
    const Film authored = render_scene(scene_with("lean"));
    EXPECT_EQ(same(render_scene(variant), authored), 0u);
    Scene undone = scene_with("lean");
    EXPECT_TRUE(apply_detail_mode(undone, "normal+unfiltered").empty());
    const Film plain = render_scene(scene_with("none"));
    EXPECT_EQ(same(render_scene(undone), plain), 0u);
    EXPECT_GT(same(authored, plain), 0u) << "filtering must change this render";

    Scene bumpy = empty_scene();
    const int material = add_material(bumpy, "gltf_pbr", {{"roughness", 0.3}});
    add_detail(bumpy, material, "bump_map", {{"pattern", "bricks"}});
    Mesh plane = make_plane(1.0f, 1);
    plane.material = material;
    bumpy.meshes.push_back(plane);
    const std::vector<std::string> notes = apply_detail_mode(bumpy, "bump+lean");
    ASSERT_EQ(notes.size(), 1u);
    EXPECT_NE(notes[0].find("has no normal map to filter"), std::string::npos) << notes[0];
}

}  // namespace
}  // namespace relief::test
