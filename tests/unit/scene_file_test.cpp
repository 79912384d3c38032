// tests/unit/scene_file_test.cpp: the scene file loader (docs/scene-format.md): a good scene
// loads with the expected values, placements and conventions; every file of the bad-input
// corpus tests/fixtures/bad/scene fails with its file name and the JSON paths listed in its
// .expect file; load_scene dispatches by extension.
#include "renderer/scene/scene_file.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "renderer/film/film.h"
#include "renderer/scene/load.h"
#include "renderer/shading/plugin.h"
#include "renderer/util/data_path.h"
#include "renderer/util/error.h"

namespace fs = std::filesystem;

namespace relief {
namespace {

const fs::path kFixtures = RELIEF_FIXTURES_DIR;
const fs::path kScenes = fs::path(RELIEF_FIXTURES_DIR) / ".." / ".." / "scenes";

/// A scratch folder for scene files that reference each other by relative paths.
fs::path scratch_dir() {
    const fs::path dir =
        fs::temp_directory_path() / ("relief-scene-test-" + std::to_string(getpid()));
    fs::create_directories(dir);
    return dir;
}

fs::path write_file(const fs::path& path, const std::string& text) {
    std::ofstream(path, std::ios::binary) << text;
    return path;
}

/// The message of the InputError that loading `text` throws ("" when it loads).
std::string load_error(const std::string& text, const std::string& name = "test.json") {
    try {
        parse_scene_file(text, name);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

/// The InputError message of loading the scene file at `path` ("" when it loads).
std::string load_file_error(const fs::path& path) {
    try {
        load_scene_file(path.string());
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

#define EXPECT_CONTAINS(haystack, needle) \
    EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << "in:\n" << (haystack)

bool near(const vec3& a, const vec3& b, float eps = 1e-5f) { return glm::distance(a, b) < eps; }

const char* kGoodScene = R"({
  "version": 1,
  "comment": "every element once",
  "render": {"width": 320, "height": 200, "spp": 4, "seed": 9, "max_depth": 3, "rr_depth": 2,
             "integrator": "raster", "filter": "box", "filter_radius": 0.5,
             "sampler": "independent", "exposure": -1.5, "half": false, "detail": "none",
             "camera": "side"},
  "cameras": [
    {"name": "front", "position": [0, 1, 5], "look_at": [0, 1, 0], "fov": 45},
    {"name": "side", "position": [4, 0, 0], "look_at": [0, 0, 0], "up": [0, 0, 1], "fov": 20}
  ],
  "lights": [
    {"type": "sun", "name": "noon", "direction": [0, -2, 0], "irradiance": 3,
     "color": [1, 0.5, 0.25], "angular_diameter": 1},
    {"type": "sun", "direction": [1, -1, 0]},
    {"type": "point", "position": [1, 2, 3], "intensity": 10},
    {"type": "spot", "position": [0, 4, 0], "direction": [0, -1, 0], "intensity": 50,
     "inner_cone": 10, "outer_cone": 30},
    {"type": "rect", "position": [0, 3, 0], "u": [2, 0, 0], "v": [0, 0, 1], "radiance": 7,
     "two_sided": true},
    {"type": "environment", "radiance": 0.5, "intensity": 2, "rotation": 90}
  ],
  "materials": {
    "floor": {"bsdf": {"type": "diffuse", "reflectance": [0.5, 0.5, 0.5]}},
    "gold": {"bsdf": {"type": "gltf_pbr", "base_color": [1, 0.8, 0.3, 1], "metallic": 1,
                      "roughness": 0.25, "comment": "removed before the plugin sees it"},
             "double_sided": true, "alpha_mode": "mask", "alpha_cutoff": 0.3},
    "old brick": {"bsdf": {"type": "diffuse"}, "detail": []}
  },
  "objects": [
    {"shape": "plane", "size": 4, "resolution": 2, "material": "floor", "name": "ground"},
    {"shape": "sphere", "radius": 0.5, "resolution": 8, "material": "gold",
     "transform": {"translate": [1, 2, 3], "scale": 2}},
    {"shape": "cube", "material": "old brick", "matrix": [1,0,0,0, 0,1,0,0, 0,0,1,0, 5,6,7,1]},
    {"shape": "cylinder", "radius": 0.25, "height": 1, "resolution": 6, "material": "floor",
     "uv_scale": [2, 3]}
  ]
})";

int material_named(const Scene& scene, const std::string& name) {
    for (size_t i = 0; i < scene.materials.size(); ++i)
        if (scene.materials[i].name == name) return int(i);
    return -1;
}

TEST(SceneFile, GoodSceneLoadsEveryElement) {
    const Scene scene = parse_scene_file(kGoodScene, "good.json");
    EXPECT_EQ(scene.source, "good.json");
    ASSERT_TRUE(scene.textures);

    const RenderSettings& s = scene.settings;
    EXPECT_EQ(s.width, 320);
    EXPECT_EQ(s.height, 200);
    EXPECT_EQ(s.spp, 4);
    EXPECT_EQ(s.seed, 9u);
    EXPECT_EQ(s.max_depth, 3);
    EXPECT_EQ(s.rr_depth, 2);
    EXPECT_EQ(s.integrator, IntegratorKind::Raster);
    EXPECT_EQ(s.filter, FilterKind::Box);
    EXPECT_FLOAT_EQ(s.filter_radius, 0.5f);
    EXPECT_FALSE(s.sobol);
    EXPECT_FLOAT_EQ(s.exposure, -1.5f);
    EXPECT_FALSE(s.half_float);
    EXPECT_EQ(s.detail, "none");
    EXPECT_EQ(s.camera, "side");

    ASSERT_EQ(scene.cameras.size(), 2u);
    EXPECT_EQ(scene.cameras[0].name, "front");
    EXPECT_FLOAT_EQ(scene.cameras[0].yfov, glm::radians(45.0f));
    const mat4& front = scene.cameras[0].camera_to_world;
    EXPECT_TRUE(near(vec3(front[3]), vec3(0, 1, 5)));
    EXPECT_TRUE(near(-vec3(front[2]), vec3(0, 0, -1)));  // looks down its local -Z
    const mat4& side = scene.cameras[1].camera_to_world;
    EXPECT_TRUE(near(-vec3(side[2]), vec3(-1, 0, 0)));
    EXPECT_TRUE(near(vec3(side[1]), vec3(0, 0, 1)));  // its up is +Z

    ASSERT_EQ(scene.lights.size(), 6u);
    const Light& sun = scene.lights[0];
    EXPECT_EQ(sun.type, LightType::Directional);
    EXPECT_EQ(sun.name, "noon");
    EXPECT_TRUE(near(sun.direction, vec3(0, -1, 0)));  // normalised, direction of travel
    EXPECT_FLOAT_EQ(sun.intensity, 3.0f);
    EXPECT_TRUE(near(sun.color, vec3(1, 0.5f, 0.25f)));
    EXPECT_FLOAT_EQ(sun.angular_diameter, glm::radians(1.0f));
    EXPECT_FLOAT_EQ(scene.lights[1].angular_diameter, glm::radians(0.53f));  // the default
    EXPECT_FLOAT_EQ(scene.lights[1].intensity, 1.0f);
    EXPECT_EQ(scene.lights[2].type, LightType::Point);
    EXPECT_TRUE(near(scene.lights[2].position, vec3(1, 2, 3)));
    EXPECT_FLOAT_EQ(scene.lights[2].intensity, 10.0f);
    const Light& spot = scene.lights[3];
    EXPECT_EQ(spot.type, LightType::Spot);
    EXPECT_FLOAT_EQ(spot.inner_cone, glm::radians(10.0f));
    EXPECT_FLOAT_EQ(spot.outer_cone, glm::radians(30.0f));
    const Light& rect = scene.lights[4];
    EXPECT_EQ(rect.type, LightType::Rect);
    EXPECT_TRUE(near(rect.edge_u, vec3(2, 0, 0)));
    EXPECT_TRUE(near(rect.edge_v, vec3(0, 0, 1)));
    EXPECT_FLOAT_EQ(rect.intensity, 7.0f);
    EXPECT_TRUE(rect.two_sided);
    const Light& env = scene.lights[5];
    EXPECT_EQ(env.type, LightType::Environment);
    EXPECT_EQ(env.env_map, kNoTexture);
    EXPECT_FLOAT_EQ(env.intensity, 1.0f);  // radiance 0.5 x intensity 2
    // The sky turned by +90 degrees about +Y (+Z towards +X): what the map shows along its +Z
    // now lies along world +X, so env_rotation (world -> map) takes +X to +Z.
    EXPECT_TRUE(near(env.env_rotation * vec3(1, 0, 0), vec3(0, 0, 1)));

    ASSERT_EQ(scene.materials.size(), 3u);
    const int gold = material_named(scene, "gold");
    ASSERT_GE(gold, 0);
    EXPECT_TRUE(scene.materials[size_t(gold)].bsdf);
    EXPECT_TRUE(scene.materials[size_t(gold)].double_sided);
    EXPECT_EQ(scene.materials[size_t(gold)].alpha_mode, AlphaMode::Mask);
    EXPECT_FLOAT_EQ(scene.materials[size_t(gold)].alpha_cutoff, 0.3f);
    for (const Material& m : scene.materials) EXPECT_TRUE(m.bsdf) << m.name;

    ASSERT_EQ(scene.meshes.size(), 4u);
    EXPECT_EQ(scene.meshes[0].name, "ground");
    EXPECT_EQ(scene.meshes[0].triangle_count(), 8u);
    EXPECT_EQ(scene.meshes[0].material, material_named(scene, "floor"));
    EXPECT_EQ(scene.meshes[1].material, gold);
    EXPECT_EQ(scene.meshes[2].material, material_named(scene, "old brick"));
    EXPECT_EQ(scene.meshes[2].triangle_count(), 12u);
    // The sphere of radius 0.5 scaled by 2 about its centre, then moved to (1, 2, 3).
    for (const vec3& p : scene.meshes[1].positions)
        EXPECT_NEAR(glm::distance(p, vec3(1, 2, 3)), 1.0f, 1e-5f);
    // The column-major matrix puts the translation in elements 12..14.
    vec3 lo(1e9f), hi(-1e9f);
    for (const vec3& p : scene.meshes[2].positions) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    EXPECT_TRUE(near(lo, vec3(4, 5, 6)));
    EXPECT_TRUE(near(hi, vec3(6, 7, 8)));
    float max_u = 0.0f, max_v = 0.0f;
    for (const vec2& uv : scene.meshes[3].uvs[0]) {
        max_u = std::max(max_u, uv.x);
        max_v = std::max(max_v, uv.y);
    }
    EXPECT_FLOAT_EQ(max_u, 2.0f);
    EXPECT_FLOAT_EQ(max_v, 3.0f);
}

TEST(SceneFile, DefaultsAndFramingCamera) {
    const Scene scene = parse_scene_file(R"({
      "materials": {"m": {"bsdf": {"type": "diffuse"}}},
      "objects": [{"shape": "sphere", "material": "m"}]})",
                                         "defaults.json");
    const RenderSettings defaults;
    EXPECT_EQ(scene.settings.width, defaults.width);
    EXPECT_EQ(scene.settings.spp, defaults.spp);
    EXPECT_EQ(scene.settings.detail, "");
    ASSERT_EQ(scene.cameras.size(), 1u);  // framing camera: it sees the unit sphere
    const vec3 eye(scene.cameras[0].camera_to_world[3]);
    EXPECT_GT(glm::length(eye), 1.0f);
    EXPECT_GT(glm::dot(-vec3(scene.cameras[0].camera_to_world[2]), -glm::normalize(eye)), 0.99f);
    EXPECT_TRUE(scene.lights.empty());
    ASSERT_EQ(scene.meshes.size(), 1u);
    EXPECT_EQ(scene.meshes[0].triangle_count(), 64u * 32u * 2u - 2u * 64u);  // resolution 64
    for (const vec3& p : scene.meshes[0].positions) EXPECT_NEAR(glm::length(p), 1.0f, 1e-5f);
}

/// The single plane of a scene whose only object has the given placement keys.
Mesh placed_plane(const std::string& placement) {
    const Scene scene = parse_scene_file(
        R"({"materials": {"m": {"bsdf": {"type": "diffuse"}}},
            "objects": [{"shape": "plane", "size": 2, "material": "m", )" +
            placement + "}]}",
        "placement.json");
    return scene.meshes.at(0);
}

vec3 plane_normal(const std::string& placement) { return placed_plane(placement).world_normal(0); }

TEST(SceneFile, EulerAnglesApplyXThenYThenZAboutWorldAxes) {
    // X first: +Y -> +Z, then Y: +Z -> +X. (Y first would leave +Y, then X: -> +Z.)
    EXPECT_TRUE(near(plane_normal(R"("transform": {"rotate": [90, 90, 0]})"), vec3(1, 0, 0)));
    EXPECT_TRUE(near(plane_normal(R"("transform": {"rotate": [0, 0, 90]})"), vec3(-1, 0, 0)));
    EXPECT_TRUE(near(plane_normal(R"("transform": {"rotate": {"axis": [0, 0, 2], "angle": 90}})"),
                     vec3(-1, 0, 0)));
}

TEST(SceneFile, TransformScalesRotatesThenTranslates) {
    const Mesh m = placed_plane(R"("transform": {"translate": [0, 5, 0], "rotate": [0, 90, 0],
                                                 "scale": [2, 1, 1]})");
    // Corner (-1, 0, -1) scaled to (-2, 0, -1), turned about Y to (-1, 0, 2), lifted by 5.
    bool found = false;
    for (const vec3& p : m.positions) found = found || near(p, vec3(-1, 5, 2));
    EXPECT_TRUE(found);
}

TEST(SceneFile, MirroringPlacementKeepsFrontSideAndFlipsHandedness) {
    const Mesh m = placed_plane(R"("transform": {"scale": [-1, 1, 1]})");
    for (size_t t = 0; t < m.triangle_count(); ++t) {
        const vec3 p0 = m.positions[m.indices[3 * t]], p1 = m.positions[m.indices[3 * t + 1]],
                   p2 = m.positions[m.indices[3 * t + 2]];
        EXPECT_GT(glm::dot(glm::cross(p1 - p0, p2 - p0), m.world_normal(m.indices[3 * t])), 0.0f);
    }
    for (size_t v = 0; v < m.tangents.size(); ++v) EXPECT_EQ(m.world_tangent(v).w, -1.0f);
}

TEST(SceneFile, EnvironmentMapIsRegisteredWrappingInUAndClampedInV) {
    const fs::path dir = scratch_dir();
    const fs::path exr = dir / "sky.exr";
    {
        auto out = OIIO::ImageOutput::create(exr.string());
        ASSERT_TRUE(out);
        const OIIO::ImageSpec spec(8, 4, 3, OIIO::TypeDesc::FLOAT);
        std::vector<float> pixels(8 * 4 * 3, 0.5f);
        ASSERT_TRUE(out->open(exr.string(), spec));
        ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, pixels.data()));
        out->close();
    }
    const fs::path scene_path = write_file(dir / "env.json", R"({
      "lights": [{"type": "environment", "file": "sky.exr", "intensity": 3}]})");
    const Scene scene = load_scene_file(scene_path.string());
    ASSERT_EQ(scene.lights.size(), 1u);
    const Light& env = scene.lights[0];
    ASSERT_NE(env.env_map, kNoTexture);
    EXPECT_FLOAT_EQ(env.intensity, 3.0f);
    const TextureDesc& desc = scene.textures->desc(env.env_map);
    EXPECT_EQ(fs::path(desc.path), exr);  // resolved against the scene file's folder
    EXPECT_EQ(desc.wrap_s, Wrap::Repeat);
    EXPECT_EQ(desc.wrap_t, Wrap::Clamp);
    EXPECT_FALSE(desc.srgb);
    fs::remove_all(dir);
}

// OpenImageIO's texture conversion allocates an image's display window, not its data window:
// a 4 x 4 EXR declaring a 100000 x 100000 display window asked for 120 GB and aborted in an
// OIIO assertion. The header check refuses it, naming the file and the JSON path.
TEST(SceneFile, TextureWithAnAbsurdDisplayWindowIsRefused) {
    const fs::path dir = scratch_dir();
    const fs::path exr = dir / "cropped.exr";
    {
        auto out = OIIO::ImageOutput::create(exr.string());
        ASSERT_TRUE(out);
        OIIO::ImageSpec spec(4, 4, 3, OIIO::TypeDesc::FLOAT);
        spec.full_width = spec.full_height = 100000;
        std::vector<float> pixels(4 * 4 * 3, 0.5f);
        ASSERT_TRUE(out->open(exr.string(), spec));
        ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, pixels.data()));
        out->close();
    }
    const fs::path scene_path = write_file(dir / "cropped.json", R"({
      "materials": {"m": {"bsdf": {"type": "diffuse", "reflectance": {"texture": "cropped.exr"}}}},
      "objects": [{"shape": "plane", "material": "m"}]})");
    const std::string e = load_file_error(scene_path);
    EXPECT_CONTAINS(e, "materials.m.bsdf.reflectance.texture: ");
    EXPECT_CONTAINS(e, "cropped.exr: display window 100000x100000 is outside the accepted range");
    fs::remove_all(dir);
}

// A bare file name where a texture may go is short for {"texture": name}: the same texture, and
// the same messages at the same path when the file is missing.
TEST(SceneFile, BareFileNameIsATexture) {
    const fs::path dir = scratch_dir();
    const fs::path exr = dir / "grey.exr";
    {
        auto out = OIIO::ImageOutput::create(exr.string());
        ASSERT_TRUE(out);
        std::vector<float> pixels(4 * 4 * 3, 0.5f);
        ASSERT_TRUE(out->open(exr.string(), OIIO::ImageSpec(4, 4, 3, OIIO::TypeDesc::FLOAT)));
        ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, pixels.data()));
        out->close();
    }
    const fs::path bare = write_file(dir / "bare.json", R"({
      "materials": {"m": {"bsdf": {"type": "diffuse", "reflectance": "grey.exr"},
                          "detail": [{"type": "normal_map", "texture": "grey.exr"}]}},
      "objects": [{"shape": "plane", "material": "m"}]})");
    const Scene scene = load_scene(bare.string());
    // Two registrations of the one image: the reflectance is sRGB-decoded, the normal map raw.
    ASSERT_EQ(scene.textures->size(), 2u);
    for (size_t i = 0; i < 2; ++i)
        EXPECT_EQ(scene.textures->desc(TextureId(i)).path, exr.lexically_normal().string());
    EXPECT_NE(scene.textures->desc(0).srgb, scene.textures->desc(1).srgb);
    const fs::path missing = write_file(dir / "missing.json", R"({
      "materials": {"m": {"bsdf": {"type": "diffuse", "reflectance": "nowhere.png"}}},
      "objects": [{"shape": "plane", "material": "m"}]})");
    EXPECT_CONTAINS(load_file_error(missing),
                    "materials.m.bsdf.reflectance: expected a colour or a texture, got "
                    "\"nowhere.png\", which names no image file");
    fs::remove_all(dir);
}

// A JPEG cut off part-way decodes without an error (libjpeg fills the rest with grey), and a cut
// PNG sends OIIO down a path that leaks; both are refused on their missing end marker, naming
// the file and the parameter.
TEST(SceneFile, TruncatedJpegAndPngTexturesAreRefused) {
    const fs::path dir = scratch_dir();
    std::vector<unsigned char> pixels(64 * 64 * 3);
    uint32_t state = 7;
    for (unsigned char& p : pixels)
        p = (unsigned char)((state = state * 1664525u + 1013904223u) >> 24);
    for (const char* name : {"cut.jpg", "cut.png"}) {
        const fs::path image = dir / name;
        write_rgb8_image(image.string(), 64, 64, pixels.data());
        fs::resize_file(image, fs::file_size(image) * 6 / 10);
        const fs::path scene_path = write_file(dir / "cut.json", std::string(R"({
          "materials": {"m": {"bsdf": {"type": "diffuse", "reflectance": {"texture": ")") +
                                                                     name + R"("}}}},
          "objects": [{"shape": "plane", "material": "m"}]})");
        const std::string e = load_file_error(scene_path);
        EXPECT_CONTAINS(e, "materials.m.bsdf.reflectance.texture: ");
        EXPECT_CONTAINS(e, std::string(name) + ": the ");
        EXPECT_CONTAINS(e, " file is cut off (its end marker is missing)");
    }
    fs::remove_all(dir);
}

TEST(SceneFile, ErrorsNameTheFileAndThePath) {
    const std::string e = load_error(R"({"lights": [{"type": "point", "position": [0, 0, 0]},
        {"type": "point", "position": [0, 1, 0], "intensity": -3}]})",
                                     "lit.json");
    EXPECT_CONTAINS(e, "lit.json: lights[1].intensity: must be >= 0, got -3");
    const std::string shape = load_error(R"({"objects": [{"shape": "torus", "material": "x"}]})");
    EXPECT_CONTAINS(shape,
                    "objects[0].shape: unknown shape \"torus\"; expected one of plane, "
                    "cube, sphere, cylinder");
}

// `--camera` reads a number as an index and "framing" as the automatic camera: a scene camera
// named either would make the option mean two cameras.
TEST(SceneFile, CameraNamesThatCameraOptionsReadOtherwiseAreRefused) {
    const std::string e = load_error(R"({"cameras": [
        {"position": [0, 0, 5], "look_at": [0, 0, 0]},
        {"name": "0", "position": [0, 0, 5], "look_at": [0, 0, 0]},
        {"name": "framing", "position": [0, 0, 5], "look_at": [0, 0, 0]},
        {"name": "cam2", "position": [0, 0, 5], "look_at": [0, 0, 0]}]})");
    EXPECT_CONTAINS(e, "cameras[1].name: \"0\" is reserved");
    EXPECT_CONTAINS(e, "cameras[2].name: \"framing\" is reserved");
    EXPECT_CONTAINS(e, "2 problems");
}

TEST(SceneFile, UnknownKeysListTheValidOnesAndSuggestTheClosest) {
    const std::string e = load_error(R"({"lights": [{"type": "sun", "direction": [0, -1, 0],
                                                     "colour": [1, 1, 1]}]})");
    EXPECT_CONTAINS(e, "lights[0].colour: unknown key; expected one of");
    EXPECT_CONTAINS(e, "angular_diameter");
    EXPECT_CONTAINS(e, "did you mean \"color\"");
    EXPECT_CONTAINS(load_error(R"({"render": {}, "objetcs": []})"), "objetcs: unknown key");
}

TEST(SceneFile, EveryProblemIsReportedAtOnce) {
    const std::string e = load_error(R"({
      "render": {"width": 0, "spp": "many"},
      "materials": {"m": {"bsdf": {"type": "diffuse", "reflectance": [2, 0, 0]}}},
      "objects": [{"shape": "cube", "material": "n"}],
      "lights": [{"type": "spot", "position": [0, 0, 0], "direction": [0, 0, 0]}]})");
    EXPECT_CONTAINS(e, "5 problems");
    EXPECT_CONTAINS(e, "render.width: must be in [1, 16384], got 0");
    EXPECT_CONTAINS(e, "render.spp: expected an integer, got string \"many\"");
    EXPECT_CONTAINS(e, "materials.m.bsdf.reflectance[0]");
    EXPECT_CONTAINS(e, "objects[0].material: unknown material \"n\"");
    EXPECT_CONTAINS(e, "lights[0].direction: must not be the zero vector");
}

TEST(SceneFile, MalformedJsonGivesLineColumnAndByte) {
    const std::string e = load_error("{\n  \"render\": {\n    \"width\": 640,\n  }\n}", "bad.json");
    EXPECT_CONTAINS(e, "bad.json");
    EXPECT_CONTAINS(e, "invalid JSON");
    EXPECT_CONTAINS(e, "line 4");
    EXPECT_CONTAINS(e, "byte ");
}

TEST(SceneFile, OverflowingNumbersAreReportedAtTheirPathWithTheOtherProblems) {
    const std::string e = load_error(R"({"lights": [{"type": "point", "position": [0, 1e999, 0],
        "intensity": -1}], "render": {"exposure": -1e400}})");
    EXPECT_CONTAINS(e, "3 problems");
    EXPECT_CONTAINS(e, "lights[0].position[1]: number 1e999 is out of range");
    EXPECT_CONTAINS(e, "render.exposure: number -1e400 is out of range");
    EXPECT_CONTAINS(e, "lights[0].intensity: must be >= 0");
    EXPECT_EQ(e.find("got null"), std::string::npos) << "the overflow is reported once:\n" << e;
}

TEST(SceneFile, DeeplyNestedJsonIsRefusedWithoutExhaustingTheStack) {
    const size_t depth = 100000;
    const std::string text =
        "{\"render\": " + std::string(depth, '[') + std::string(depth, ']') + "}";
    const std::string e = load_error(text, "deep.json");
    EXPECT_CONTAINS(e, "deep.json: render");
    EXPECT_CONTAINS(e, "nested deeper than 128 levels");
}

TEST(SceneFile, DuplicateKeysAreErrors) {
    EXPECT_CONTAINS(load_error(R"({"render": {"spp": 4, "spp": 8}})"), "render.spp: duplicate key");
}

TEST(SceneFile, PluginProblemsCarryTheMaterialPath) {
    EXPECT_CONTAINS(load_error(R"({"materials": {"m": {"bsdf": {"type": "lambert"}}}})"),
                    "materials.m.bsdf.type: unknown BSDF plugin \"lambert\"");
    EXPECT_CONTAINS(load_error(R"({"materials": {"m": {"bsdf": {"type": "diffuse",
                                                                 "colour": 1}}}})"),
                    "materials.m.bsdf.colour: unknown parameter");
    EXPECT_CONTAINS(load_error(R"({"materials": {"old brick": {"bsdf": {"type": "diffuse"},
        "detail": [{"type": "diffuse"}]}}})"),
                    "materials[\"old brick\"].detail[0].type: unknown detail plugin");
    EXPECT_CONTAINS(load_error(R"({"materials": {"m": {"bsdf": {}}}})"),
                    "materials.m.bsdf.type: required key is missing");
}

// render.detail takes what --detail takes: a mode, or a mode with its fixes; texture_filter and
// the microfacet policy are render settings too.
TEST(SceneFile, RenderDetailTakesVariantsAndTheNewSettings) {
    const Scene s = parse_scene_file(
        R"({"render": {"detail": "normal+chiang+flip", "texture_filter": "point",
                       "normal_policy": "microfacet"}})",
        "v.json");
    EXPECT_EQ(s.settings.detail, "normal+chiang+flip");
    EXPECT_EQ(s.settings.texture_filter, TextureFilter::Point);
    EXPECT_EQ(s.settings.normal_policy, NormalPolicy::Microfacet);
    EXPECT_CONTAINS(load_error(R"({"render": {"detail": "normal+shiny"}})"),
                    "render.detail: --detail normal+shiny: unknown option \"shiny\"");
    EXPECT_CONTAINS(load_error(R"({"render": {"detail": "wobble"}})"),
                    "render.detail: unknown detail mode \"wobble\"");
    EXPECT_CONTAINS(load_error(R"({"render": {"texture_filter": "trilinear"}})"),
                    "render.texture_filter");
}

TEST(SceneFile, RenderCameraMustNameAnExistingCamera) {
    EXPECT_CONTAINS(load_error(R"({"render": {"camera": "top"},
        "cameras": [{"name": "front", "position": [0, 0, 1], "look_at": [0, 0, 0]}]})"),
                    "render.camera: no camera named \"top\"; the cameras are front");
    const Scene s = parse_scene_file(R"({"render": {"camera": 1}, "cameras": [
        {"position": [0, 0, 1], "look_at": [0, 0, 0]},
        {"position": [0, 0, 2], "look_at": [0, 0, 0]}]})",
                                     "cams.json");
    EXPECT_EQ(s.settings.camera, "1");
    EXPECT_EQ(parse_scene_file(R"({"render": {"camera": "framing"}})", "f.json").settings.camera,
              "framing");
    EXPECT_EQ(s.cameras[1].name, "camera1");
}

TEST(SceneFile, GltfObjectsAreImportedAndTheirMaterialsOverriddenByName) {
    const fs::path dir = scratch_dir();
    fs::copy_file(kFixtures / "scene" / "two_triangles.gltf", dir / "two_triangles.gltf",
                  fs::copy_options::overwrite_existing);
    const fs::path path = write_file(dir / "import.json", R"({
      "materials": {"red": {"bsdf": {"type": "diffuse", "reflectance": [1, 0, 0]}}},
      "cameras": [{"gltf_camera": "Cam", "name": "imported"},
                  {"position": [0, 0, 9], "look_at": [0, 0, 0]}],
      "objects": [{"gltf": "two_triangles.gltf", "materials": {"Paint": "red"},
                   "transform": {"translate": [10, 0, 0]}}]})");
    const Scene scene = load_scene_file(path.string());
    ASSERT_EQ(scene.meshes.size(), 2u);
    const int red = material_named(scene, "red");
    int overridden = 0, kept = 0;
    for (const Mesh& m : scene.meshes) {
        for (const vec3& p : m.positions) EXPECT_GE(p.x, 9.0f - 1e-5f);  // moved by +10 in x
        if (m.material == red)
            ++overridden;
        else if (scene.materials.at(size_t(m.material)).name == "Trim")
            ++kept;
    }
    EXPECT_EQ(overridden, 1);
    EXPECT_EQ(kept, 1);
    ASSERT_EQ(scene.cameras.size(), 2u);
    EXPECT_EQ(scene.cameras[0].name, "imported");
    // The glTF camera node is at (0, 0.5, 4), then the object moves it by +10 in x.
    EXPECT_TRUE(near(vec3(scene.cameras[0].camera_to_world[3]), vec3(10, 0.5f, 4), 1e-4f));
    fs::remove_all(dir);
}

// A texture's uv set must exist on every mesh given its material (tests/fixtures/bad/scene/
// missing_uv_set.json and missing_uv_set_shape.json for the refusals); a mesh with the set takes
// it.
TEST(SceneFile, MaterialsReadingASecondUvSetNeedMeshesThatHaveIt) {
    const fs::path dir = scratch_dir();
    for (const char* f : {"materials.gltf", "checker.png"})
        fs::copy_file(kFixtures / "gltf" / f, dir / f, fs::copy_options::overwrite_existing);
    const fs::path path = write_file(dir / "second_set.json", R"({
      "materials": {"second": {"bsdf": {"type": "diffuse",
                                         "reflectance": {"texture": "checker.png", "uv": 1}}}},
      "objects": [{"gltf": "materials.gltf", "materials": {"textured": "second"}}]})");
    const Scene scene = load_scene_file(path.string());
    const int second = material_named(scene, "second");
    int given = 0;
    for (const Mesh& m : scene.meshes)
        if (m.material == second) {
            ++given;
            EXPECT_GE(m.uvs.size(), 2u);
        }
    EXPECT_GE(given, 1);
    ASSERT_EQ(scene.materials.at(size_t(second)).uv_reads.size(), 1u);
    EXPECT_EQ(scene.materials.at(size_t(second)).uv_reads[0].set, 1);
    EXPECT_EQ(scene.materials.at(size_t(second)).uv_reads[0].path,
              "materials.second.bsdf.reflectance.uv");
    // The same material on a plane, which has uv set 0 only.
    const fs::path plane = write_file(dir / "plane.json", R"({
      "materials": {"second": {"bsdf": {"type": "diffuse",
                                         "reflectance": {"texture": "checker.png", "uv": 1}}}},
      "objects": [{"shape": "plane", "material": "second"}]})");
    EXPECT_CONTAINS(load_file_error(plane),
                    "objects[0].material: material \"second\" reads uv set 1");
    fs::remove_all(dir);
}

TEST(SceneFile, DemoSceneLoads) {
    const Scene scene = load_scene_file((kScenes / "demo.json").string());
    EXPECT_GE(scene.meshes.size(), 3u);
    EXPECT_EQ(scene.settings.width, 640);
    EXPECT_EQ(scene.settings.height, 480);
    EXPECT_EQ(scene.settings.spp, 16);
    bool sun_with_disc = false, constant_sky = false;
    for (const Light& l : scene.lights) {
        sun_with_disc |= l.type == LightType::Directional && l.angular_diameter > 0.0f;
        constant_sky |= l.type == LightType::Environment && l.env_map == kNoTexture;
    }
    EXPECT_TRUE(sun_with_disc);
    EXPECT_TRUE(constant_sky);
    // It uses both BSDF plugins, and each material got its plugin instance.
    std::ifstream in(kScenes / "demo.json");
    const nlohmann::json file = nlohmann::json::parse(in);
    std::set<std::string> bsdfs;
    for (const auto& [name, material] : file["materials"].items())
        bsdfs.insert(material["bsdf"]["type"].get<std::string>());
    EXPECT_TRUE(bsdfs.count("diffuse") && bsdfs.count("gltf_pbr"));
    EXPECT_EQ(scene.materials.size(), file["materials"].size());
    for (const Material& m : scene.materials) EXPECT_TRUE(m.bsdf) << m.name;
    EXPECT_LT(scene.triangle_count(), 50000u) << "the demo must render in seconds";
}

TEST(SceneFile, EveryExampleSceneLoads) {
    // Scenes that name shared assets ($RELIEF_DATA/...) load when the data folder exists, and
    // otherwise fail with the message that says what to set.
    const bool have_shared = fs::is_directory(data_folder());
    int loaded = 0;
    for (const auto& entry : fs::directory_iterator(kScenes)) {
        if (entry.path().extension() != ".json") continue;
        std::ifstream in(entry.path());
        std::stringstream text;
        text << in.rdbuf();
        if (!have_shared && text.str().find("$RELIEF_DATA/") != std::string::npos) {
            try {
                load_scene_file(entry.path().string());
                ADD_FAILURE() << entry.path() << " loaded without the shared data";
            } catch (const InputError& e) {
                EXPECT_CONTAINS(e.what(), "set RELIEF_DATA to the folder");
            }
            continue;
        }
        EXPECT_NO_THROW(load_scene_file(entry.path().string())) << entry.path();
        ++loaded;
    }
    EXPECT_GE(loaded, 1);
}

TEST(LoadScene, DispatchesByExtension) {
    try {
        load_scene("model.fbx");
        ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
        EXPECT_CONTAINS(e.what(), "model.fbx");
        EXPECT_CONTAINS(e.what(), ".json");
        EXPECT_CONTAINS(e.what(), ".obj, .ply");
    }
    EXPECT_THROW(load_scene("/no/such/model.obj"), InputError);
    EXPECT_THROW(load_scene("/no/such/model.ply"), InputError);
    try {
        load_scene("/no/such/scene.json");
        ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
        EXPECT_CONTAINS(e.what(), "/no/such/scene.json");
    }
    EXPECT_THROW(load_scene("/no/such/model.glb"), InputError);
    const Scene demo = load_scene((kScenes / "demo.json").string());
    EXPECT_FALSE(demo.meshes.empty());
}

TEST(LoadScene, GltfWithoutLightsGetsASkyAndASun) {
    const Scene scene = load_scene((kFixtures / "scene" / "two_triangles.gltf").string());
    EXPECT_EQ(scene.meshes.size(), 2u);
    EXPECT_EQ(scene.materials.size(), 2u);
    ASSERT_EQ(scene.cameras.size(), 1u);  // its own camera, no framing camera
    EXPECT_EQ(scene.cameras[0].name, "Cam");
    ASSERT_EQ(scene.lights.size(), 2u);
    EXPECT_EQ(scene.lights[0].type, LightType::Environment);
    EXPECT_FLOAT_EQ(scene.lights[0].intensity, kDefaultSkyRadiance);
    EXPECT_FLOAT_EQ(scene.lights[1].intensity, kDefaultSunIrradiance);
    EXPECT_EQ(scene.lights[0].env_map, kNoTexture);
    EXPECT_EQ(scene.lights[1].type, LightType::Directional);
    EXPECT_GT(scene.lights[1].intensity, 0.0f);
    // The sun shines down onto the model's front (+Z) side.
    EXPECT_LT(scene.lights[1].direction.y, 0.0f);
    EXPECT_LT(scene.lights[1].direction.z, 0.0f);
}

// The bad-input corpus: each tests/fixtures/bad/scene/NAME.json must fail to load with an
// InputError naming the file and containing every line of NAME.expect.
std::vector<fs::path> corpus() {
    std::vector<fs::path> files;
    const fs::path dir = kFixtures / "bad" / "scene";
    if (fs::exists(dir))
        for (const auto& e : fs::directory_iterator(dir))
            if (e.path().extension() == ".json") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    return files;
}

class BadSceneCorpus : public ::testing::TestWithParam<fs::path> {};

TEST_P(BadSceneCorpus, FailsWithTheFileNameAndTheExpectedPaths) {
    const fs::path file = GetParam();
    const fs::path expect = fs::path(file).replace_extension(".expect");
    std::ifstream in(expect);
    ASSERT_TRUE(in) << "missing " << expect;
    std::vector<std::string> needles;
    for (std::string line; std::getline(in, line);)
        if (!line.empty() && line[0] != '#') needles.push_back(line);
    ASSERT_FALSE(needles.empty()) << expect << " lists nothing to expect";
    std::string message;
    try {
        load_scene(file.string());
    } catch (const InputError& e) {
        message = e.what();
    }
    ASSERT_FALSE(message.empty()) << file << " loaded without an InputError";
    EXPECT_CONTAINS(message, file.filename().string());
    for (const std::string& needle : needles) EXPECT_CONTAINS(message, needle);
}

INSTANTIATE_TEST_SUITE_P(Files, BadSceneCorpus, ::testing::ValuesIn(corpus()),
                         [](const ::testing::TestParamInfo<fs::path>& param_info) {
                             std::string name = param_info.param.stem().string();
                             for (char& c : name)
                                 if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                             return name;
                         });

TEST(BadSceneCorpusFiles, CoverEveryKindOfMistake) { EXPECT_GE(corpus().size(), 20u); }

// A texture object's "transform" (KHR_texture_transform's offset, rotation in degrees, scale):
// it reaches the lookup (the same lookup as the transformed uv), and bad ones are refused at
// their path.
TEST(SceneFile, TextureTransformsTileTexturesAndBadOnesAreRefused) {
    const fs::path dir = scratch_dir();
    fs::copy_file(kFixtures / "gltf" / "checker.png", dir / "checker.png",
                  fs::copy_options::overwrite_existing);
    const fs::path path = write_file(dir / "tiled.json", R"({
      "materials": {"tiled": {"bsdf": {"type": "diffuse", "reflectance": {
          "texture": "checker.png",
          "transform": {"offset": [0.25, 0], "rotation": 30, "scale": [3, 2]}}}}},
      "objects": [{"shape": "plane", "material": "tiled"}]})");
    const Scene scene = load_scene_file(path.string());
    const Material& m = scene.materials.at(size_t(material_named(scene, "tiled")));
    const UvTransform t = UvTransform::from_offset_rotation_scale(
        vec2(0.25f, 0.0f), glm::radians(30.0f), vec2(3.0f, 2.0f));
    const TextureStore& store = *scene.textures;
    ASSERT_EQ(store.size(), 1u);
    int differ = 0;
    for (int k = 0; k < 16; ++k) {
        const vec2 uv(0.05f + 0.06f * float(k), 0.9f - 0.05f * float(k));
        ShadingPoint sp;
        sp.uv[0] = uv;
        sp.uv_count = 1;
        sp.textures = &store;
        BsdfInstance b;
        m.bsdf->setup(sp, b);
        const vec4 expected = store.sample(TextureId(0), t.apply(uv), vec2(0.0f), vec2(0.0f));
        EXPECT_NEAR(b.albedo.x, expected.x, 1e-6f) << k;
        differ += expected.x != store.sample(TextureId(0), uv, vec2(0.0f), vec2(0.0f)).x ? 1 : 0;
    }
    EXPECT_GT(differ, 0);  // the transform changed what is read
    const auto with = [](const std::string& transform) {
        return R"({"materials": {"m": {"bsdf": {"type": "diffuse", "reflectance": {
            "texture": "checker.png", "transform": )" +
               transform + R"(}}}}, "objects": [{"shape": "plane", "material": "m"}]})";
    };
    const fs::path skew = write_file(dir / "skew.json", with(R"({"skew": 1})"));
    EXPECT_CONTAINS(load_file_error(skew),
                    "materials.m.bsdf.reflectance.transform.skew: unknown key; a texture "
                    "transform takes offset, rotation, scale");
    const fs::path flat = write_file(dir / "flat.json", with(R"({"scale": [1, 0]})"));
    EXPECT_CONTAINS(load_file_error(flat), "transform.scale: must not be 0");
    const fs::path three = write_file(dir / "three.json", with(R"({"offset": [1, 2, 3]})"));
    EXPECT_CONTAINS(load_file_error(three),
                    "transform.offset: expected [u, v] (two finite numbers), got [1,2,3]");
    fs::remove_all(dir);
}

}  // namespace
}  // namespace relief

namespace relief {
namespace {

// The objects are checked before any glTF file is loaded: a scene with thousands of objects
// lists its problems at once instead of after seconds of loading. Here the broken glTF (its
// JSON is cut off) is not even read while another object is wrong; once that is fixed, it is.
TEST(SceneFile, ObjectProblemsAreReportedBeforeAnyGltfIsLoaded) {
    const fs::path dir = scratch_dir() / "early";
    fs::create_directories(dir);
    write_file(dir / "broken.gltf", R"({"asset": {"version": "2.0"}, "meshes": [)");
    auto scene = [&](const char* material) {
        return write_file(dir / "early.json", std::string(R"({
          "materials": {"m": {"bsdf": {"type": "diffuse"}}},
          "objects": [{"gltf": "broken.gltf"}, {"gltf": "broken.gltf", "materials": {"x": "m"}},
                      {"shape": "plane", "material": ")") +
                                                  material + R"("}],
          "cameras": [{"gltf_camera": "from the glTF"}]})");
    };
    const std::string early = load_file_error(scene("no-such-material"));
    EXPECT_CONTAINS(early, "objects[2].material: ");
    EXPECT_CONTAINS(early, "no-such-material");
    EXPECT_EQ(early.find("broken.gltf"), std::string::npos) << "no glTF may be loaded: " << early;
    EXPECT_EQ(early.find("gltf_camera"), std::string::npos)
        << "the glTF cameras are unknown until the files load: " << early;
    const std::string late = load_file_error(scene("m"));
    EXPECT_CONTAINS(late, "objects[0].gltf: ");
    EXPECT_CONTAINS(late, "broken.gltf");
    fs::remove_all(dir);
}

}  // namespace
}  // namespace relief
