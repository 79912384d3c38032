// tests/unit/mesh_files_test.cpp: OBJ (with MTL) and PLY input (docs/mesh-files.md): objects
// and materials become meshes and plugins, corners weld, v flips to glTF's convention, map_Bump
// is told apart by its texels, the three PLY encodings read the same, scene files take any
// mesh file, and hostile files are refused with the file and the place in it.
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "renderer/scene/load.h"
#include "renderer/scene/obj_loader.h"
#include "renderer/scene/ply_loader.h"
#include "renderer/scene/scene_file.h"
#include "renderer/shading/plugin.h"
#include "tests/common/run_command.h"

namespace relief {
namespace {

namespace fs = std::filesystem;

std::string fixture(const std::string& name) {
    return std::string(RELIEF_FIXTURES_DIR) + "/mesh/" + name;
}

const Mesh* mesh_named(const Scene& scene, const std::string& name) {
    for (const Mesh& m : scene.meshes)
        if (m.name == name) return &m;
    return nullptr;
}

std::string error_of(const std::function<void()>& f) {
    try {
        f();
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

TEST(MeshFiles, ObjObjectsAndMtlMaterialsBecomeMeshesAndPlugins) {
    Scene scene;
    const AssetImport r = append_obj(fixture("tile.obj"), mat4(1.0f), scene);
    EXPECT_EQ(r.mesh_count, 4u);
    ASSERT_EQ(scene.meshes.size(), 4u);
    const Mesh* plain = mesh_named(scene, "Plain / default");
    const Mesh* tiles = mesh_named(scene, "Tiles / tiles");
    const Mesh* bumpy = mesh_named(scene, "Bumpy / bumpy");
    const Mesh* blender = mesh_named(scene, "BlenderNormal / blender_normal");
    ASSERT_TRUE(plain && tiles && bumpy && blender);

    // The 2 x 2 grid: 9 welded corners, 8 triangles, uvs with v flipped (OBJ's vt 0 0 at the
    // bottom left is glTF's (0, 1)), the file's normals.
    EXPECT_EQ(tiles->positions.size(), 9u);
    EXPECT_EQ(tiles->indices.size(), 24u);
    ASSERT_EQ(tiles->uvs.size(), 1u);
    for (size_t i = 0; i < tiles->positions.size(); ++i) {
        const vec3 p = tiles->positions[i];
        const vec2 uv = tiles->uvs[0][i];
        EXPECT_NEAR(uv.x, (p.x - 1.5f), 1e-6f) << i;
        EXPECT_NEAR(uv.y, 1.0f - p.y, 1e-6f) << i;
        EXPECT_EQ(tiles->normals[i], vec3(0, 0, 1));
    }
    // Fans keep OBJ's counter-clockwise front: the triangles face +z, as the normals do.
    for (size_t t = 0; t < tiles->indices.size() / 3; ++t) {
        const vec3 a = tiles->positions[tiles->indices[3 * t]],
                   b = tiles->positions[tiles->indices[3 * t + 1]],
                   c = tiles->positions[tiles->indices[3 * t + 2]];
        EXPECT_GT(glm::cross(b - a, c - a).z, 0.0f) << t;
    }

    const auto material = [&](const Mesh* m) -> const Material& {
        return scene.materials.at(size_t(m->material));
    };
    EXPECT_EQ(material(plain).name, "default");
    EXPECT_TRUE(material(plain).detail.empty());
    ASSERT_EQ(material(tiles).detail.size(), 1u);
    EXPECT_STREQ(material(tiles).detail[0]->mode(), "normal");  // norm
    ASSERT_EQ(material(bumpy).detail.size(), 1u);
    EXPECT_STREQ(material(bumpy).detail[0]->mode(), "bump");  // map_Bump of heights
    ASSERT_EQ(material(blender).detail.size(), 1u);
    EXPECT_STREQ(material(blender).detail[0]->mode(), "normal");  // map_Bump of normals
    EXPECT_EQ(material(blender).alpha_mode, AlphaMode::Blend);    // d 0.5
    EXPECT_EQ(material(tiles).alpha_mode, AlphaMode::Opaque);
    for (const Mesh& m : scene.meshes) EXPECT_TRUE(material(&m).bsdf) << m.name;
}

TEST(MeshFiles, MapBumpIsANormalMapOnlyWhenItsTexelsAreNormals) {
    EXPECT_TRUE(image_holds_normals(fixture("tile_normal.png")));
    EXPECT_FALSE(image_holds_normals(fixture("tile_height.png")));  // one channel
    EXPECT_FALSE(image_holds_normals(fixture("tile_albedo.png")));  // colours, not unit vectors
    // A grey height map stored as RGB is still heights.
    const fs::path grey =
        fs::temp_directory_path() / ("relief-grey-" + std::to_string(getpid()) + ".png");
    {
        std::vector<unsigned char> px(16 * 16 * 3);
        for (size_t i = 0; i < px.size(); ++i) px[i] = (unsigned char)(i / 3 * 7 % 256);
        auto out = OIIO::ImageOutput::create(grey.string());
        ASSERT_TRUE(out);
        out->open(grey.string(), OIIO::ImageSpec(16, 16, 3, OIIO::TypeDesc::UINT8));
        out->write_image(OIIO::TypeDesc::UINT8, px.data());
        out->close();
    }
    EXPECT_FALSE(image_holds_normals(grey.string()));
    fs::remove(grey);
}

TEST(MeshFiles, NormalMappedObjGetsTangentsFromItsUvs) {
    const Scene scene = load_scene(fixture("tile.obj"));
    const Mesh* tiles = mesh_named(scene, "Tiles / tiles");
    ASSERT_TRUE(tiles);
    ASSERT_EQ(tiles->tangents.size(), tiles->positions.size());
    EXPECT_TRUE(tiles->tangents_generated);
    // u runs along +x on every quad: MikkTSpace's tangent is +x.
    for (const vec4& t : tiles->tangents) {
        EXPECT_NEAR(t.x, 1.0f, 1e-5f);
        EXPECT_NEAR(std::abs(t.w), 1.0f, 0.0f);
    }
    // Rendered as it is: a framing camera and the default lights.
    EXPECT_EQ(scene.cameras.size(), 1u);
    EXPECT_FALSE(scene.lights.empty());
}

TEST(MeshFiles, PlyEncodingsReadTheSame) {
    Scene ascii, little, big;
    append_ply(fixture("quad.ply"), mat4(1.0f), ascii);
    append_ply(fixture("quad_le.ply"), mat4(1.0f), little);
    append_ply(fixture("quad_be.ply"), mat4(1.0f), big);
    for (const Scene* s : {&ascii, &little, &big}) {
        ASSERT_EQ(s->meshes.size(), 1u);
        const Mesh& m = s->meshes[0];
        ASSERT_EQ(m.positions.size(), 4u);
        EXPECT_EQ(m.indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));  // the quad fanned
        ASSERT_EQ(m.uvs.size(), 1u);
        EXPECT_EQ(m.uvs[0][0], vec2(0, 1));  // s t = 0 0, v flipped
        EXPECT_EQ(m.uvs[0][2], vec2(1, 0));
        EXPECT_EQ(m.normals[3], vec3(0, 0, 1));
        ASSERT_EQ(m.colors.size(), 4u);
        EXPECT_EQ(m.colors[0], vec4(1, 0, 0, 1));
        // uchar 188 is sRGB-encoded: 0.503 linear.
        EXPECT_NEAR(m.colors[3].r, srgb_to_linear(188.0f / 255.0f), 1e-6f);
        EXPECT_EQ(s->materials.at(size_t(m.material)).name, "default");
    }
    EXPECT_EQ(ascii.meshes[0].positions, little.meshes[0].positions);
    EXPECT_EQ(ascii.meshes[0].positions, big.meshes[0].positions);
}

TEST(MeshFiles, PlyFaultsNameTheLineOrTheItem) {
    const std::string head =
        "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
        "property float y\nproperty float z\nelement face 1\n"
        "property list uchar int vertex_indices\nend_header\n";
    std::string body(36, '\0');
    // Binary: a face list whose indices run past the end of the file.
    const std::string truncated = head + body + std::string("\x03\x00\x00\x00\x00", 5);
    std::string e = error_of([&] { parse_ply(truncated, "t.ply"); });
    EXPECT_NE(e.find("t.ply: element face 0: the file ends inside the data"), std::string::npos)
        << e;
    // A list longer than any face.
    e = error_of([&] { parse_ply(head + body + "\xff", "long.ply"); });
    EXPECT_NE(e.find("long.ply: element face 0"), std::string::npos) << e;
    // Ascii: not a number, on its line.
    e = error_of([&] {
        parse_ply(
            "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
            "property float z\nelement face 0\nproperty list uchar int vertex_indices\n"
            "end_header\n0 zero 0\n",
            "a.ply");
    });
    EXPECT_NE(e.find("a.ply: line 10: expected a number, got \"zero"), std::string::npos) << e;
    e = error_of([&] { parse_ply("plx\n", "n.ply"); });
    EXPECT_NE(e.find("n.ply: line 1: not a PLY file"), std::string::npos) << e;
    e = error_of([&] { parse_ply("ply\nformat ascii 1.0\nelement vertex 1\n", "h.ply"); });
    EXPECT_NE(e.find("the file ends before \"end_header\""), std::string::npos) << e;
}

TEST(MeshFiles, ObjNumbersAndIndicesAreChecked) {
    const fs::path dir = fs::temp_directory_path() / ("relief-obj-" + std::to_string(getpid()));
    fs::create_directories(dir);
    const auto load_text = [&](const std::string& text) {
        const fs::path p = dir / "m.obj";
        std::ofstream(p) << text;
        return error_of([&] {
            Scene s;
            append_obj(p.string(), mat4(1.0f), s);
        });
    };
    EXPECT_NE(load_text("v 0 0 0\nv 1 0\nv 0 1 0\nf 1 2 3\n")
                  .find("line 2: \"v\" needs 3 coordinates, got 2"),
              std::string::npos);
    EXPECT_NE(load_text("v 0 0 0\nv 1 0 0\nv 0 1 1e999\nf 1 2 3\n")
                  .find("line 3: \"v\": \"1e999\" is not a finite number"),
              std::string::npos);
    EXPECT_NE(
        load_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//2 3//1\n").find("out of bounds"),
        std::string::npos);
    // A missing MTL is a warning: the faces render with the default material.
    EXPECT_EQ(load_text("mtllib none.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl x\nf 1 2 3\n"), "");
    fs::remove_all(dir);
}

TEST(MeshFiles, SceneFilesTakeAnyMeshFileAndOverrideMtlMaterialsByName) {
    const std::string tile = fixture("tile.obj"), quad = fixture("quad_be.ply");
    const Scene scene = parse_scene_file(
        R"({
      "materials": {"clay": {"bsdf": {"type": "diffuse"}}},
      "objects": [{"mesh": ")" +
            tile + R"(", "materials": {"tiles": "clay"}},
                  {"mesh": ")" +
            quad + R"(", "material": "clay", "transform": {"translate": [0, 2, 0]}}],
      "cameras": [{"position": [2, 1, 5], "look_at": [2, 1, 0]}]})",
        "s.json");
    ASSERT_EQ(scene.meshes.size(), 5u);
    int clay = -1;
    for (size_t i = 0; i < scene.materials.size(); ++i)
        if (scene.materials[i].name == "clay") clay = int(i);
    ASSERT_GE(clay, 0);
    EXPECT_EQ(mesh_named(scene, "Tiles / tiles")->material, clay);
    EXPECT_NE(mesh_named(scene, "Bumpy / bumpy")->material, clay);
    EXPECT_EQ(scene.meshes.back().material, clay);
    EXPECT_NEAR(scene.meshes.back().positions[0].y, 2.0f, 1e-6f);

    std::string e = error_of([&] {
        parse_scene_file(R"({"materials": {"clay": {"bsdf": {"type": "diffuse"}}},
          "objects": [{"gltf": ")" +
                             tile + R"("}]})",
                         "g.json");
    });
    EXPECT_NE(e.find("objects[0].gltf: expected a .gltf or .glb file"), std::string::npos) << e;
    EXPECT_NE(e.find("give other mesh files as \"mesh\""), std::string::npos) << e;
    e = error_of([&] {
        parse_scene_file(
            R"({"materials": {"x": {"bsdf": {"type": "diffuse"}}},
                              "objects": [{"mesh": ")" +
                tile + R"(", "materials": {"tile": "x"}}]})",
            "n.json");
    });
    EXPECT_NE(e.find("did you mean \"tiles\"?"), std::string::npos) << e;
}

TEST(MeshFiles, ReliefRendersAnObjWithItsMtlAndNormalMap) {
    const fs::path out =
        fs::temp_directory_path() / ("relief-obj-render-" + std::to_string(getpid()) + ".exr");
    const test::RunResult r =
        test::run_command(std::string(RELIEF_BINARY) + " render '" + fixture("tile.obj") +
                          "' -o '" + out.string() + "' --width 96 --height 32 --spp 4 --quiet");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    // The one map that is not used is named.
    EXPECT_NE(r.output.find("material \"blender_normal\": not used: map_Ks"), std::string::npos)
        << r.output;
    auto in = OIIO::ImageInput::open(out.string());
    ASSERT_TRUE(in);
    std::vector<float> px(size_t(in->spec().width) * size_t(in->spec().height) * 4);
    in->read_image(0, 0, 0, 4, OIIO::TypeDesc::FLOAT, px.data());
    double covered = 0.0;
    for (size_t i = 3; i < px.size(); i += 4) covered += px[i];
    // The framing camera fits the row of quads (6 x 1 m) into the 3:1 frame: they cover about a
    // fifth of it (a bounding sphere's framing, 5 %, would fail).
    EXPECT_GT(covered, 0.12 * double(px.size() / 4));
    fs::remove(out);
    fs::remove(out.string().substr(0, out.string().size() - 4) + ".png");
}

}  // namespace
}  // namespace relief
