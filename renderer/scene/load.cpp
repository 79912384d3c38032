// renderer/scene/load.cpp: dispatch by extension to the scene file or the glTF loader.
#include "renderer/scene/load.h"

#include <cctype>
#include <filesystem>

#include "renderer/scene/json_reader.h"
#include "renderer/scene/mesh_import.h"
#include "renderer/scene/scene_file.h"
#include "renderer/scene/tangents.h"
#include "renderer/shading/plugin.h"
#include "renderer/util/error.h"

namespace relief {

namespace fs = std::filesystem;

void add_default_lights(Scene& scene) {
    Light sky;
    sky.type = LightType::Environment;
    sky.name = "default sky";
    sky.intensity = kDefaultSkyRadiance;
    scene.lights.push_back(sky);

    // Sunlight from above, in front and to the left of the default view (+Z), so that relief
    // casts visible shadows: 2.5 W/m^2 against the sky's 0.3 pi W/m^2 on a horizontal surface.
    // A white (0.8) diffuse surface facing the sun then leaves 0.8 (0.3 + 2.5 / pi) = 0.88,
    // below the preview's clipping, and the sky behind reads as a mid grey.
    Light sun;
    sun.type = LightType::Directional;
    sun.name = "default sun";
    sun.direction = glm::normalize(vec3(0.4f, -1.0f, -0.6f));
    sun.intensity = kDefaultSunIrradiance;
    sun.angular_diameter = glm::radians(0.53f);
    scene.lights.push_back(sun);
}

namespace {

Scene load_asset_scene(const std::string& path) {
    Scene scene;
    scene.source = path;
    scene.textures = std::make_shared<TextureStore>();
    append_asset(path, mat4(1.0f), scene);
    if (scene.cameras.empty()) {
        const RenderSettings& s = scene.settings;
        scene.cameras.push_back(make_framing_camera(scene, float(s.width) / float(s.height)));
    }
    if (scene.lights.empty()) add_default_lights(scene);
    return scene;
}

Scene load_by_extension(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    if (ext == ".json") return load_scene_file(path);
    if (is_asset_extension(ext)) {
        std::error_code ec;
        if (!fs::is_regular_file(path, ec))
            throw InputError(path +
                             (fs::exists(path, ec) ? ": not a regular file" : ": file not found"));
        return load_asset_scene(path);
    }
    throw InputError(path + ": unsupported scene file type \"" + ext +
                     "\"; expected a scene file (.json) or a mesh file (.gltf, .glb, .obj, .ply)");
}

/// Where Relief's scenes must lie, after every transform: within +-1e15 in each coordinate.
/// Numbers in the files are bounded (kMaxFileMagnitude), but transforms multiply them, and
/// Embree refuses rays whose origin lies beyond about 1.8e18 (an assertion, not an error).
constexpr float kMaxWorldCoordinate = 1e15f;

bool within_world(const vec3& p) {
    for (int c = 0; c < 3; ++c)
        if (!(std::abs(p[c]) <= kMaxWorldCoordinate)) return false;  // false for NaN too
    return true;
}

std::string format_point(const vec3& p) {
    return "(" + format_number(p.x, 6) + ", " + format_number(p.y, 6) + ", " +
           format_number(p.z, 6) + ")";
}

/// InputError naming the first vertex, camera or light that lies outside the world's bounds
/// or is not finite after the transforms of the file and the instances.
void check_world_extent(const Scene& scene) {
    const std::string bound =
        "; a scene must lie within +-1e15 in every coordinate after its transforms";
    for (const Mesh& mesh : scene.meshes)
        for (size_t i = 0; i < mesh.positions.size(); ++i)
            if (!within_world(mesh.positions[i]))
                throw InputError(scene.source + ": " + mesh.name + ": vertex " + std::to_string(i) +
                                 " lies at " + format_point(mesh.positions[i]) + bound);
    for (const Camera& c : scene.cameras)
        if (!within_world(vec3(c.camera_to_world[3])))
            throw InputError(scene.source + ": camera \"" + c.name + "\" lies at " +
                             format_point(vec3(c.camera_to_world[3])) + bound);
    for (size_t k = 0; k < scene.lights.size(); ++k) {
        const Light& l = scene.lights[k];
        const std::string name =
            "light " + std::to_string(k) + (l.name.empty() ? "" : " \"" + l.name + "\"");
        if (!within_world(l.position) || !within_world(l.edge_u) || !within_world(l.edge_v))
            throw InputError(scene.source + ": " + name + " lies at " + format_point(l.position) +
                             bound);
        if (!std::isfinite(l.intensity) || !is_finite(l.color))
            throw InputError(scene.source + ": " + name +
                             ": its intensity times its colour is not a finite number");
    }
}

}  // namespace

void prepare_tangents(Scene& scene) {
    for (Mesh& mesh : scene.meshes) {
        if (!mesh.tangents.empty() || mesh.material < 0) continue;
        const Material& material = scene.materials[size_t(mesh.material)];
        int uv_set = -1;
        for (const auto& d : material.detail)
            if (d->tangent_uv_set() >= 0) uv_set = d->tangent_uv_set();
        if (uv_set < 0) continue;
        // MikkTSpace runs in object space: undo the instance's linear part (translation does
        // not matter); a mirroring instance was re-wound, which flips MikkTSpace's sign.
        const mat3 world_to_object = glm::transpose(mesh.normal_to_world);
        std::vector<vec3> object_positions;
        object_positions.reserve(mesh.positions.size());
        for (const vec3& p : mesh.positions) object_positions.push_back(world_to_object * p);
        if (add_mikktspace_tangents(mesh, std::move(object_positions), uv_set, mesh.handedness)) {
            mesh.tangents_generated = true;
            mesh.tangent_uv_set = uv_set;
        }
    }
}

/// What every loaded scene gets after its file was read.
static void finish_loaded_scene(Scene& scene) {
    // Texture images from files (in-memory ones live in the store's private folder).
    for (size_t i = 0; i < scene.textures->size(); ++i) {
        const std::string& file = scene.textures->desc(TextureId(i)).path;
        if (std::filesystem::is_regular_file(file)) scene.inputs.push_back(file);
    }
    check_world_extent(scene);
    prepare_tangents(scene);
}

Scene load_scene(const std::string& path) {
    Scene scene = load_by_extension(path);
    scene.inputs.push_back(path);
    finish_loaded_scene(scene);
    return scene;
}

Scene load_scene_text(const std::string& text, const std::string& path) {
    Scene scene = parse_scene_file(text, path);
    finish_loaded_scene(scene);
    return scene;
}

}  // namespace relief
