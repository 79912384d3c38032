// renderer/scene/obj_loader.cpp: OBJ through Debian's tinyobjloader (its implementation is
// compiled here from the packaged header), checked and mapped onto Relief's meshes and plugins.
#include "renderer/scene/obj_loader.h"

#include <OpenImageIO/imageio.h>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <unordered_map>

#include "renderer/scene/gltf_uri.h"
#include "renderer/shading/plugin.h"

#define TINYOBJLOADER_IMPLEMENTATION
#include <tiny_obj_loader.h>

namespace relief {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

/// Heights' depth for `map_Bump -bm 1` (MTL has no unit for it): bump_map's default depth.
constexpr double kBumpDepth = 0.02;

/// One corner's attribute indices; corners with the same three share a vertex.
struct Corner {
    int v, vt, vn;
    bool operator==(const Corner&) const = default;
};
struct CornerHash {
    size_t operator()(const Corner& c) const {
        return std::hash<uint64_t>()((uint64_t(uint32_t(c.v)) << 32) ^
                                     (uint64_t(uint32_t(c.vt)) * 0x9E3779B97F4A7C15ull) ^
                                     uint64_t(uint32_t(c.vn)));
    }
};

class ObjLoader {
  public:
    ObjLoader(const std::string& path, const mat4& transform, Scene& scene)
        : m_file(path), m_transform(transform), m_scene(scene) {
        m_base_dir = fs::absolute(fs::path(path)).parent_path().string();
    }

    AssetImport run() {
        std::error_code ec;
        const fs::file_status status = fs::status(m_file, ec);
        if (!fs::exists(status)) throw InputError(Location{m_file, ""}, "file not found");
        if (!fs::is_regular_file(status))
            throw InputError(Location{m_file, ""}, "not a regular file");
        check_numbers();
        tinyobj::ObjReaderConfig config;
        config.triangulate = true;
        config.vertex_color = true;
        config.mtl_search_path = m_base_dir;
        if (!m_reader.ParseFromFile(m_file, config)) {
            std::string message = first_line(m_reader.Error());
            throw InputError(Location{m_file, ""},
                             message.empty() ? "not a readable OBJ file" : message);
        }
        read_warnings(m_reader.Warning());
        m_problems.throw_if_any(m_file);

        AssetImport r;
        r.first_mesh = m_scene.meshes.size();
        r.first_material = m_scene.materials.size();
        build_materials();
        m_problems.throw_if_any(m_file);
        build_meshes();
        m_problems.throw_if_any(m_file);
        r.mesh_count = m_scene.meshes.size() - r.first_mesh;
        r.material_count = m_scene.materials.size() - r.first_material;
        r.first_camera = m_scene.cameras.size();
        r.first_light = m_scene.lights.size();
        if (r.mesh_count == 0) throw InputError(Location{m_file, ""}, "has no faces");
        if (m_scene.source.empty()) m_scene.source = m_file;
        return r;
    }

  private:
    static std::string first_line(const std::string& s) {
        std::string line = s.substr(0, s.find('\n'));
        while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
        return line;
    }

    /// tinyobjloader reads a number it cannot parse ("nan", "1.0.0", a missing coordinate) as 0;
    /// here every v, vt and vn line is checked first: enough coordinates, each a finite number.
    void check_numbers() const {
        std::ifstream in(m_file, std::ios::binary);
        std::string line;
        size_t line_no = 0;
        while (std::getline(in, line)) {
            ++line_no;
            size_t i = line.find_first_not_of(" \t");
            if (i == std::string::npos || line[i] != 'v') continue;
            const size_t key_end = line.find_first_of(" \t", i);
            const std::string key = line.substr(i, key_end - i);
            const size_t needed = key == "v" || key == "vn" ? 3 : key == "vt" ? 1 : 0;
            if (needed == 0) continue;  // vp and unknown keys: tinyobjloader's business
            size_t count = 0;
            for (i = key_end; i != std::string::npos && i < line.size();) {
                i = line.find_first_not_of(" \t\r", i);
                if (i == std::string::npos || line[i] == '#') break;
                const size_t end = std::min(line.find_first_of(" \t\r", i), line.size());
                double v = 0.0;
                const auto [ptr, ec] = std::from_chars(line.data() + i, line.data() + end, v);
                if (ec != std::errc() || ptr != line.data() + end || !std::isfinite(v))
                    throw InputError(Location{m_file, "line " + std::to_string(line_no)},
                                     "\"" + key + "\": \"" + line.substr(i, end - i) +
                                         "\" is not a finite number");
                ++count;
                i = end;
            }
            if (count < needed)
                throw InputError(Location{m_file, "line " + std::to_string(line_no)},
                                 "\"" + key + "\" needs " + std::to_string(needed) +
                                     (needed == 1 ? " coordinate" : " coordinates") + ", got " +
                                     std::to_string(count));
        }
    }

    /// tinyobjloader's warnings: indices out of range become problems (it would read past its
    /// arrays), the rest are passed on.
    void read_warnings(const std::string& text) {
        std::istringstream in(text);
        std::string line;
        while (std::getline(in, line)) {
            if (line.empty()) continue;
            if (line.find("out of bounds") != std::string::npos)
                m_problems.add(m_file, "", line);
            else
                warn_at(m_file, "", line);
        }
    }

    /// The file a map names, resolved against the OBJ's folder (MTL files often carry
    /// Windows separators); "" after reporting a problem at `path`.
    std::string map_file(const std::string& name, const std::string& path, const char* key) {
        fs::path file = fs::path(m_base_dir) / name;
        std::error_code ec;
        if (!fs::exists(file, ec) && name.find('\\') != std::string::npos) {
            std::string slashed = name;
            std::replace(slashed.begin(), slashed.end(), '\\', '/');
            file = fs::path(m_base_dir) / slashed;
        }
        file = file.lexically_normal();
        const std::string where = std::string(key) + " \"" + name + "\"";
        if (!fs::exists(file, ec)) {
            m_problems.add(m_file, path, where + ": file not found: " + file.string());
        } else if (!fs::is_regular_file(file, ec)) {
            m_problems.add(m_file, path, where + ": " + file.string() + " is not a regular file");
        } else if (!gltf::allowed_asset_file(file.string(), m_base_dir)) {
            m_problems.add(m_file, path,
                           where +
                               " lies outside the OBJ's folder; allow its folder with "
                               "--asset-root");
        } else {
            return file.string();
        }
        return "";
    }

    /// A texture parameter for `name` with the map's -o and -s options (in OBJ's uv space,
    /// v up: mapped to glTF's), or null after a problem.
    json texture(const std::string& name, const tinyobj::texture_option_t& opt, bool srgb,
                 int channel, const std::string& path, const char* key) {
        const std::string file = map_file(name, path, key);
        if (file.empty()) return nullptr;
        json v = {{"texture", file}, {"colorspace", srgb ? "srgb" : "linear"}};
        if (channel >= 0) v["channel"] = channel;
        if (opt.clamp) v["wrap_s"] = v["wrap_t"] = "clamp";
        const double su = opt.scale[0], sv = opt.scale[1];
        const double ou = opt.origin_offset[0], ov = opt.origin_offset[1];
        // v_gltf = 1 - v_obj, and v_obj' = s v_obj + o: v_gltf' = s v_gltf + (1 - s - o).
        if (su != 1.0 || sv != 1.0 || ou != 0.0 || ov != 0.0)
            v["transform"] = {{"scale", {su, sv}}, {"offset", {ou, 1.0 - sv - ov}}};
        return v;
    }

    std::shared_ptr<Plugin> plugin(const char* name, PluginKind kind, const json& params,
                                   const std::string& path) {
        try {
            return create_plugin(name, kind, params, m_file, path, m_base_dir, *m_scene.textures,
                                 m_problems);
        } catch (const InputError& e) {
            m_problems.add(m_file, path, e.what());
        }
        return nullptr;
    }

    void build_materials() {
        const std::vector<tinyobj::material_t>& materials = m_reader.GetMaterials();
        for (size_t i = 0; i < materials.size(); ++i) {
            const tinyobj::material_t& mt = materials[i];
            const std::string path = "material \"" + mt.name + "\"";
            json params = json::object();
            Material m;
            m.name = mt.name.empty() ? "material " + std::to_string(i) : mt.name;
            const float alpha = std::clamp(float(mt.dissolve), 0.0f, 1.0f);
            if (!mt.diffuse_texname.empty()) {
                // As Blender's importer: the map replaces Kd (exporters write both).
                json t = texture(mt.diffuse_texname, mt.diffuse_texopt, true, -1, path, "map_Kd");
                if (!t.is_null()) {
                    t["factor"] = {1.0, 1.0, 1.0, alpha};
                    params["base_color"] = t;
                }
            } else {
                params["base_color"] = {mt.diffuse[0], mt.diffuse[1], mt.diffuse[2], alpha};
            }
            if (alpha < 1.0f) m.alpha_mode = AlphaMode::Blend;
            if (!mt.alpha_texname.empty()) {
                if (mt.alpha_texname == mt.diffuse_texname)
                    m.alpha_mode = AlphaMode::Blend;  // the base colour texture's alpha
                else
                    m_unused[i].push_back("map_d (coverage comes from map_Kd's alpha)");
            }
            params["metallic"] = std::clamp(double(mt.metallic), 0.0, 1.0);
            if (!mt.metallic_texname.empty()) {
                json t = texture(mt.metallic_texname, mt.metallic_texopt, false, 0, path, "map_Pm");
                if (!t.is_null()) params["metallic"] = t;
            }
            // Pr when the file gives it; otherwise Blender's importer's mapping of the Phong
            // exponent, roughness = 1 - sqrt(Ns / 1000).
            if (mt.roughness > 0.0f || !mt.roughness_texname.empty())
                params["roughness"] = std::clamp(double(mt.roughness), 0.0, 1.0);
            else
                params["roughness"] =
                    1.0 - std::sqrt(std::clamp(double(mt.shininess), 0.0, 1000.0) / 1000.0);
            if (!mt.roughness_texname.empty()) {
                json t =
                    texture(mt.roughness_texname, mt.roughness_texopt, false, 0, path, "map_Pr");
                if (!t.is_null()) params["roughness"] = t;
            }
            params["emissive"] = {std::max(0.0, double(mt.emission[0])),
                                  std::max(0.0, double(mt.emission[1])),
                                  std::max(0.0, double(mt.emission[2]))};
            if (!mt.emissive_texname.empty()) {
                json t = texture(mt.emissive_texname, mt.emissive_texopt, true, -1, path, "map_Ke");
                if (!t.is_null()) params["emissive"] = t;
            }
            // tinyobjloader's 1 means "no Ni"; outside gltf_pbr's [1, 3] it is not a dielectric's.
            if (mt.ior > 1.0f && mt.ior <= 3.0f) params["ior"] = mt.ior;
            if (auto bsdf = plugin("gltf_pbr", PluginKind::Bsdf, params, path))
                m.bsdf = std::dynamic_pointer_cast<const BsdfPlugin>(bsdf);
            add_detail(mt, i, path, m);
            if (!mt.specular_texname.empty()) m_unused[i].push_back("map_Ks");
            if (!mt.specular_highlight_texname.empty()) m_unused[i].push_back("map_Ns");
            if (!mt.ambient_texname.empty()) m_unused[i].push_back("map_Ka");
            if (!mt.displacement_texname.empty())
                m_unused[i].push_back("disp (give a scene material a displacement detail)");
            if (!mt.reflection_texname.empty()) m_unused[i].push_back("refl");
            if (auto it = m_unused.find(i); it != m_unused.end())
                warn_at(m_file, path, "not used: " + join_names(it->second));
            m_has_textures.push_back(!mt.diffuse_texname.empty() || !mt.normal_texname.empty() ||
                                     !mt.bump_texname.empty() || !mt.roughness_texname.empty() ||
                                     !mt.metallic_texname.empty() || !mt.emissive_texname.empty());
            m_material_index.push_back(int(m_scene.materials.size()));
            m_scene.materials.push_back(std::move(m));
        }
    }

    /// `norm` is a tangent-space normal map; `map_Bump` is one when its texels are normals
    /// (Blender writes its normal maps there) and a height map otherwise, -bm scaling it.
    void add_detail(const tinyobj::material_t& mt, size_t i, const std::string& path, Material& m) {
        std::string name = mt.normal_texname;
        const tinyobj::texture_option_t* opt = &mt.normal_texopt;
        const char* key = "norm";
        bool normals = !name.empty();
        if (!normals && !mt.bump_texname.empty()) {
            name = mt.bump_texname;
            opt = &mt.bump_texopt;
            key = "map_Bump";
        } else if (normals && !mt.bump_texname.empty()) {
            m_unused[i].push_back("map_Bump (norm is used)");
        }
        if (name.empty()) return;
        json t = texture(name, *opt, false, -1, path, key);
        if (t.is_null()) return;
        if (!normals) normals = image_holds_normals(t["texture"]);
        json params;
        const char* plugin_name = normals ? "normal_map" : "bump_map";
        if (normals) {
            params = {{"texture", t}};
            if (opt->bump_multiplier != 1.0f)
                params["strength"] = std::clamp(double(opt->bump_multiplier), 0.0, 10.0);
        } else {
            t.erase("colorspace");
            params = {{"height", t}, {"scale", kBumpDepth * std::max(0.0f, opt->bump_multiplier)}};
            const char channels[] = {'r', 'g', 'b', 'm'};
            const char* names[] = {"r", "g", "b", "a"};
            for (int c = 0; c < 4; ++c)
                if (opt->imfchan == channels[c]) params["height_channel"] = names[c];
        }
        if (auto d = plugin(plugin_name, PluginKind::Detail, params, path))
            m.detail.push_back(std::dynamic_pointer_cast<const DetailPlugin>(d));
    }

    /// The material of faces without `usemtl` (or with an unknown one): Blender's default, a
    /// grey dielectric of roughness 0.5.
    int default_material() {
        if (m_default_material >= 0) return m_default_material;
        Material m;
        m.name = "default";
        const json params = {
            {"base_color", {0.8, 0.8, 0.8, 1.0}}, {"metallic", 0.0}, {"roughness", 0.5}};
        if (auto bsdf = plugin("gltf_pbr", PluginKind::Bsdf, params, "default material"))
            m.bsdf = std::dynamic_pointer_cast<const BsdfPlugin>(bsdf);
        m_default_material = int(m_scene.materials.size());
        m_scene.materials.push_back(std::move(m));
        return m_default_material;
    }

    void build_meshes() {
        const tinyobj::attrib_t& a = m_reader.GetAttrib();
        const size_t nv = a.vertices.size() / 3, nt = a.texcoords.size() / 2,
                     nn = a.normals.size() / 3;
        bool coloured = a.colors.size() == a.vertices.size();
        if (coloured) {
            coloured = false;  // tinyobjloader fills in white for vertices without a colour
            for (float c : a.colors) coloured = coloured || c != 1.0f;
        }
        const std::vector<tinyobj::shape_t>& shapes = m_reader.GetShapes();
        for (size_t s = 0; s < shapes.size(); ++s) {
            const tinyobj::shape_t& shape = shapes[s];
            const std::string shape_name =
                shape.name.empty() ? "object " + std::to_string(s) : shape.name;
            if (!shape.lines.indices.empty() || !shape.points.indices.empty())
                warn_at(m_file, "object \"" + shape_name + "\"",
                        "lines and points are not rendered");
            // Faces grouped by material, in order of first use.
            std::map<int, ObjectMesh> by_material;
            std::map<int, std::unordered_map<Corner, uint32_t, CornerHash>> welded;
            std::map<int, bool> missing_uv, missing_normal, textured;
            std::vector<int> order;
            size_t offset = 0;
            const tinyobj::mesh_t& mesh = shape.mesh;
            for (size_t f = 0; f < mesh.num_face_vertices.size(); ++f) {
                const size_t n = mesh.num_face_vertices[f];
                const int mid = f < mesh.material_ids.size() ? mesh.material_ids[f] : -1;
                const int material = mid >= 0 && size_t(mid) < m_material_index.size()
                                         ? m_material_index[size_t(mid)]
                                         : default_material();
                if (!by_material.count(material)) {
                    order.push_back(material);
                    ObjectMesh& om = by_material[material];
                    const std::string& mname = m_scene.materials[size_t(material)].name;
                    om.name = shape_name + " / " + mname;
                    om.path = "object \"" + shape_name + "\" (material \"" + mname + "\")";
                    om.material = material;
                    textured[material] = mid >= 0 && size_t(mid) < m_has_textures.size() &&
                                         m_has_textures[size_t(mid)];
                }
                ObjectMesh& om = by_material[material];
                auto& weld = welded[material];
                std::vector<uint32_t> ids;
                for (size_t k = 0; k < n; ++k) {
                    const tinyobj::index_t& ix = mesh.indices[offset + k];
                    if (ix.vertex_index < 0 || size_t(ix.vertex_index) >= nv ||
                        ix.texcoord_index >= int(nt) || ix.normal_index >= int(nn)) {
                        m_problems.add(m_file, om.path,
                                       "face " + std::to_string(f) + " indexes past the file's " +
                                           std::to_string(nv) + " vertices, " + std::to_string(nt) +
                                           " uvs and " + std::to_string(nn) + " normals");
                        return;
                    }
                    const Corner c{ix.vertex_index, ix.texcoord_index, ix.normal_index};
                    auto [it, inserted] = weld.try_emplace(c, uint32_t(om.positions.size()));
                    if (inserted) {
                        const size_t v = size_t(c.v);
                        om.positions.emplace_back(a.vertices[3 * v], a.vertices[3 * v + 1],
                                                  a.vertices[3 * v + 2]);
                        if (c.vt >= 0) {
                            om.uvs.emplace_back(a.texcoords[2 * size_t(c.vt)],
                                                1.0f - a.texcoords[2 * size_t(c.vt) + 1]);
                        } else {
                            om.uvs.emplace_back(0.0f);
                            missing_uv[material] = true;
                        }
                        if (c.vn >= 0) {
                            om.normals.emplace_back(a.normals[3 * size_t(c.vn)],
                                                    a.normals[3 * size_t(c.vn) + 1],
                                                    a.normals[3 * size_t(c.vn) + 2]);
                        } else {
                            om.normals.emplace_back(0.0f);
                            missing_normal[material] = true;
                        }
                        if (coloured)
                            om.colors.emplace_back(a.colors[3 * v], a.colors[3 * v + 1],
                                                   a.colors[3 * v + 2], 1.0f);
                    }
                    ids.push_back(it->second);
                }
                for (size_t k = 2; k < ids.size(); ++k)  // a fan (tinyobjloader triangulates)
                    om.indices.insert(om.indices.end(), {ids[0], ids[k - 1], ids[k]});
                offset += n;
            }
            for (int material : order) {
                ObjectMesh& om = by_material[material];
                // Corners without `vn` make the whole mesh flat-shaded, as a face of it would be.
                if (missing_normal[material]) om.normals.clear();
                if (missing_uv[material]) {
                    if (textured[material]) {
                        m_problems.add(m_file, om.path,
                                       "its material has texture maps but faces of it have no "
                                       "texture coordinates (f v/vt/vn)");
                        continue;
                    }
                    om.uvs.clear();
                }
                append_object_mesh(std::move(om), m_transform, m_file, m_problems, m_scene);
            }
        }
    }

    std::string m_file;
    std::string m_base_dir;
    mat4 m_transform;
    Scene& m_scene;
    ProblemList m_problems;
    tinyobj::ObjReader m_reader;
    std::vector<int> m_material_index;  ///< per MTL material: its index in the scene
    std::vector<bool> m_has_textures;   ///< per MTL material: it reads texture coordinates
    std::map<size_t, std::vector<std::string>> m_unused;  ///< per MTL material: maps not used
    int m_default_material = -1;
};

}  // namespace

bool image_holds_normals(const std::string& file) {
    auto in = OIIO::ImageInput::open(file);
    if (!in) {
        OIIO::geterror();
        return false;
    }
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.nchannels < 3 || spec.width <= 0 || spec.height <= 0) return false;
    // About 64 rows, 64 texels each, read in order (PNG and JPEG decode sequentially).
    const int row_step = std::max(1, spec.height / 64), col_step = std::max(1, spec.width / 64);
    std::vector<float> row(size_t(spec.width) * size_t(spec.nchannels));
    double off_unit = 0.0, count = 0.0, blue = 0.0;
    for (int y = 0; y < spec.height; y += row_step) {
        if (!in->read_scanline(y, 0, OIIO::TypeDesc::FLOAT, row.data())) {
            in->geterror();
            return false;
        }
        for (int x = 0; x < spec.width; x += col_step) {
            const float* c = &row[size_t(x) * size_t(spec.nchannels)];
            const vec3 n(2.0f * c[0] - 1.0f, 2.0f * c[1] - 1.0f, 2.0f * c[2] - 1.0f);
            off_unit += std::abs(glm::length(n) - 1.0f);
            blue += n.z;
            count += 1.0;
        }
    }
    // Normals: unit length within 8-bit quantisation and compression (mean |len - 1| < 0.1),
    // mostly facing out (mean z > 0.5). A grey height map fails the first: its texels' lengths
    // are sqrt(3) |2 h - 1|.
    return count > 0.0 && off_unit / count < 0.1 && blue / count > 0.5;
}

AssetImport append_obj(const std::string& path, const mat4& transform, Scene& scene) {
    if (!scene.textures) scene.textures = std::make_shared<TextureStore>();
    return ObjLoader(path, transform, scene).run();
}

}  // namespace relief
