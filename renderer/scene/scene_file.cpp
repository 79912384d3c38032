// renderer/scene/scene_file.cpp: the Relief scene file (docs/scene-format.md).
//
// The whole file is validated before anything is thrown: every element is read through an
// ObjectReader that reports wrong types, ranges and unknown keys with the JSON path, plugin
// parameters are validated by create_plugin against each plugin's schema, and problems inside
// referenced glTF files are re-reported under the object that references them.
#include "renderer/scene/scene_file.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <map>
#include <optional>
#include <sstream>
#include <tuple>

#include "renderer/scene/detail_mode.h"
#include "renderer/scene/gltf_loader.h"
#include "renderer/scene/json_reader.h"
#include "renderer/scene/mesh_import.h"
#include "renderer/scene/mesh_reference.h"
#include "renderer/scene/shapes.h"
#include "renderer/shading/plugin.h"
#include "renderer/shading/plugin_library.h"
#include "renderer/util/data_path.h"

namespace relief {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

/// Scene files larger than this are refused before reading (they are hand-written text).
constexpr std::uintmax_t kMaxSceneFileBytes = 64u << 20;
constexpr int kMaxImageSize = 16384;

const std::vector<std::string> kShapes = {"plane", "cube", "sphere", "cylinder"};
const std::vector<std::string> kLightTypes = {"sun", "point", "spot", "rect", "environment"};

/// Indents the continuation lines of a nested message so they read as part of one item.
std::string indent_nested(const std::string& message) {
    std::string out;
    for (char c : message) {
        out += c;
        if (c == '\n') out += "  ";
    }
    return out;
}

std::string lower_extension(const fs::path& p) {
    std::string ext = p.extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    return ext;
}

/// A number meaning every component, or an array of `n` numbers, each within `range`, into
/// out[0..n); `form` names the array in messages ("[x, y, z]"). Wrong components keep their
/// value.
void read_uniform_or_components(JsonContext& ctx, const json& v, const std::string& path,
                                const Range& range, const char* form, int n, float* out) {
    double x = 0.0;
    if (v.is_number()) {
        if (read_number(ctx, v, path, range, x)) std::fill(out, out + n, float(x));
    } else if (v.is_array() && v.size() == size_t(n)) {
        for (int k = 0; k < n; ++k)
            if (read_number(ctx, v[size_t(k)], join_path(path, size_t(k)), range, x))
                out[k] = float(x);
    } else {
        ctx.error(path, std::string("expected a number or ") + form + ", got " + describe_json(v));
    }
}

class SceneFileLoader {
  public:
    SceneFileLoader(JsonContext& ctx, Scene& scene, std::string base_dir)
        : m_ctx(ctx), m_scene(scene), m_base_dir(std::move(base_dir)) {}

    void load(const json& root);

  private:
    void read_render(const json& v);
    void read_materials(const json& v);
    std::shared_ptr<Plugin> read_plugin(const json& v, const std::string& path, PluginKind kind,
                                        std::vector<UvRead>& uv_reads);
    bool check_uv_sets(const Mesh& mesh, int material, const std::string& path,
                       const std::string& what);
    /// Checks every object and queues its build in m_builds; nothing is loaded yet.
    void read_objects(const json& v);
    /// Builds the queued objects in order: the mesh files are loaded here.
    void build_objects();
    /// The mesh of a shape object, to be appended by its build.
    std::function<void()> read_shape(ObjectReader& r, const std::optional<mat4>& transform);
    /// Checks a mesh file object's keys and file (`key`: "gltf", glTF only, or "mesh", any of
    /// append_asset's kinds); its build loads the file.
    std::function<void()> read_asset(ObjectReader& r, const std::optional<mat4>& transform,
                                     const std::string& key);
    /// A mesh file object's build: appends the file's meshes and applies its material choices.
    void import_asset(const std::string& gpath, const std::string& file,
                      const std::string& resolved, const mat4& transform, int every,
                      const std::string& every_path,
                      const std::vector<std::tuple<std::string, std::string, int>>& overrides);
    std::optional<mat4> read_placement(ObjectReader& r);
    std::optional<mat3> read_rotation(const json& v, const std::string& path);
    void read_cameras(const json& v);
    /// "plugins": plugin libraries to load, relative to the scene file.
    void read_plugins(const json& v);
    void read_lights(const json& v);
    bool read_light(ObjectReader& r, Light& light);
    void read_environment(ObjectReader& r, Light& light);
    void check_render_camera();
    int material_ref(const json* v, const std::string& path);
    /// An object's `reference`: the high-poly glTF that stands for its meshes in compare.
    /// Checked now; the returned build loads it for the meshes from `first_mesh` on.
    std::function<void(size_t first_mesh)> read_reference(const json& v, const std::string& path,
                                                          const std::optional<mat4>& transform);
    std::string resolve(const std::string& file) const;
    bool check_file(const std::string& resolved, const std::string& path);

    JsonContext& m_ctx;
    Scene& m_scene;
    std::string m_base_dir;
    std::map<std::string, int> m_material_index;
    std::optional<json> m_render_camera;  ///< render.camera, checked once cameras exist
    std::string m_render_camera_path;
    bool m_has_environment = false;
    std::vector<std::function<void()>> m_builds;  ///< one per object, in the file's order
    bool m_objects_built = false;                 ///< false when their checks failed
};

void SceneFileLoader::load(const json& root) {
    ObjectReader top(m_ctx, root, "");
    if (!top.ok()) return;
    // "$schema": the JSON Schema an editor checks the file against (relief schema); ignored.
    if (const json* v = top.find("$schema"); v && !v->is_string())
        m_ctx.error("$schema", "expected the schema's file name or URL, got " + describe_json(*v));
    if (const json* v = top.find("version")) {
        long long version = 0;
        if (read_integer(m_ctx, *v, "version", Range::any(), version) && version != 1)
            m_ctx.error("version", "unsupported version " + std::to_string(version) +
                                       "; this Relief reads version 1");
    }
    // Plugin libraries first: the materials may use their plugins.
    if (const json* v = top.find("plugins")) read_plugins(*v);
    // Render settings first (the framing camera needs the aspect ratio), materials before
    // the objects that use them, objects before the cameras that refer to glTF cameras.
    if (const json* v = top.find("render")) read_render(*v);
    if (const json* v = top.find("materials")) read_materials(*v);
    if (const json* v = top.find("objects")) read_objects(*v);
    // The glTF files are loaded only when every object checked out: a scene with thousands
    // of objects lists its problems at once, before seconds of loading.
    if (m_ctx.problems().empty()) build_objects();
    if (const json* v = top.find("cameras")) read_cameras(*v);
    if (const json* v = top.find("lights")) read_lights(*v);
    top.finish();
    check_render_camera();
    if (m_scene.cameras.empty()) {
        const RenderSettings& s = m_scene.settings;
        m_scene.cameras.push_back(make_framing_camera(m_scene, float(s.width) / float(s.height)));
    }
}

void SceneFileLoader::read_plugins(const json& v) {
    if (!v.is_array()) {
        m_ctx.error("plugins",
                    "expected an array of plugin library files, got " + describe_json(v));
        return;
    }
    for (size_t i = 0; i < v.size(); ++i) {
        const std::string path = join_path("plugins", i);
        if (!v[i].is_string()) {
            m_ctx.error(path,
                        "expected a plugin library file (a string), got " + describe_json(v[i]));
            continue;
        }
        const std::string resolved = resolve(v[i].get<std::string>());
        try {
            load_plugin_library(resolved);
            m_scene.inputs.push_back(resolved);
        } catch (const InputError& e) {
            m_ctx.error(path, e.what());
        }
    }
}

void SceneFileLoader::read_render(const json& v) {
    ObjectReader r(m_ctx, v, "render");
    RenderSettings& s = m_scene.settings;
    s.width = r.get_int("width", s.width, Range::closed(1, kMaxImageSize));
    s.height = r.get_int("height", s.height, Range::closed(1, kMaxImageSize));
    s.spp = r.get_int("spp", s.spp, Range::closed(1, 1 << 20));
    if (const json* seed = r.find("seed")) {
        long long x = 0;
        if (read_integer(m_ctx, *seed, r.path_of("seed"), Range::closed(0, 4294967295.0), x))
            s.seed = uint32_t(x);
    }
    s.max_depth = r.get_int("max_depth", s.max_depth, Range::closed(0, 1024));  // as --max-depth
    s.rr_depth = r.get_int("rr_depth", s.rr_depth, Range::closed(0, 1024));
    const std::string integrator =
        r.get_enum("integrator", "path", {"path", "raster", "aov"}, "integrator");
    s.integrator = integrator == "raster" ? IntegratorKind::Raster
                   : integrator == "aov"  ? IntegratorKind::Aov
                                          : IntegratorKind::Path;
    const std::string default_filter = s.filter == FilterKind::Box ? "box" : "gaussian";
    s.filter = r.get_enum("filter", default_filter, {"box", "gaussian"}, "filter") == "box"
                   ? FilterKind::Box
                   : FilterKind::Gaussian;
    s.filter_radius = r.get_float("filter_radius", s.filter_radius, Range::open_closed(0, 16));
    s.sobol = r.get_enum("sampler", s.sobol ? "sobol" : "independent", {"sobol", "independent"},
                         "sampler") == "sobol";
    s.exposure = r.get_float("exposure", s.exposure, Range::closed(-64, 64));
    s.half_float = r.get_bool("half", s.half_float);
    // A detail mode, or a variant with its fixes ("normal+chiang"), as --detail takes.
    const std::string detail = r.get_string("detail", s.detail);
    if (detail != s.detail) {
        try {
            const std::string mode = parse_detail_variant(detail).mode;
            const auto& modes = detail_modes();
            if (std::find(modes.begin(), modes.end(), mode) == modes.end())
                throw InputError("unknown detail mode \"" + mode + "\"; expected one of " +
                                 join_names(modes) + ", optionally MODE+FIX...");
            s.detail = detail;
        } catch (const InputError& e) {
            m_ctx.error(r.path_of("detail"), e.what());
        }
    }
    parse_normal_policy(r.get_enum("normal_policy", normal_policy_name(s.normal_policy),
                                   normal_policy_names(), "normal policy"),
                        s.normal_policy);
    parse_texture_filter(r.get_enum("texture_filter", texture_filter_name(s.texture_filter),
                                    texture_filter_names(), "texture filter"),
                         s.texture_filter);
    parse_background(
        r.get_enum("background", background_name(s.background), background_names(), "background"),
        s.background);
    if (const json* cam = r.find("camera")) {
        if (cam->is_string() || cam->is_number_integer()) {
            m_render_camera = *cam;
            m_render_camera_path = r.path_of("camera");
        } else {
            m_ctx.error(r.path_of("camera"),
                        "expected a camera name or index, got " + describe_json(*cam));
        }
    }
    r.finish();
}

void SceneFileLoader::check_render_camera() {
    if (!m_render_camera) return;
    const json& cam = *m_render_camera;
    const auto& cameras = m_scene.cameras;
    if (cam.is_string()) {
        const std::string name = cam.get<std::string>();
        // "framing" is the automatic camera that frames the scene, available in every scene.
        if (name == "framing") {
            m_scene.settings.camera = name;
            return;
        }
        std::vector<std::string> names;
        for (const Camera& c : cameras) names.push_back(c.name);
        if (std::find(names.begin(), names.end(), name) == names.end()) {
            m_ctx.error(m_render_camera_path, "no camera named \"" + name + "\"; the cameras are " +
                                                  join_names(names) +
                                                  " (and \"framing\", the automatic one)");
            return;
        }
        m_scene.settings.camera = name;
        return;
    }
    long long index = 0;
    const double count = double(cameras.size());
    if (cameras.empty()) {
        m_ctx.error(m_render_camera_path, "the scene has no cameras to choose from");
    } else if (read_integer(m_ctx, cam, m_render_camera_path, Range::closed_open(0, count),
                            index)) {
        m_scene.settings.camera = std::to_string(index);
    }
}

void SceneFileLoader::read_materials(const json& v) {
    if (!v.is_object()) {
        m_ctx.error("materials", "expected an object of named materials, got " + describe_json(v));
        return;
    }
    for (const auto& [name, value] : v.items()) {
        const std::string path = key_path("materials", name);
        Material m;
        m.name = name;
        // The name is registered even when the material has errors, so that objects using it
        // are not reported a second time as referring to an unknown material.
        m_material_index[name] = int(m_scene.materials.size());
        ObjectReader r(m_ctx, value, path);
        if (name.empty()) m_ctx.error(path, "a material name must not be empty");
        if (const json* bsdf = r.require("bsdf")) {
            m.bsdf = std::dynamic_pointer_cast<const BsdfPlugin>(
                read_plugin(*bsdf, r.path_of("bsdf"), PluginKind::Bsdf, m.uv_reads));
        }
        if (const json* detail = r.find("detail")) {
            const std::string dpath = r.path_of("detail");
            if (!detail->is_array()) {
                m_ctx.error(dpath,
                            "expected an array of detail plugins, got " + describe_json(*detail));
            } else {
                for (size_t i = 0; i < detail->size(); ++i) {
                    auto d = std::dynamic_pointer_cast<const DetailPlugin>(read_plugin(
                        (*detail)[i], join_path(dpath, i), PluginKind::Detail, m.uv_reads));
                    if (d) m.detail.push_back(d);
                }
                // Point-moving techniques (parallax, POM) first: the maps after them are read
                // at the uv they move to.
                std::stable_partition(m.detail.begin(), m.detail.end(),
                                      [](const auto& d) { return d->moves_point(); });
            }
        }
        m.double_sided = r.get_bool("double_sided", false);
        const std::string alpha =
            r.get_enum("alpha_mode", "opaque", {"opaque", "mask", "blend"}, "alpha mode");
        m.alpha_mode = alpha == "mask"    ? AlphaMode::Mask
                       : alpha == "blend" ? AlphaMode::Blend
                                          : AlphaMode::Opaque;
        m.alpha_cutoff = r.get_float("alpha_cutoff", m.alpha_cutoff, Range::closed(0, 1));
        r.finish();
        m_scene.materials.push_back(std::move(m));
    }
}

std::shared_ptr<Plugin> SceneFileLoader::read_plugin(const json& v, const std::string& path,
                                                     PluginKind kind,
                                                     std::vector<UvRead>& uv_reads) {
    if (!v.is_object()) {
        m_ctx.error(path, "expected an object {\"type\": plugin name, parameters...}, got " +
                              describe_json(v));
        return nullptr;
    }
    const auto type = v.find("type");
    if (type == v.end()) {
        m_ctx.error(join_path(path, "type"), "required key is missing (the plugin name)");
        return nullptr;
    }
    std::string name;
    if (!read_string(m_ctx, *type, join_path(path, "type"), name)) return nullptr;
    json params = v;
    params.erase("type");
    params.erase("comment");
    ProblemList local;
    auto plugin = create_plugin(name, kind, params, m_ctx.file(), path, m_base_dir,
                                *m_scene.textures, local, &uv_reads);
    m_ctx.absorb(local);
    return plugin;
}

bool SceneFileLoader::check_uv_sets(const Mesh& mesh, int material, const std::string& path,
                                    const std::string& what) {
    if (material < 0) return true;
    const Material& m = m_scene.materials[size_t(material)];
    size_t sets = 0;  // the mesh's sets are 0 .. sets - 1
    while (sets < mesh.uvs.size() && !mesh.uvs[sets].empty()) ++sets;
    for (const UvRead& read : m.uv_reads) {
        if (size_t(read.set) < sets) continue;
        m_ctx.error(path, "material \"" + m.name + "\" reads uv set " + std::to_string(read.set) +
                              " (" + read.path + "), but " + what +
                              (sets == 0   ? " has no uv set"
                               : sets == 1 ? " has uv set 0 only"
                                           : " has uv sets 0 to " + std::to_string(sets - 1)));
        return false;  // one problem per mesh and material
    }
    return true;
}

int SceneFileLoader::material_ref(const json* v, const std::string& path) {
    std::string name;
    if (!v || !read_string(m_ctx, *v, path, name)) return -1;
    const auto it = m_material_index.find(name);
    if (it != m_material_index.end()) return it->second;
    std::vector<std::string> names;
    for (const auto& [n, index] : m_material_index) names.push_back(n);
    std::string msg = "unknown material \"" + name + "\"; the scene defines " + join_names(names);
    const std::string guess = closest_name(name, names);
    if (!guess.empty()) msg += " (did you mean \"" + guess + "\"?)";
    m_ctx.error(path, msg);
    return -1;
}

std::string SceneFileLoader::resolve(const std::string& file) const {
    fs::path p(expand_data_path(file));
    if (p.is_relative() && !m_base_dir.empty()) p = fs::path(m_base_dir) / p;
    return p.lexically_normal().string();
}

bool SceneFileLoader::check_file(const std::string& resolved, const std::string& path) {
    std::error_code ec;
    const fs::file_status st = fs::status(resolved, ec);
    if (ec || !fs::exists(st)) {
        m_ctx.error(path, "file not found: " + resolved);
        return false;
    }
    if (!fs::is_regular_file(st)) {
        m_ctx.error(path, "not a regular file: " + resolved);
        return false;
    }
    return true;
}

void SceneFileLoader::read_objects(const json& v) {
    if (!v.is_array()) {
        m_ctx.error("objects", "expected an array of objects, got " + describe_json(v));
        return;
    }
    for (size_t i = 0; i < v.size(); ++i) {
        ObjectReader r(m_ctx, v[i], join_path("objects", i));
        if (!r.ok()) continue;
        std::vector<const char*> kinds;
        for (const char* k : {"shape", "gltf", "mesh"})
            if (r.has(k)) kinds.push_back(k);
        const std::optional<mat4> transform = read_placement(r);
        std::function<void()> geometry;
        if (kinds.size() > 1) {
            m_ctx.error(r.path(), std::string("has both \"") + kinds[0] + "\" and \"" + kinds[1] +
                                      "\"; an object is one of \"shape\", \"gltf\" or \"mesh\"");
            r.skip_unknown_keys();
        } else if (kinds.empty()) {
            m_ctx.error(r.path(), "needs \"shape\" (one of " + join_names(kShapes) +
                                      "), \"gltf\" (a .gltf/.glb file) or \"mesh\" (" +
                                      kAssetKinds + ")");
            r.skip_unknown_keys();
        } else if (kinds[0] == std::string("shape")) {
            geometry = read_shape(r, transform);
        } else {
            geometry = read_asset(r, transform, kinds[0]);
        }
        std::function<void(size_t)> reference;
        if (const json* ref = r.find("reference"))
            reference = read_reference(*ref, r.path_of("reference"), transform);
        r.finish();
        m_builds.push_back([this, geometry, reference] {
            const size_t first_mesh = m_scene.meshes.size();
            if (geometry) geometry();
            if (reference) reference(first_mesh);
        });
    }
}

void SceneFileLoader::build_objects() {
    for (const std::function<void()>& build : m_builds) build();
    m_builds.clear();
    m_objects_built = true;
}

std::function<void(size_t)> SceneFileLoader::read_reference(const json& v, const std::string& path,
                                                            const std::optional<mat4>& transform) {
    std::string file;
    if (!read_string(m_ctx, v, path, file)) return {};
    const std::string resolved = resolve(file);
    const std::string ext = lower_extension(resolved);
    if (!is_asset_extension(ext)) {
        m_ctx.error(path, std::string("expected the high-poly mesh as ") + kAssetKinds +
                              ", got \"" + file + "\"");
        return {};
    }
    if (!check_file(resolved, path)) return {};
    const mat4 m = transform.value_or(mat4(1.0f));
    return [this, path, resolved, m](size_t first_mesh) {
        if (m_scene.meshes.size() == first_mesh) return;  // the object itself failed to load
        std::vector<uint32_t> replaces;
        for (size_t i = first_mesh; i < m_scene.meshes.size(); ++i) replaces.push_back(uint32_t(i));
        try {
            add_mesh_reference(m_scene, resolved, m, replaces);
        } catch (const InputError& e) {
            m_ctx.error(path, indent_nested(e.what()));
        } catch (const std::exception& e) {
            m_ctx.error(path, "cannot load " + resolved + ": " + e.what());
        }
    };
}

std::optional<mat4> SceneFileLoader::read_placement(ObjectReader& r) {
    const json* t = r.find("transform");
    const json* m = r.find("matrix");
    if (t && m) {
        m_ctx.error(r.path_of("matrix"), "give either \"transform\" or \"matrix\", not both");
        return std::nullopt;
    }
    mat4 result(1.0f);
    std::string where;
    if (m) {
        where = r.path_of("matrix");
        if (!m->is_array() || m->size() != 16) {
            m_ctx.error(
                where, "expected 16 numbers (a column-major 4x4 matrix), got " + describe_json(*m));
            return std::nullopt;
        }
        bool ok = true;
        for (size_t k = 0; k < 16; ++k) {
            double x = 0.0;
            if (read_number(m_ctx, (*m)[k], join_path(where, k), Range::any(), x))
                result[int(k / 4)][int(k % 4)] = float(x);
            else
                ok = false;
        }
        if (!ok) return std::nullopt;
        if (result[0][3] != 0.0f || result[1][3] != 0.0f || result[2][3] != 0.0f ||
            result[3][3] != 1.0f) {
            m_ctx.error(where,
                        "must be affine: elements 3, 7, 11 and 15 (the last row) must be "
                        "0, 0, 0, 1");
            return std::nullopt;
        }
    } else if (t) {
        where = r.path_of("transform");
        ObjectReader tr(m_ctx, *t, where);
        if (!tr.ok()) return std::nullopt;
        const vec3 translate = tr.get_vec3("translate", vec3(0.0f));
        mat3 rotate(1.0f);
        if (const json* rv = tr.find("rotate")) {
            const std::optional<mat3> rot = read_rotation(*rv, tr.path_of("rotate"));
            if (rot) rotate = *rot;
        }
        vec3 scale(1.0f);
        if (const json* sv = tr.find("scale")) {
            const std::string spath = tr.path_of("scale");
            read_uniform_or_components(m_ctx, *sv, spath, Range::any(), "[x, y, z]", 3,
                                       glm::value_ptr(scale));
            if (scale.x == 0.0f || scale.y == 0.0f || scale.z == 0.0f)
                m_ctx.error(spath, "must not be zero (the object would be flattened)");
        }
        tr.finish();
        result =
            glm::translate(mat4(1.0f), translate) * mat4(rotate) * glm::scale(mat4(1.0f), scale);
    } else {
        return std::nullopt;
    }
    const float det = glm::determinant(mat3(result));
    if (!(std::isfinite(det) && std::abs(det) > 1e-12f)) {
        m_ctx.error(where, "is singular (determinant " + format_number(det) + ")");
        return std::nullopt;
    }
    return result;
}

std::optional<mat3> SceneFileLoader::read_rotation(const json& v, const std::string& path) {
    if (v.is_array()) {
        // Euler angles in degrees about the fixed world axes, applied X first, then Y, then Z.
        vec3 deg(0.0f);
        if (!read_vec3(m_ctx, v, path, Range::any(), deg)) return std::nullopt;
        const mat4 rx = glm::rotate(mat4(1.0f), glm::radians(deg.x), vec3(1, 0, 0));
        const mat4 ry = glm::rotate(mat4(1.0f), glm::radians(deg.y), vec3(0, 1, 0));
        const mat4 rz = glm::rotate(mat4(1.0f), glm::radians(deg.z), vec3(0, 0, 1));
        return mat3(rz * ry * rx);
    }
    ObjectReader r(m_ctx, v, path);
    if (!r.ok()) return std::nullopt;
    const json* axis_json = r.require("axis");
    const json* angle_json = r.require("angle");
    vec3 axis(0.0f);
    double angle = 0.0;
    const bool ok =
        axis_json && read_vec3(m_ctx, *axis_json, r.path_of("axis"), Range::any(), axis) &&
        angle_json && read_number(m_ctx, *angle_json, r.path_of("angle"), Range::any(), angle);
    r.finish();
    if (!ok) return std::nullopt;
    if (!(glm::length(axis) > 0.0f)) {
        m_ctx.error(r.path_of("axis"), "must not be the zero vector");
        return std::nullopt;
    }
    return mat3(glm::rotate(mat4(1.0f), glm::radians(float(angle)), glm::normalize(axis)));
}

std::function<void()> SceneFileLoader::read_shape(ObjectReader& r,
                                                  const std::optional<mat4>& transform) {
    std::string shape;
    if (!read_enum(m_ctx, *r.find("shape"), r.path_of("shape"), kShapes, "shape", shape)) {
        r.skip_unknown_keys();
        return {};
    }
    const Range positive = Range::above(0.0);
    const Range resolution_range =
        Range::closed(shape == "plane" || shape == "cube" ? 1 : 3, kMaxShapeResolution);
    const int default_resolution = shape == "plane" || shape == "cube" ? 1 : 64;
    const int resolution = r.get_int("resolution", default_resolution, resolution_range);
    Mesh mesh;
    if (shape == "plane") {
        mesh = make_plane(r.get_float("size", 2.0f, positive), resolution);
    } else if (shape == "cube") {
        mesh = make_cube(r.get_float("size", 2.0f, positive), resolution);
    } else if (shape == "sphere") {
        mesh = make_uv_sphere(r.get_float("radius", 1.0f, positive), resolution);
    } else {
        const float radius = r.get_float("radius", 1.0f, positive);
        mesh = make_cylinder(radius, r.get_float("height", 2.0f, positive), resolution);
    }
    mesh.name = r.get_string("name", r.path() + " (" + shape + ")");
    vec2 uv_scale(1.0f);
    if (const json* uv = r.find("uv_scale"))
        read_uniform_or_components(m_ctx, *uv, r.path_of("uv_scale"), Range::above(0.0), "[u, v]",
                                   2, glm::value_ptr(uv_scale));
    for (vec2& uv : mesh.uvs[0]) uv *= uv_scale;
    mesh.material = material_ref(r.require("material"), r.path_of("material"));
    check_uv_sets(mesh, mesh.material, r.path_of("material"), "the " + shape);
    if (transform) transform_mesh(mesh, *transform);
    auto built = std::make_shared<Mesh>(std::move(mesh));
    return [this, built] { m_scene.meshes.push_back(std::move(*built)); };
}

std::function<void()> SceneFileLoader::read_asset(ObjectReader& r,
                                                  const std::optional<mat4>& transform,
                                                  const std::string& key) {
    std::string file;
    const std::string gpath = r.path_of(key);
    // Overrides are checked against the scene's materials even when the import fails.
    std::vector<std::tuple<std::string, std::string, int>> overrides;  // gltf name, path, index
    if (const json* o = r.find("materials")) {
        const std::string opath = r.path_of("materials");
        if (!o->is_object()) {
            m_ctx.error(opath,
                        "expected an object {\"glTF material name\": \"scene material\"}, "
                        "got " +
                            describe_json(*o));
        } else {
            for (const auto& [gltf_name, target] : o->items()) {
                const std::string p = key_path(opath, gltf_name);
                overrides.emplace_back(gltf_name, p, material_ref(&target, p));
            }
        }
    }
    int every = -1;  // "material": one scene material for every primitive of the file
    if (const json* m = r.find("material")) {
        if (r.find("materials"))
            m_ctx.error(r.path_of("material"),
                        "give either \"material\" (for the whole file) or \"materials\" "
                        "(by glTF material name), not both");
        else
            every = material_ref(m, r.path_of("material"));
    }
    if (!read_string(m_ctx, *r.find(key), gpath, file)) return {};
    const std::string resolved = resolve(file);
    const std::string ext = lower_extension(resolved);
    if (key == "gltf" && ext != ".gltf" && ext != ".glb") {
        m_ctx.error(gpath,
                    "expected a .gltf or .glb file, got \"" + file + "\"" +
                        (is_asset_extension(ext) ? "; give other mesh files as \"mesh\"" : ""));
        return {};
    }
    if (!is_asset_extension(ext)) {
        m_ctx.error(gpath, std::string("expected ") + kAssetKinds + ", got \"" + file + "\"");
        return {};
    }
    if (!check_file(resolved, gpath)) return {};
    const std::string every_path = r.path_of("material");
    const mat4 m = transform.value_or(mat4(1.0f));
    return [this, gpath, file, resolved, m, every, every_path, overrides] {
        import_asset(gpath, file, resolved, m, every, every_path, overrides);
    };
}

void SceneFileLoader::import_asset(
    const std::string& gpath, const std::string& file, const std::string& resolved,
    const mat4& transform, int every, const std::string& every_path,
    const std::vector<std::tuple<std::string, std::string, int>>& overrides) {
    AssetImport import;
    try {
        import = append_asset(resolved, transform, m_scene);
    } catch (const InputError& e) {
        m_ctx.error(gpath, indent_nested(e.what()));
        return;
    } catch (const std::exception& e) {
        m_ctx.error(gpath, "cannot load " + resolved + ": " + e.what());
        return;
    }
    if (every >= 0) {
        bool reported = false;
        for (size_t k = 0; k < import.mesh_count; ++k) {
            Mesh& mesh = m_scene.meshes[import.first_mesh + k];
            mesh.material = every;
            if (!reported)
                reported = !check_uv_sets(mesh, every, every_path,
                                          "mesh \"" + mesh.name + "\" of " + file);
        }
    }
    std::vector<std::string> names;
    for (size_t k = 0; k < import.material_count; ++k) {
        const std::string& n = m_scene.materials[import.first_material + k].name;
        if (std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
    }
    for (const auto& [gltf_name, path, target] : overrides) {
        if (std::find(names.begin(), names.end(), gltf_name) == names.end()) {
            std::string msg = "no material \"" + gltf_name + "\" in " + file;
            msg += names.empty() ? "; it has no materials" : "; it has " + join_names(names);
            const std::string guess = closest_name(gltf_name, names);
            if (!guess.empty()) msg += " (did you mean \"" + guess + "\"?)";
            m_ctx.error(path, msg);
            continue;
        }
        if (target < 0) continue;
        const size_t first = import.first_material, end = first + import.material_count;
        bool reported = false;
        for (size_t k = 0; k < import.mesh_count; ++k) {
            Mesh& mesh = m_scene.meshes[import.first_mesh + k];
            const size_t m = size_t(mesh.material);
            if (mesh.material >= 0 && m >= first && m < end &&
                m_scene.materials[m].name == gltf_name) {
                mesh.material = target;
                // The first mesh that lacks a set the material reads is reported.
                if (!reported)
                    reported =
                        !check_uv_sets(mesh, target, path, "mesh \"" + mesh.name + "\" of " + file);
            }
        }
    }
}

void SceneFileLoader::read_cameras(const json& v) {
    if (!v.is_array()) {
        m_ctx.error("cameras", "expected an array of cameras, got " + describe_json(v));
        return;
    }
    // The listed cameras replace those imported from glTF files; "gltf_camera" picks one.
    const std::vector<Camera> imported = std::move(m_scene.cameras);
    m_scene.cameras.clear();
    std::vector<std::string> names;
    for (size_t i = 0; i < v.size(); ++i) {
        ObjectReader r(m_ctx, v[i], join_path("cameras", i));
        if (!r.ok()) continue;
        Camera cam;
        bool ok = true;
        if (const json* g = r.find("gltf_camera")) {
            std::string wanted;
            ok = read_string(m_ctx, *g, r.path_of("gltf_camera"), wanted);
            const auto it = std::find_if(imported.begin(), imported.end(),
                                         [&](const Camera& c) { return c.name == wanted; });
            // Without the glTF objects (their checks failed) there is nothing to look up.
            if (ok && it == imported.end() && !m_objects_built) ok = false;
            if (ok && it == imported.end()) {
                std::vector<std::string> available;
                for (const Camera& c : imported) available.push_back(c.name);
                m_ctx.error(r.path_of("gltf_camera"),
                            "no glTF camera named \"" + wanted + "\"; " +
                                (available.empty() ? "the glTF objects have no cameras"
                                                   : "they have " + join_names(available)));
                ok = false;
            }
            if (ok) cam = *it;
            cam.name = r.get_string("name", cam.name);
        } else {
            const json* pos = r.require("position");
            const json* at = r.require("look_at");
            vec3 eye(0.0f), target(0.0f);
            ok = pos && read_vec3(m_ctx, *pos, r.path_of("position"), Range::any(), eye);
            ok = at && read_vec3(m_ctx, *at, r.path_of("look_at"), Range::any(), target) && ok;
            const vec3 up = r.get_vec3("up", vec3(0, 1, 0));
            cam.yfov = glm::radians(r.get_float("fov", 40.0f, Range::open(0, 180)));
            cam.name = r.get_string("name", "camera" + std::to_string(i));
            const vec3 forward = target - eye;
            if (ok && !(glm::length(forward) > 0.0f)) {
                m_ctx.error(r.path_of("look_at"), "must differ from position");
                ok = false;
            } else if (ok && !(glm::length(glm::cross(glm::normalize(forward), up)) > 1e-6f)) {
                m_ctx.error(r.path_of("up"), "must not be parallel to the viewing direction");
                ok = false;
            }
            if (ok) {
                cam.camera_to_world = glm::inverse(glm::lookAt(eye, target, up));
                cam.focus_distance = glm::length(forward);
            }
        }
        if (ok && std::find(names.begin(), names.end(), cam.name) != names.end())
            m_ctx.error(r.path_of("name"), "another camera is already named \"" + cam.name + "\"");
        // --camera takes a name, an index or "framing": a camera named "0" or "framing" would
        // make `--camera 0` or `--camera framing` mean two cameras.
        const bool numeric =
            !cam.name.empty() && cam.name.find_first_not_of("0123456789") == std::string::npos;
        if (ok && (numeric || cam.name == "framing"))
            m_ctx.error(r.path_of("name"),
                        "\"" + cam.name + "\" is reserved: --camera reads " +
                            (numeric ? "a number as a camera's index"
                                     : "\"framing\" as the automatic framing camera") +
                            "; choose another name");
        names.push_back(cam.name);
        r.finish();
        if (ok) m_scene.cameras.push_back(cam);
    }
}

void SceneFileLoader::read_lights(const json& v) {
    if (!v.is_array()) {
        m_ctx.error("lights", "expected an array of lights, got " + describe_json(v));
        return;
    }
    for (size_t i = 0; i < v.size(); ++i) {
        ObjectReader r(m_ctx, v[i], join_path("lights", i));
        if (!r.ok()) continue;
        Light light;
        const bool ok = read_light(r, light);
        r.finish();
        if (ok) m_scene.lights.push_back(light);
    }
}

bool SceneFileLoader::read_light(ObjectReader& r, Light& light) {
    const json* type_json = r.require("type");
    std::string type;
    if (!type_json ||
        !read_enum(m_ctx, *type_json, r.path_of("type"), kLightTypes, "light type", type)) {
        r.skip_unknown_keys();
        return false;
    }
    light.name = r.get_string("name", r.path());
    light.color = r.get_color("color", Color(1.0f));
    auto unit_direction = [&](const std::string& key) {
        vec3 d(0.0f, -1.0f, 0.0f);
        const json* dj = r.require(key);
        if (!dj || !read_vec3(m_ctx, *dj, r.path_of(key), Range::any(), d)) return d;
        if (!(glm::length(d) > 0.0f)) {
            m_ctx.error(r.path_of(key), "must not be the zero vector");
            return vec3(0.0f, -1.0f, 0.0f);
        }
        return glm::normalize(d);
    };
    auto position = [&]() {
        vec3 p(0.0f);
        const json* pj = r.require("position");
        if (pj) read_vec3(m_ctx, *pj, r.path_of("position"), Range::any(), p);
        return p;
    };
    const Range non_negative = Range::at_least(0.0);
    if (type == "sun") {
        light.type = LightType::Directional;
        light.direction = unit_direction("direction");
        light.intensity = r.get_float("irradiance", 1.0f, non_negative);
        light.angular_diameter =
            glm::radians(r.get_float("angular_diameter", 0.53f, Range::closed_open(0, 90)));
    } else if (type == "point") {
        light.type = LightType::Point;
        light.position = position();
        light.intensity = r.get_float("intensity", 1.0f, non_negative);
    } else if (type == "spot") {
        light.type = LightType::Spot;
        light.position = position();
        light.direction = unit_direction("direction");
        light.intensity = r.get_float("intensity", 1.0f, non_negative);
        const float inner = r.get_float("inner_cone", 0.0f, Range::closed_open(0, 90));
        const float outer = r.get_float("outer_cone", 45.0f, Range::open_closed(0, 90));
        if (inner >= outer)
            m_ctx.error(r.path_of("inner_cone"), "must be < outer_cone (" + format_number(outer) +
                                                     "), got " + format_number(inner));
        light.inner_cone = glm::radians(inner);
        light.outer_cone = glm::radians(outer);
    } else if (type == "rect") {
        light.type = LightType::Rect;
        light.position = position();
        light.edge_u = r.get_vec3("u", light.edge_u);
        light.edge_v = r.get_vec3("v", light.edge_v);
        light.intensity = r.get_float("radiance", 1.0f, non_negative);
        light.two_sided = r.get_bool("two_sided", false);
        if (!(glm::length(glm::cross(light.edge_u, light.edge_v)) > 0.0f))
            m_ctx.error(r.path_of("v"), "u and v are parallel or zero: the rectangle has no area");
    } else {
        read_environment(r, light);
    }
    return true;
}

void SceneFileLoader::read_environment(ObjectReader& r, Light& light) {
    light.type = LightType::Environment;
    if (m_has_environment)
        m_ctx.error(r.path_of("type"), "a scene has at most one environment light");
    m_has_environment = true;
    const float intensity = r.get_float("intensity", 1.0f, Range::at_least(0.0));
    const float rotation = r.get_float("rotation", 0.0f, Range::any());
    // The map turns by +rotation about +Y; env_rotation maps world directions into it.
    light.env_rotation =
        mat3(glm::rotate(mat4(1.0f), glm::radians(-rotation), vec3(0.0f, 1.0f, 0.0f)));
    const json* file_json = r.find("file");
    if (const json* sky = r.find("sky")) {
        // A procedural sky over a ground with a sharp horizon, made into a lat-long map (the
        // clear horizon that normal-mapping tests look at).
        light.intensity = intensity;
        if (file_json || r.has("radiance"))
            m_ctx.error(r.path_of("sky"), "give one of \"radiance\", \"file\" or \"sky\"");
        ObjectReader sr(m_ctx, *sky, r.path_of("sky"));
        if (!sr.ok()) return;
        const Color zenith = sr.get_color("zenith", Color(0.25f, 0.45f, 0.9f));
        const Color horizon = sr.get_color("horizon", Color(0.85f, 0.9f, 1.0f));
        const Color ground = sr.get_color("ground", Color(0.3f, 0.22f, 0.15f));
        sr.finish();
        const int width = 1024, height = 512;
        std::vector<float> rgb(size_t(width) * height * 3);
        for (int y = 0; y < height; ++y) {
            const float up = std::cos(kPi * (float(y) + 0.5f) / float(height));
            const Color c = up > 0.0f ? glm::mix(horizon, zenith, std::sqrt(up)) : ground;
            for (int x = 0; x < width; ++x)
                for (int k = 0; k < 3; ++k) rgb[(size_t(y) * width + x) * 3 + k] = c[k];
        }
        light.env_map = m_scene.textures->add_image("environment sky", width, height, 3, rgb,
                                                    Wrap::Repeat, Wrap::Clamp);
        return;
    }
    if (!file_json) {
        light.intensity = r.get_float("radiance", 1.0f, Range::at_least(0.0)) * intensity;
        return;
    }
    light.intensity = intensity;
    if (r.has("radiance"))
        m_ctx.error(r.path_of("radiance"),
                    "give either \"radiance\" (a constant sky) or \"file\" (a map), not both");
    std::string file;
    const std::string fpath = r.path_of("file");
    if (!read_string(m_ctx, *file_json, fpath, file)) return;
    const std::string resolved = resolve(file);
    const std::string ext = lower_extension(resolved);
    if (ext != ".exr" && ext != ".hdr") {
        m_ctx.error(fpath, "expected a lat-long .exr or .hdr image, got \"" + file + "\"");
        return;
    }
    if (!check_file(resolved, fpath)) return;
    try {
        light.env_map =
            m_scene.textures->add(TextureDesc{resolved, Wrap::Repeat, Wrap::Clamp, false});
    } catch (const InputError& e) {
        m_ctx.error(fpath, indent_nested(e.what()));
    }
}

}  // namespace

Scene parse_scene_file(const std::string& text, const std::string& path) {
    ProblemList problems;
    JsonContext ctx(path, problems);
    const json root = parse_json(text, ctx);
    Scene scene;
    scene.source = path;
    scene.textures = std::make_shared<TextureStore>();
    if (problems.empty() || !root.is_null()) {
        SceneFileLoader loader(ctx, scene, fs::path(path).parent_path().string());
        loader.load(root);
    }
    problems.throw_if_any(path);
    return scene;
}

Scene load_scene_file(const std::string& path) {
    std::error_code ec;
    const fs::file_status st = fs::status(path, ec);
    if (ec || !fs::exists(st)) throw InputError(path + ": file not found");
    if (!fs::is_regular_file(st)) throw InputError(path + ": not a regular file");
    if (fs::file_size(path, ec) > kMaxSceneFileBytes)
        throw InputError(path + ": larger than " + std::to_string(kMaxSceneFileBytes >> 20) +
                         " MB; a scene file is hand-written JSON");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path + ": cannot be opened");
    std::ostringstream text;
    text << in.rdbuf();
    return parse_scene_file(text.str(), path);
}

}  // namespace relief
