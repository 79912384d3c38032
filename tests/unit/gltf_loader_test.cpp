// tests/unit/gltf_loader_test.cpp: glTF import: accessor decoding (index and component types,
// normalized integers, strides, sparse), node transforms and mirroring, strips and fans,
// degenerate triangles, cameras and lights, materials and textures, GLB, and a corpus of bad
// files that must each be rejected with the file name and the JSON path of the problem.
#include "renderer/scene/gltf_loader.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <glm/gtc/matrix_transform.hpp>
#include <set>

#include "renderer/scene/gltf_uri.h"
#include "renderer/shading/plugin.h"
#include "renderer/util/error.h"

namespace relief {
namespace {

namespace fs = std::filesystem;

std::string fixture(const std::string& name) {
    return std::string(RELIEF_FIXTURES_DIR) + "/gltf/" + name;
}

std::string bad_fixture(const std::string& name) {
    return std::string(RELIEF_FIXTURES_DIR) + "/bad/gltf/" + name;
}

Scene load(const std::string& path, const mat4& transform = mat4(1.0f)) {
    Scene scene;
    append_gltf(path, transform, scene);
    return scene;
}

/// The InputError message of loading `path` ("" when it loads).
std::string load_error(const std::string& path) {
    Scene scene;
    try {
        append_gltf(path, mat4(1.0f), scene);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

void expect_near(const vec3& a, const vec3& b, float eps = 1e-5f) {
    EXPECT_NEAR(a.x, b.x, eps);
    EXPECT_NEAR(a.y, b.y, eps);
    EXPECT_NEAR(a.z, b.z, eps);
}

void expect_near(const vec2& a, const vec2& b, float eps = 1e-6f) {
    EXPECT_NEAR(a.x, b.x, eps);
    EXPECT_NEAR(a.y, b.y, eps);
}

/// Unit geometric normal of triangle t, from the winding.
vec3 geometric_normal(const Mesh& m, size_t t) {
    const vec3 p0 = m.positions[m.indices[3 * t]], p1 = m.positions[m.indices[3 * t + 1]],
               p2 = m.positions[m.indices[3 * t + 2]];
    return glm::normalize(glm::cross(p1 - p0, p2 - p0));
}

const std::vector<uint32_t> kQuadIndices = {0, 1, 2, 0, 2, 3};

TEST(GltfLoader, EveryIndexTypeAndNonIndexed) {
    Scene scene;
    const AssetImport r = append_gltf(fixture("index_types.gltf"), mat4(1.0f), scene);
    EXPECT_EQ(r.first_mesh, 0u);
    EXPECT_EQ(r.mesh_count, 4u);
    EXPECT_EQ(r.first_material, 0u);
    ASSERT_EQ(r.material_count, 1u);
    ASSERT_EQ(scene.meshes.size(), 4u);
    EXPECT_EQ(scene.materials[0].name, "default");
    EXPECT_NE(scene.materials[0].bsdf, nullptr);
    for (size_t i = 0; i < 3; ++i) {
        SCOPED_TRACE(scene.meshes[i].name);
        EXPECT_EQ(scene.meshes[i].indices, kQuadIndices);
        EXPECT_EQ(scene.meshes[i].material, 0);
        expect_near(scene.meshes[i].positions[2], vec3(2.0f * float(i) + 1.0f, 1.0f, 0.0f));
    }
    EXPECT_EQ(scene.meshes[0].name, "u8 / primitive 0");
    const Mesh& flat = scene.meshes[3];
    EXPECT_EQ(flat.indices, (std::vector<uint32_t>{0, 1, 2, 3, 4, 5}));
    ASSERT_EQ(flat.positions.size(), 6u);
    expect_near(flat.positions[4], vec3(7.0f, 1.0f, 0.0f));
    EXPECT_TRUE(flat.normals.empty());
    EXPECT_TRUE(flat.uvs.empty());
}

TEST(GltfLoader, SecondImportAppendsWithOffsets) {
    Scene scene;
    append_gltf(fixture("index_types.gltf"), mat4(1.0f), scene);
    const AssetImport r = append_gltf(fixture("index_types.gltf"), mat4(1.0f), scene);
    EXPECT_EQ(r.first_mesh, 4u);
    EXPECT_EQ(r.mesh_count, 4u);
    EXPECT_EQ(r.first_material, 1u);
    EXPECT_EQ(r.material_count, 1u);
    ASSERT_EQ(scene.meshes.size(), 8u);
    EXPECT_EQ(scene.meshes[5].material, 1);
}

TEST(GltfLoader, NormalizedIntegerAttributesAreDequantized) {
    const Scene scene = load(fixture("quantized.gltf"));
    ASSERT_EQ(scene.meshes.size(), 1u);
    const Mesh& m = scene.meshes[0];
    ASSERT_EQ(m.uvs.size(), 2u);
    ASSERT_EQ(m.uvs[0].size(), 3u);
    ASSERT_EQ(m.uvs[1].size(), 3u);
    expect_near(m.uvs[0][1], vec2(1.0f, 0.0f));
    expect_near(m.uvs[0][2], vec2(128.0f / 255.0f, 51.0f / 255.0f));
    expect_near(m.uvs[1][0], vec2(0.0f, 1.0f));
    expect_near(m.uvs[1][1], vec2(32768.0f / 65535.0f, 0.0f));
    expect_near(m.uvs[1][2], vec2(1.0f / 65535.0f, 13107.0f / 65535.0f));
    // Signed normalized: max(c / 127, -1), so -128 gives exactly -1.
    ASSERT_EQ(m.normals.size(), 3u);
    expect_near(m.normals[0], vec3(0, 0, 1));
    expect_near(m.normals[1], vec3(-1, 0, 0));
    expect_near(m.normals[2], vec3(0, 1, 0));
    ASSERT_EQ(m.tangents.size(), 3u);
    expect_near(vec3(m.tangents[1]), vec3(0, -1, 0));
    EXPECT_EQ(m.tangents[0].w, 1.0f);
    EXPECT_EQ(m.tangents[1].w, -1.0f);
}

TEST(GltfLoader, InterleavedAttributesInAnExternalBuffer) {
    const Scene scene = load(fixture("interleaved.gltf"));
    ASSERT_EQ(scene.meshes.size(), 1u);
    const Mesh& m = scene.meshes[0];
    EXPECT_EQ(m.indices, kQuadIndices);
    ASSERT_EQ(m.positions.size(), 4u);
    ASSERT_EQ(m.normals.size(), 4u);
    ASSERT_EQ(m.uvs.size(), 1u);
    const vec3 positions[] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    const vec2 uvs[] = {{0, 1}, {1, 1}, {1, 0}, {0, 0}};
    for (size_t i = 0; i < 4; ++i) {
        expect_near(m.positions[i], positions[i]);
        expect_near(m.normals[i], vec3(0, 0, 1));
        expect_near(m.uvs[0][i], uvs[i]);
    }
}

TEST(GltfLoader, SparseAccessorsSubstituteValues) {
    const Scene scene = load(fixture("sparse.gltf"));
    ASSERT_EQ(scene.meshes.size(), 2u);
    const std::vector<vec3> with_base = {{0, 0, 0}, {5, 0, 0}, {1, 1, 0}, {0, 5, 0}};
    const std::vector<vec3> zeros = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    ASSERT_EQ(scene.meshes[0].positions.size(), 4u);
    ASSERT_EQ(scene.meshes[1].positions.size(), 4u);
    for (size_t i = 0; i < 4; ++i) {
        expect_near(scene.meshes[0].positions[i], with_base[i]);
        expect_near(scene.meshes[1].positions[i], zeros[i]);
    }
}

TEST(GltfLoader, NodeHierarchyComposesTrsAndMatrix) {
    const Scene scene = load(fixture("hierarchy.gltf"));
    ASSERT_EQ(scene.meshes.size(), 2u);
    // child: T(1,2,3) * R_y(90 deg) * S(2) * T(0,0,5); R_y(90) maps (x,y,z) to (z,y,-x).
    const Mesh& child = scene.meshes[0];
    expect_near(child.positions[0], vec3(11, 2, 3));
    expect_near(child.positions[1], vec3(11, 2, 1));
    expect_near(child.positions[2], vec3(11, 4, 3));
    // Normals and tangents stay in object space; the mesh carries the frame transforms.
    expect_near(child.world_normal(0), vec3(1, 0, 0));
    expect_near(vec3(child.world_tangent(0)), vec3(0, 0, -1));
    EXPECT_EQ(child.world_tangent(0).w, 1.0f);
    EXPECT_EQ(child.indices, (std::vector<uint32_t>{0, 1, 2}));
    expect_near(geometric_normal(child, 0), child.world_normal(0));
}

TEST(GltfLoader, ImportTransformPremultipliesNodeTransforms) {
    const mat4 lift = glm::translate(mat4(1.0f), vec3(0, 10, 0));
    const Scene scene = load(fixture("hierarchy.gltf"), lift);
    ASSERT_EQ(scene.meshes.size(), 2u);
    expect_near(scene.meshes[0].positions[0], vec3(11, 12, 3));
    expect_near(scene.meshes[1].positions[1], vec3(-1, 10, 0));
}

TEST(GltfLoader, MirroringNodeRewindsAndFlipsTangentSign) {
    const Scene scene = load(fixture("hierarchy.gltf"));
    ASSERT_EQ(scene.meshes.size(), 2u);
    const Mesh& mirror = scene.meshes[1];
    expect_near(mirror.positions[1], vec3(-1, 0, 0));
    EXPECT_EQ(mirror.indices, (std::vector<uint32_t>{0, 2, 1}));
    expect_near(mirror.world_normal(0), vec3(0, 0, 1));
    // The front face still agrees with the transformed normal.
    expect_near(geometric_normal(mirror, 0), mirror.world_normal(0));
    EXPECT_EQ(mirror.handedness, -1.0f);
    // The file's w is kept in object space; in world space it picks up sign(det).
    EXPECT_EQ(mirror.tangents[0].w, 1.0f);
    expect_near(vec3(mirror.world_tangent(0)), vec3(-1, 0, 0));
    EXPECT_EQ(mirror.world_tangent(0).w, -1.0f);
    // The world bitangent w * cross(n, t) equals the mirrored object bitangent (0, 1, 0).
    const vec3 bitangent = mirror.world_tangent(0).w *
                           glm::cross(mirror.world_normal(0), vec3(mirror.world_tangent(0)));
    expect_near(bitangent, vec3(0, 1, 0));
}

TEST(GltfLoader, SceneSelection) {
    const Scene by_default = load(fixture("default_scene.gltf"));
    ASSERT_EQ(by_default.meshes.size(), 1u);
    EXPECT_NEAR(by_default.meshes[0].positions[0].z, 2.0f, 1e-6f);
    // Without scenes every root node is loaded with its children.
    const Scene roots = load(fixture("no_scene.gltf"));
    ASSERT_EQ(roots.meshes.size(), 3u);
}

TEST(GltfLoader, TangentsWithoutNormalsAreIgnored) {
    const Scene scene = load(fixture("tangent_without_normal.gltf"));
    ASSERT_EQ(scene.meshes.size(), 1u);
    EXPECT_TRUE(scene.meshes[0].normals.empty());
    EXPECT_TRUE(scene.meshes[0].tangents.empty());
}

TEST(GltfLoader, RadiometricLightUnitsReadIntensitiesAsWatts) {
    // --gltf-light-units radiometric: W/m^2 and W/sr as written, no 683 lm/W.
    gltf::set_light_units(gltf::LightUnits::Radiometric);
    testing::internal::CaptureStderr();
    const Scene scene = load(fixture("camera_lights.gltf"));
    testing::internal::GetCapturedStderr();
    gltf::set_light_units(gltf::LightUnits::Photometric);
    ASSERT_EQ(scene.lights.size(), 3u);
    EXPECT_FLOAT_EQ(scene.lights[0].intensity, 3.0f);
    EXPECT_FLOAT_EQ(scene.lights[1].intensity, 50.0f);
}

TEST(GltfLoader, ZeroLengthNormalsFallBackToFlatShading) {
    testing::internal::CaptureStderr();
    const Scene scene = load(fixture("zero_normal.gltf"));
    const std::string err = testing::internal::GetCapturedStderr();
    ASSERT_EQ(scene.meshes.size(), 1u);
    EXPECT_TRUE(scene.meshes[0].normals.empty());
    EXPECT_TRUE(scene.meshes[0].tangents.empty());
    EXPECT_NE(err.find("attributes.NORMAL: zero-length normals; using flat shading"),
              std::string::npos)
        << err;
}

TEST(GltfLoader, CamerasAndPunctualLights) {
    testing::internal::CaptureStderr();
    const Scene scene = load(fixture("camera_lights.gltf"));
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_NE(err.find("cameras[1]: orthographic cameras are not supported"), std::string::npos)
        << err;
    ASSERT_EQ(scene.cameras.size(), 1u);
    const Camera& cam = scene.cameras[0];
    EXPECT_EQ(cam.name, "main");
    EXPECT_FLOAT_EQ(cam.yfov, 0.7f);
    EXPECT_FLOAT_EQ(cam.aspect_ratio, 1.5f);
    EXPECT_FLOAT_EQ(cam.znear, 0.1f);
    // The node's scale of 2 is removed; the frame stays right-handed.
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(glm::length(vec3(cam.camera_to_world[c])), 1.0f, 1e-6f);
    expect_near(vec3(cam.camera_to_world[3]), vec3(0, 1, 5));
    expect_near(glm::cross(vec3(cam.camera_to_world[0]), vec3(cam.camera_to_world[1])),
                vec3(cam.camera_to_world[2]));

    ASSERT_EQ(scene.lights.size(), 3u);
    const Light& sun = scene.lights[0];
    EXPECT_EQ(sun.type, LightType::Directional);
    EXPECT_EQ(sun.name, "sun");
    // KHR_lights_punctual's lux and candela in W/m^2 and W/sr: divided by 683 lm/W.
    EXPECT_FLOAT_EQ(sun.intensity, 3.0f / 683.0f);
    expect_near(sun.color, Color(1.0f, 0.9f, 0.8f));
    expect_near(sun.direction, vec3(0, -1, 0));
    const Light& bulb = scene.lights[1];
    EXPECT_EQ(bulb.type, LightType::Point);
    EXPECT_EQ(bulb.name, "bulb");
    EXPECT_FLOAT_EQ(bulb.intensity, 50.0f / 683.0f);
    EXPECT_FLOAT_EQ(bulb.range, 10.0f);
    expect_near(bulb.position, vec3(1, 2, 3));
    expect_near(bulb.color, Color(1.0f));
    const Light& spot = scene.lights[2];
    EXPECT_EQ(spot.type, LightType::Spot);
    expect_near(spot.position, vec3(0, 4, 0));
    expect_near(spot.direction, vec3(0, -1, 0));
    EXPECT_FLOAT_EQ(spot.inner_cone, 0.2f);
    EXPECT_FLOAT_EQ(spot.outer_cone, 0.5f);
}

/// The registered texture whose file name ends with `suffix` and matches the description.
bool has_texture(const TextureStore& store, const std::string& suffix, Wrap s, Wrap t, bool srgb) {
    for (size_t i = 0; i < store.size(); ++i) {
        const TextureDesc& d = store.desc(TextureId(i));
        const bool suffix_ok =
            d.path.size() >= suffix.size() &&
            d.path.compare(d.path.size() - suffix.size(), suffix.size(), suffix) == 0;
        if (suffix_ok && d.wrap_s == s && d.wrap_t == t && d.srgb == srgb) return true;
    }
    return false;
}

TEST(GltfLoader, TextureTransformMapsAsTheExtensionsExample) {
    // KHR_texture_transform's example: offset (0, 1), rotation 90 degrees, scale 0.5 uses the
    // image's lower-left quadrant, turned: the unit square's corners land on its corners.
    const UvTransform t =
        UvTransform::from_offset_rotation_scale(vec2(0.0f, 1.0f), 1.57079632679f, vec2(0.5f));
    expect_near(vec3(t.apply(vec2(0, 0)), 0), vec3(0, 1, 0));
    expect_near(vec3(t.apply(vec2(1, 0)), 0), vec3(0, 0.5f, 0));
    expect_near(vec3(t.apply(vec2(0, 1)), 0), vec3(0.5f, 1, 0));
    expect_near(vec3(t.apply(vec2(1, 1)), 0), vec3(0.5f, 0.5f, 0));
    expect_near(vec3(t.apply_vector(vec2(1, 0)), 0), vec3(0, -0.5f, 0));
}

TEST(GltfLoader, RequiredTextureTransformAndVertexColoursShadeTheBaseColour) {
    // The extension is required by the file (as Blender writes tiled textures) and applies to
    // the lookup; COLOR_0 (red) multiplies the base colour (glTF 3.9.2).
    testing::internal::CaptureStderr();
    const Scene scene = load(fixture("texture_transform.gltf"));
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_EQ(err.find("KHR_texture_transform"), std::string::npos) << err;
    ASSERT_EQ(scene.meshes.size(), 1u);
    ASSERT_EQ(scene.meshes[0].colors.size(), 3u);
    expect_near(vec3(scene.meshes[0].colors[1]), vec3(1, 0, 0));
    const TextureStore& store = *scene.textures;
    TextureId checker = kNoTexture;
    for (size_t i = 0; i < store.size(); ++i)
        if (store.desc(TextureId(i)).path.find("checker.png") != std::string::npos)
            checker = TextureId(i);
    ASSERT_NE(checker, kNoTexture);
    const UvTransform t =
        UvTransform::from_offset_rotation_scale(vec2(0.0f, 1.0f), 1.57079632679f, vec2(0.5f));
    for (const vec2 uv : {vec2(0.1f, 0.2f), vec2(0.6f, 0.3f), vec2(0.35f, 0.9f)}) {
        ShadingPoint sp;
        sp.uv[0] = uv;
        sp.uv_count = 1;
        sp.vertex_color = scene.meshes[0].colors[0];
        sp.textures = &store;
        BsdfInstance b;
        scene.materials[0].bsdf->setup(sp, b);
        const vec4 texel = store.sample(checker, t.apply(uv), vec2(0.0f), vec2(0.0f));
        const vec4 untransformed = store.sample(checker, uv, vec2(0.0f), vec2(0.0f));
        EXPECT_NEAR(b.albedo.x, texel.x, 1e-5f) << uv.x << ", " << uv.y;
        EXPECT_EQ(b.albedo.y, 0.0f);  // red vertex colour
        EXPECT_EQ(b.albedo.z, 0.0f);
        (void)untransformed;
    }
    // And the transform matters at these points: not all equal the untransformed lookups.
    int differ = 0;
    for (const vec2 uv : {vec2(0.1f, 0.2f), vec2(0.6f, 0.3f), vec2(0.35f, 0.9f)})
        differ += store.sample(checker, t.apply(uv), vec2(0.0f), vec2(0.0f)).x !=
                          store.sample(checker, uv, vec2(0.0f), vec2(0.0f)).x
                      ? 1
                      : 0;
    EXPECT_GT(differ, 0);
}

TEST(GltfLoader, DroppedFeaturesAreNamed) {
    testing::internal::CaptureStderr();
    const Scene scene = load(fixture("morph_skin.gltf"));
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_EQ(scene.meshes.size(), 1u);
    EXPECT_NE(err.find("skins are not applied; the meshes render in their bind pose (nodes[0])"),
              std::string::npos)
        << err;
    EXPECT_NE(err.find("morph targets with non-zero weights are not applied; the base shapes "
                       "render (meshes[0])"),
              std::string::npos)
        << err;
    EXPECT_NE(err.find("vertex colour sets after COLOR_0 are not used "
                       "(meshes[0].primitives[0].attributes.COLOR_1)"),
              std::string::npos)
        << err;
    ASSERT_EQ(scene.meshes[0].colors.size(), 3u);  // COLOR_0 (VEC3) is used, alpha 1
    EXPECT_FLOAT_EQ(scene.meshes[0].colors[0].w, 1.0f);
    EXPECT_FLOAT_EQ(scene.meshes[0].colors[0].x, 0.5f);
}

TEST(GltfLoader, MaterialsTexturesAndWrapModes) {
    testing::internal::CaptureStderr();
    Scene scene;
    const AssetImport r = append_gltf(fixture("materials.gltf"), mat4(1.0f), scene);
    const std::string err = testing::internal::GetCapturedStderr();
    // KHR_texture_transform (on the emissive texture) is read, not ignored.
    EXPECT_EQ(err.find("KHR_texture_transform"), std::string::npos) << err;

    ASSERT_EQ(r.material_count, 3u);
    ASSERT_EQ(scene.materials.size(), 3u);
    const Material& textured = scene.materials[0];
    EXPECT_EQ(textured.name, "textured");
    EXPECT_TRUE(textured.double_sided);
    EXPECT_EQ(textured.alpha_mode, AlphaMode::Mask);
    EXPECT_FLOAT_EQ(textured.alpha_cutoff, 0.25f);
    EXPECT_EQ(scene.materials[1].name, "material 1");
    EXPECT_FALSE(scene.materials[1].double_sided);
    EXPECT_EQ(scene.materials[1].alpha_mode, AlphaMode::Blend);
    EXPECT_FLOAT_EQ(scene.materials[1].alpha_cutoff, 0.5f);
    EXPECT_EQ(scene.materials[2].name, "default");
    for (const Material& m : scene.materials) EXPECT_NE(m.bsdf, nullptr) << m.name;

    ASSERT_EQ(scene.meshes.size(), 3u);
    EXPECT_EQ(scene.meshes[0].material, 0);
    EXPECT_EQ(scene.meshes[1].material, 1);
    EXPECT_EQ(scene.meshes[2].material, 2);
    EXPECT_EQ(scene.meshes[0].uvs.size(), 2u);

    // Base colour: checker.png through sampler 0 (mirror, clamp), sRGB. Metallic-roughness:
    // the same image through sampler 1 (repeat), linear.
    const TextureStore& store = *scene.textures;
    EXPECT_TRUE(has_texture(store, "/checker.png", Wrap::Mirror, Wrap::Clamp, true));
    EXPECT_TRUE(has_texture(store, "/checker.png", Wrap::Repeat, Wrap::Repeat, false));
    // The bufferView image (occlusion, linear) and the data: URI image (emissive, sRGB) were
    // written as PNG files to the store's temporary folder.
    std::set<std::string> written;
    for (size_t i = 0; i < store.size(); ++i) {
        const TextureDesc& d = store.desc(TextureId(i));
        if (d.path.rfind(scene.textures->temp_dir(), 0) == 0 &&
            fs::path(d.path).extension() == ".png") {
            EXPECT_TRUE(fs::is_regular_file(d.path)) << d.path;
            written.insert(d.path);
        }
    }
    EXPECT_EQ(written.size(), 2u);
    // The normalTexture became a normal_map detail plugin; its image (the data: URI, also the
    // emissive one) is registered a second time, linear.
    ASSERT_EQ(textured.detail.size(), 1u);
    EXPECT_STREQ(textured.detail[0]->mode(), "normal");
    EXPECT_TRUE(has_texture(store, ".png", Wrap::Repeat, Wrap::Repeat, true));
}

TEST(GltfLoader, MaterialParametersReachTheBsdf) {
    const Scene scene = load(fixture("materials.gltf"));
    ShadingPoint sp;
    sp.textures = scene.textures.get();
    sp.uv_count = 2;
    sp.uv[0] = sp.uv[1] = vec2(0.125f, 0.125f);  // centre of checker.png's white texel (0, 0)
    BsdfInstance textured;
    scene.materials[0].bsdf->setup(sp, textured);
    // baseColorFactor times a lookup of checker.png through sampler 0 (mirror, clamp; sRGB).
    TextureId base = kNoTexture;
    for (size_t i = 0; i < scene.textures->size(); ++i) {
        const TextureDesc& d = scene.textures->desc(TextureId(i));
        if (fs::path(d.path).filename() == "checker.png" && d.wrap_s == Wrap::Mirror) base = int(i);
    }
    ASSERT_NE(base, kNoTexture);
    const vec4 texel = scene.textures->sample(base, sp.uv[0], vec2(0.0f), vec2(0.0f));
    EXPECT_GT(texel.x, 0.5f);
    expect_near(textured.albedo, Color(1.0f, 0.5f, 0.25f) * Color(texel), 1e-5f);
    EXPECT_NEAR(textured.opacity, 1.0f, 1e-5f);
    // The data: URI image (10, 250, 10), sRGB-decoded, times emissiveStrength 4.
    const Color emission(srgb_to_linear(10.0f / 255.0f), srgb_to_linear(250.0f / 255.0f),
                         srgb_to_linear(10.0f / 255.0f));
    expect_near(scene.materials[0].bsdf->emitted(textured, vec3(0, 0, 1)), 4.0f * emission, 1e-2f);
    BsdfInstance plain;
    scene.materials[1].bsdf->setup(sp, plain);
    expect_near(plain.albedo, Color(1.0f), 1e-6f);
    expect_near(scene.materials[1].bsdf->emitted(plain, vec3(0, 0, 1)), Color(0.0f), 0.0f);
}

TEST(GltfLoader, BinaryGlbWithEmbeddedImage) {
    const Scene scene = load(fixture("quad.glb"));
    ASSERT_EQ(scene.meshes.size(), 1u);
    EXPECT_EQ(scene.meshes[0].indices, kQuadIndices);
    ASSERT_EQ(scene.materials.size(), 1u);
    EXPECT_EQ(scene.materials[0].name, "glb material");
    ASSERT_EQ(scene.textures->size(), 1u);
    const TextureDesc& d = scene.textures->desc(0);
    EXPECT_EQ(fs::path(d.path).extension(), ".png");
    EXPECT_TRUE(d.srgb);
}

TEST(GltfLoader, StripsAndFansAreTriangulatedLinesSkipped) {
    testing::internal::CaptureStderr();
    const Scene scene = load(fixture("strip_fan.gltf"));
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_NE(err.find("meshes[0].primitives[2]: points and lines are not rendered"),
              std::string::npos)
        << err;
    // Index repeats that stitch a strip are dropped silently.
    EXPECT_EQ(err.find("dropped"), std::string::npos) << err;
    ASSERT_EQ(scene.meshes.size(), 3u);
    EXPECT_EQ(scene.meshes[0].indices, (std::vector<uint32_t>{0, 1, 2, 1, 3, 2, 2, 3, 4}));
    EXPECT_EQ(scene.meshes[1].indices, (std::vector<uint32_t>{1, 2, 0, 2, 3, 0, 3, 4, 0}));
    EXPECT_EQ(scene.meshes[2].indices, (std::vector<uint32_t>{0, 1, 2, 2, 3, 4}));
    EXPECT_EQ(scene.meshes[2].name, "modes / primitive 3");
    // Every triangle of a strip or fan faces the same way.
    for (const Mesh& m : scene.meshes)
        for (size_t t = 1; t < m.triangle_count(); ++t)
            expect_near(geometric_normal(m, t), geometric_normal(m, 0));
}

TEST(GltfLoader, FewDegenerateTrianglesAreDroppedWithAWarning) {
    testing::internal::CaptureStderr();
    const Scene scene = load(fixture("few_degenerate.gltf"));
    const std::string err = testing::internal::GetCapturedStderr();
    ASSERT_EQ(scene.meshes.size(), 1u);
    EXPECT_EQ(scene.meshes[0].indices, kQuadIndices);
    EXPECT_NE(err.find("few_degenerate.gltf: meshes[0].primitives[0]: dropped 1 of 3 triangles "
                       "with zero area: 2"),
              std::string::npos)
        << err;
}

struct BadCase {
    const char* file;
    const char* fragment;  ///< expected in the message, with the file name
};

class GltfBadInput : public testing::TestWithParam<BadCase> {};

TEST_P(GltfBadInput, IsRejectedWithFileAndPath) {
    const BadCase& c = GetParam();
    const std::string message = load_error(bad_fixture(c.file));
    ASSERT_FALSE(message.empty()) << c.file << " loaded without error";
    EXPECT_NE(message.find(c.file), std::string::npos) << message;
    EXPECT_NE(message.find(c.fragment), std::string::npos) << message;
}

const BadCase kBadCases[] = {
    {"truncated.gltf", "invalid JSON (byte"},
    {"deep_nesting.gltf", "nesting is deeper than 256 levels"},
    {"missing_buffer.gltf", "buffers[0].uri: file not found"},
    {"uri_escape.gltf", "buffers[0].uri: \"../gltf/../../outside.bin\" leaves the asset's folder"},
    {"uri_absolute.gltf", "buffers[0].uri: \"/etc/hostname\" is an absolute path"},
    {"uri_nul.gltf", "buffers[0].uri: \"truncated.gltf\\u0000.bin\" contains a NUL"},
    {"uri_directory.gltf", "is a directory"},
    {"uri_scheme.gltf", "buffers[0].uri: \"https://example.com/buffer.bin\" is not a relative"},
    {"accessor_index_out_of_range.gltf",
     "meshes[0].primitives[0].attributes.POSITION: index 9 is out of range"},
    {"accessor_past_end.gltf", "accessors[0].count: the accessor's data"},
    {"view_past_buffer.gltf", "bufferViews[0].byteLength: bytes 0 + 4096 run past the end"},
    {"accessor_misaligned.gltf",
     "accessors[1].byteOffset: is 2, not a multiple of the 4-byte component size"},
    {"view_misaligned.gltf",
     "bufferViews[1].byteOffset: is 34, so accessors[1] starts at byte 34 of its buffer, not a "
     "multiple of its 4-byte component size"},
    {"overflow_count.gltf", "accessors[0].count: the accessor's data"},
    {"wrong_type.gltf", "accessors[0].count: expected a non-negative integer, got \"three\""},
    {"negative_index.gltf", "meshes[0].primitives[0].indices: expected an index into accessors"},
    {"index_beyond_vertex_count.gltf",
     "meshes[0].primitives[0].indices: index 7 at position 2 of accessors[2] is not below the "
     "vertex count 3"},
    {"nan_positions.gltf",
     "meshes[0].primitives[0].attributes.POSITION: accessors[0] element 1 is not finite"},
    {"all_degenerate.gltf", "meshes[0].primitives[0]: its only triangle is degenerate"},
    {"small_stride.gltf", "bufferViews[0].byteStride: is 8 bytes, less than the 12-byte"},
    {"version_3.gltf", "asset.version: glTF version \"3.0\" is not supported"},
    {"required_extension.gltf",
     "extensionsRequired[0]: the file's geometry is compressed (KHR_draco_mesh_compression)"},
    {"texture_transform_offset.gltf",
     "baseColorTexture.extensions.KHR_texture_transform.offset: expected an array of 2 numbers"},
    {"texture_transform_texcoord.gltf", "KHR_texture_transform.texCoord"},
    {"missing_position.gltf", "meshes[0].primitives[0].attributes: POSITION is missing"},
    {"texcoord_gap.gltf",
     "meshes[0].primitives[0].attributes.TEXCOORD_1: is given without TEXCOORD_0; a "
     "primitive's TEXCOORD_n sets start at 0 and have no gaps"},
    {"texcoord_not_a_number.gltf",
     "meshes[0].primitives[0].attributes.TEXCOORD_01: not a glTF attribute"},
    {"morph_target_short.gltf",
     "meshes[0].primitives[0].targets[0].POSITION: accessors[3] has 1 elements but POSITION "
     "has 3"},
    {"morph_target_type.gltf",
     "meshes[0].primitives[0].targets[0].NORMAL: accessors[1] has type VEC2; a NORMAL morph "
     "target needs VEC3"},
    {"skin_joint_out_of_range.gltf",
     "skins[0].joints[0]: index 99 is out of range: the file has 1 nodes"},
    {"scenes_empty.gltf", "scenes: needs at least 1 element"},
    {"missing_texture.gltf", "images[0].uri: file not found"},
    {"missing_texcoord.gltf",
     "meshes[0].primitives[0].attributes: TEXCOORD_1 is missing but "
     "materials[0].pbrMetallicRoughness.baseColorTexture reads it"},
    {"texture_index_out_of_range.gltf",
     "materials[0].pbrMetallicRoughness.baseColorTexture.index: index 4 is out of range"},
    {"bad_alpha_mode.gltf", "materials[0].alphaMode: expected one of \"OPAQUE\""},
    {"bad_wrap.gltf", "samplers[0].wrapS: expected one of 33071, 33648, 10497, got 1234"},
    {"bad_camera_yfov.gltf", "cameras[0].perspective.yfov: must be in (0, 3.14159), got 4"},
    {"bad_camera_znear.gltf", "cameras[0].perspective.znear: must be > 0"},
    {"bad_camera_type.gltf", "cameras[0].type: expected one of \"perspective\""},
    {"bad_light_type.gltf", "extensions.KHR_lights_punctual.lights[0].type: expected one of"},
    {"bad_light_intensity.gltf", "lights[0].intensity: must be >= 0, got -2"},
    {"bad_spot_cone.gltf", "lights[0].spot.innerConeAngle: must be less than outerConeAngle"},
    {"node_cycle.gltf", "nodes[2].children: nodes[1] is its own ancestor"},
    {"unreadable_image.gltf", "images[0]: \"not_an_image.png\": cannot read image"},
    {"grey_normal_map.gltf",
     "grey.png: has 1 channel(s); a tangent-space normal map needs 3 (R, G, B = X, Y, Z)"},
    {"matrix_not_affine.gltf",
     "nodes[0].matrix: its last row is (1, 0, 0, 1), not (0, 0, 0, 1): a node matrix must be "
     "affine"},
    {"translation_overflow.gltf",
     "nodes[0].translation[2]: must be within +-1e18 (Relief computes in 32-bit floats), got "
     "1e+39"},
    {"two_parents.gltf", "nodes[1].children: nodes[2] already has a parent, nodes[0]"},
    {"glb_chunk_past_eof.glb", "invalid GLB: the BIN chunk length"},
    {"glb_bad_length.glb", "invalid GLB: the header says"},
    {"glb_json_past_eof.glb", "invalid GLB: the JSON chunk length"},
};

INSTANTIATE_TEST_SUITE_P(Corpus, GltfBadInput, testing::ValuesIn(kBadCases),
                         [](const testing::TestParamInfo<BadCase>& param_info) {
                             std::string name = param_info.param.file;
                             for (char& c : name)
                                 if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                             return name;
                         });

TEST(GltfLoader, EveryProblemIsReportedAtOnce) {
    const std::string message = load_error(bad_fixture("many_problems.gltf"));
    EXPECT_NE(message.find("4 problems"), std::string::npos) << message;
    for (const char* path : {"asset.version", "accessors[0].componentType", "nodes[0].mesh",
                             "bufferViews[1].byteLength"})
        EXPECT_NE(message.find(std::string("many_problems.gltf: ") + path), std::string::npos)
            << path << "\n"
            << message;
}

// An image nobody can read is one problem at images[i], however many materials use it, and
// its message names the glTF's place, not a plugin parameter or a temporary file.
TEST(GltfLoader, AnUnreadableImageIsOneProblemAtItsImage) {
    const std::string message = load_error(bad_fixture("unreadable_image.gltf"));
    EXPECT_NE(message.find("1 problem"), std::string::npos) << message;
    EXPECT_EQ(message.find("base_color"), std::string::npos) << message;
    EXPECT_EQ(message.find("normalTexture"), std::string::npos) << message;
}

TEST(GltfLoader, FailedImportLeavesTheSceneUnchanged) {
    Scene scene;
    append_gltf(fixture("index_types.gltf"), mat4(1.0f), scene);
    EXPECT_THROW(append_gltf(bad_fixture("all_degenerate.gltf"), mat4(1.0f), scene), InputError);
    EXPECT_EQ(scene.meshes.size(), 4u);
    EXPECT_EQ(scene.materials.size(), 1u);
}

TEST(GltfLoader, InvalidFileDoesNotTouchTheScene) {
    Scene scene;
    EXPECT_THROW(append_gltf(bad_fixture("many_problems.gltf"), mat4(1.0f), scene), InputError);
    EXPECT_EQ(scene.textures, nullptr);
    EXPECT_TRUE(scene.source.empty());
}

TEST(GltfLoader, MissingFileIsAnInputError) {
    const std::string message = load_error(fixture("does_not_exist.gltf"));
    EXPECT_NE(message.find("does_not_exist.gltf: file not found"), std::string::npos) << message;
}

TEST(GltfLoader, FifoUriIsRefusedWithoutBlocking) {
    const fs::path dir =
        fs::temp_directory_path() / ("relief-gltf-fifo-" + std::to_string(getpid()));
    fs::create_directories(dir);
    ASSERT_EQ(mkfifo((dir / "pipe.bin").c_str(), 0600), 0);
    {
        std::ifstream in(fixture("index_types.gltf"));
        std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        const size_t start = text.find("data:application");
        text.replace(start, text.find('"', start) - start, "pipe.bin");
        std::ofstream(dir / "fifo.gltf") << text;
    }
    const std::string message = load_error((dir / "fifo.gltf").string());
    fs::remove_all(dir);
    EXPECT_NE(message.find("buffers[0].uri"), std::string::npos) << message;
    EXPECT_NE(message.find("is not a regular file"), std::string::npos) << message;
}

TEST(GltfLoader, UrisArePercentDecodedAndPlusIsLiteral) {
    // tinygltf decodes '+' as a space; Relief resolves the uri itself and maps tinygltf's
    // request back to the right file.
    const fs::path dir =
        fs::temp_directory_path() / ("relief-gltf-uri-" + std::to_string(getpid()));
    fs::create_directories(dir);
    fs::copy_file(fixture("interleaved.bin"), dir / "a+b c.bin");
    {
        std::ifstream in(fixture("interleaved.gltf"));
        std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        text.replace(text.find("interleaved.bin"), 15, "a+b%20c.bin");
        std::ofstream(dir / "uri.gltf") << text;
    }
    const std::string message = load_error((dir / "uri.gltf").string());
    fs::remove_all(dir);
    EXPECT_EQ(message, "");
}

// A symbolic link inside the asset's folder was followed anywhere (/etc/passwd was read as a
// buffer). Real paths must stay inside the folder, or inside an --asset-root; "..", refused on
// its own, may then reach a texture folder shared beside the models.
TEST(GltfLoader, SymlinksAndDotDotStayInsideTheAssetFolderOrAnAssetRoot) {
    const fs::path root =
        fs::temp_directory_path() / ("relief-gltf-links-" + std::to_string(getpid()));
    const fs::path models = root / "models", shared = root / "shared";
    fs::create_directories(models);
    fs::create_directories(shared);
    fs::copy_file(fixture("interleaved.bin"), shared / "data.bin");
    fs::create_symlink(shared / "data.bin", models / "link.bin");
    std::ifstream in(fixture("interleaved.gltf"));
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto with_uri = [&](const std::string& uri, const std::string& name) {
        std::string t = text;
        t.replace(t.find("interleaved.bin"), 15, uri);
        std::ofstream(models / name) << t;
        return (models / name).string();
    };
    const std::string linked = with_uri("link.bin", "linked.gltf");
    const std::string dotdot = with_uri("../shared/data.bin", "dotdot.gltf");
    std::string message = load_error(linked);
    EXPECT_NE(message.find("buffers[0].uri: \"link.bin\" is a symbolic link to " +
                           fs::canonical(shared / "data.bin").string() +
                           ", outside the asset's folder; allow a folder with --asset-root"),
              std::string::npos)
        << message;
    message = load_error(dotdot);
    EXPECT_NE(message.find("leaves the asset's folder through \"..\""), std::string::npos)
        << message;
    gltf::set_asset_roots({shared.string()});
    EXPECT_EQ(load_error(linked), "");
    EXPECT_EQ(load_error(dotdot), "");
    gltf::set_asset_roots({});
    fs::remove_all(root);
}

/// The Khronos TextureCoordinateTest sample (shared data), as .gltf and as .glb.
class KhronosTextureCoordinateTest : public testing::TestWithParam<const char*> {};

TEST_P(KhronosTextureCoordinateTest, LoadsWithUvsInRange) {
    const std::string path =
        std::string(RELIEF_SHARED_DIR) + "/data/gltf/TextureCoordinateTest/" + GetParam();
    if (!fs::exists(path)) GTEST_SKIP() << "shared sample model not found: " << path;
    const Scene scene = load(path);
    ASSERT_GT(scene.meshes.size(), 0u);
    size_t with_uvs = 0;
    for (const Mesh& m : scene.meshes) {
        EXPECT_GT(m.triangle_count(), 0u) << m.name;
        EXPECT_EQ(m.normals.size(), m.positions.size()) << m.name;
        if (m.uvs.empty()) continue;
        ++with_uvs;
        ASSERT_EQ(m.uvs[0].size(), m.positions.size()) << m.name;
        for (const vec2& uv : m.uvs[0]) {
            EXPECT_GE(uv.x, -1e-6f) << m.name;
            EXPECT_LE(uv.x, 1.0f + 1e-6f) << m.name;
            EXPECT_GE(uv.y, -1e-6f) << m.name;
            EXPECT_LE(uv.y, 1.0f + 1e-6f) << m.name;
        }
    }
    EXPECT_GT(with_uvs, 0u);
    EXPECT_GT(scene.textures->size(), 0u);
}

INSTANTIATE_TEST_SUITE_P(SharedData, KhronosTextureCoordinateTest,
                         testing::Values("glTF/TextureCoordinateTest.gltf",
                                         "glTF-Binary/TextureCoordinateTest.glb"));

}  // namespace
}  // namespace relief
