// renderer/scene/gltf_loader.cpp: glTF 2.0 import. The file is read and its GLB container and
// JSON nesting checked here, the document is checked by gltf_validate.cpp, and only then is it
// handed to tinygltf, with file-system callbacks that open nothing the check did not approve
// (gltf_uri.cpp) and an image callback that decodes nothing (OpenImageIO reads images
// through TextureStore). The data is then decoded (NaN, index and degenerate-triangle checks)
// and flattened into world-space meshes, gltf_pbr materials, cameras and lights.
#include "renderer/scene/gltf_loader.h"

#include <OpenImageIO/imageio.h>
#include <tiny_gltf.h>

#include <bit>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <iostream>
#include <optional>
#include <set>

#include "renderer/scene/gltf_private.h"
#include "renderer/scene/gltf_uri.h"
#include "renderer/scene/json_reader.h"
#include "renderer/scene/tangents.h"
#include "renderer/shading/plugin.h"

namespace relief {

/// One component, dequantised when normalized (spec 3.11: max(c / 127, -1) etc.).
double gltf::decode_component(const uint8_t* p, int type, bool normalized) {
    switch (type) {
        case gltf::kByte: {
            int8_t v;
            std::memcpy(&v, p, 1);
            return normalized ? std::max(v / 127.0, -1.0) : v;
        }
        case gltf::kUnsignedByte:
            return normalized ? *p / 255.0 : *p;
        case gltf::kShort: {
            int16_t v;
            std::memcpy(&v, p, 2);
            return normalized ? std::max(v / 32767.0, -1.0) : v;
        }
        case gltf::kUnsignedShort: {
            uint16_t v;
            std::memcpy(&v, p, 2);
            return normalized ? v / 65535.0 : v;
        }
        case gltf::kUnsignedInt: {
            uint32_t v;
            std::memcpy(&v, p, 4);
            return v;
        }
        default: {
            float v;
            std::memcpy(&v, p, 4);
            return v;
        }
    }
}

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

static_assert(std::endian::native == std::endian::little, "glTF buffers are little-endian");

constexpr uint32_t kGlbMagic = 0x46546C67;  // "glTF"
constexpr uint32_t kChunkJson = 0x4E4F534A;
constexpr uint32_t kChunkBin = 0x004E4942;
constexpr uint64_t kMaxFileSize = 0xFFFFFFFFull;  // tinygltf takes an unsigned int length
constexpr int kWrapRepeat = 10497, kWrapMirror = 33648;

void warn(const std::string& file, const std::string& path, const std::string& message) {
    warn_at(file, path, message);
}

std::vector<uint8_t> read_whole_file(const std::string& path) {
    std::error_code ec;
    const fs::file_status status = fs::status(path, ec);
    if (!fs::exists(status)) throw InputError(Location{path, ""}, "file not found");
    if (!fs::is_regular_file(status)) throw InputError(Location{path, ""}, "not a regular file");
    const uint64_t size = fs::file_size(path, ec);
    if (ec || size == 0) throw InputError(Location{path, ""}, "the file is empty");
    if (size > kMaxFileSize) throw InputError(Location{path, ""}, "the file is larger than 4 GiB");
    std::vector<uint8_t> bytes(size);
    std::ifstream in(path, std::ios::binary);
    in.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(size));
    if (!in || uint64_t(in.gcount()) != size)
        throw InputError(Location{path, ""}, "cannot read the file");
    return bytes;
}

uint32_t read_u32(const uint8_t* p) {
    uint32_t v;
    std::memcpy(&v, p, 4);
    return v;
}

/// Where the JSON and BIN chunk are; the GLB header and chunk lengths are checked against the
/// file size here because tinygltf 2.7 reads past the end on a BIN chunk that overruns it.
struct Container {
    const char* json = nullptr;
    size_t json_size = 0;
    gltf::DocumentContext ctx;
};

Container split_container(const std::vector<uint8_t>& bytes, const std::string& file) {
    Container c;
    c.ctx.file = file;
    if (bytes.size() < 4 || read_u32(bytes.data()) != kGlbMagic) {
        c.json = reinterpret_cast<const char*>(bytes.data());
        c.json_size = bytes.size();
        return c;
    }
    const auto fail = [&](const std::string& message) {
        throw InputError(Location{file, ""}, "invalid GLB: " + message);
    };
    const uint64_t size = bytes.size();
    if (size < 20)
        fail("the file has " + std::to_string(size) +
             " bytes, less than the 20-byte GLB "
             "header and JSON chunk header");
    if (read_u32(&bytes[4]) != 2)
        fail("container version " + std::to_string(read_u32(&bytes[4])) +
             "; Relief reads version 2");
    if (read_u32(&bytes[8]) != size)
        fail("the header says " + std::to_string(read_u32(&bytes[8])) + " bytes but the file has " +
             std::to_string(size));
    const uint64_t json_size = read_u32(&bytes[12]);
    if (read_u32(&bytes[16]) != kChunkJson) fail("the first chunk is not of type JSON");
    if (20 + json_size > size)
        fail("the JSON chunk length " + std::to_string(json_size) +
             " runs past the end of the "
             "file (" +
             std::to_string(size - 20) + " bytes after the chunk header)");
    const uint64_t bin_offset = 20 + json_size;
    if (bin_offset < size) {
        if (size - bin_offset < 8)
            fail(std::to_string(size - bin_offset) + " stray bytes after the JSON chunk");
        const uint64_t bin_size = read_u32(&bytes[bin_offset]);
        if (bin_offset + 8 + bin_size > size)
            fail("the BIN chunk length " + std::to_string(bin_size) +
                 " runs past the end of "
                 "the file (" +
                 std::to_string(size - bin_offset - 8) + " bytes after its header)");
        if (read_u32(&bytes[bin_offset + 4]) != kChunkBin)
            fail("the second chunk is not of type BIN");
        if (bin_size < 4 || bin_size % 4 != 0)
            fail("the BIN chunk length " + std::to_string(bin_size) +
                 " is not a positive multiple of 4");
        c.ctx.has_bin_chunk = true;
        c.ctx.bin_chunk_size = bin_size;
    }
    c.ctx.glb = true;
    c.json = reinterpret_cast<const char*>(bytes.data() + 20);
    c.json_size = json_size;
    return c;
}

/// Parses JSON with nesting bounded by kMaxJsonDepth (tinygltf would overflow its stack).
/// Unlike json_reader's parse_json it stops at the first error, with nlohmann's wording.
json parse_gltf_json(const char* text, size_t size, const std::string& file) {
    struct TooDeep {};
    const json::parser_callback_t limit = [](int depth, json::parse_event_t event, json&) {
        if ((event == json::parse_event_t::object_start ||
             event == json::parse_event_t::array_start) &&
            depth >= gltf::kMaxJsonDepth)
            throw TooDeep{};
        return true;
    };
    const auto message = [](const std::exception& e) {
        const std::string what = e.what();
        const size_t end = what.find("] ");
        return end == std::string::npos ? what : what.substr(end + 2);
    };
    try {
        return json::parse(text, text + size, limit);
    } catch (const TooDeep&) {
        throw InputError(Location{file, ""}, "invalid JSON: nesting is deeper than " +
                                                 std::to_string(gltf::kMaxJsonDepth) + " levels");
    } catch (const json::parse_error& e) {
        throw InputError(Location{file, ""},
                         "invalid JSON (byte " + std::to_string(e.byte) + "): " + message(e));
    } catch (const json::exception& e) {
        throw InputError(Location{file, ""}, "invalid JSON: " + message(e));
    }
}

/// Encoded bytes of images stored in data: URIs, captured by the image callback.
struct EmbeddedImage {
    std::string mime_type;
    std::vector<uint8_t> bytes;
};

bool capture_image(tinygltf::Image* image, const int index, std::string*, std::string*, int, int,
                   const unsigned char* bytes, int size, void* user) {
    // bufferView images are copied later from the validated buffer; uri images are files.
    if (image->bufferView < 0 && image->uri.empty() && size > 0) {
        auto& images = *static_cast<std::map<int, EmbeddedImage>*>(user);
        images[index] = EmbeddedImage{image->mimeType, std::vector<uint8_t>(bytes, bytes + size)};
    }
    image->as_is = true;
    return true;
}

/// The world transform of a node relative to its parent (glTF matrix, or T * R * S).
glm::dmat4 local_transform(const tinygltf::Node& node) {
    if (node.matrix.size() == 16) return glm::make_mat4(node.matrix.data());
    glm::dmat4 m(1.0);
    if (node.translation.size() == 3)
        m = glm::translate(
            m, glm::dvec3(node.translation[0], node.translation[1], node.translation[2]));
    if (node.rotation.size() == 4) {
        glm::dquat q;
        q.x = node.rotation[0];
        q.y = node.rotation[1];
        q.z = node.rotation[2];
        q.w = node.rotation[3];
        m *= glm::mat4_cast(glm::normalize(q));
    }
    if (node.scale.size() == 3)
        m = glm::scale(m, glm::dvec3(node.scale[0], node.scale[1], node.scale[2]));
    return m;
}

const json* find_member(const json& root, std::initializer_list<const char*> keys) {
    const json* v = &root;
    for (const char* key : keys) {
        if (!v->is_object()) return nullptr;
        const auto it = v->find(key);
        if (it == v->end()) return nullptr;
        v = &*it;
    }
    return v;
}

template <int N, typename T>
bool all_finite(const glm::vec<N, T>& v) {
    return !glm::any(glm::isnan(v)) && !glm::any(glm::isinf(v));
}

std::string wrap_name(int wrap) {
    return wrap == kWrapMirror ? "mirror" : wrap == kWrapRepeat ? "repeat" : "clamp";
}

std::string image_extension(const std::string& mime_type) {
    if (mime_type == "image/png") return ".png";
    if (mime_type == "image/jpeg") return ".jpg";
    if (mime_type == "image/bmp") return ".bmp";
    if (mime_type == "image/gif") return ".gif";
    if (mime_type == "image/webp") return ".webp";
    return "";
}

/// A primitive decoded and checked in object space, before instancing.
struct ObjectPrimitive {
    bool ok = false;
    std::vector<vec3> positions;
    std::vector<vec3> normals;
    std::vector<vec4> tangents;
    std::vector<std::vector<vec2>> uvs;
    std::vector<vec4> colors;       ///< COLOR_0 (RGB gets alpha 1), or empty
    std::vector<uint32_t> indices;  ///< 3 per triangle, degenerate ones removed
    int material = -1;              ///< glTF material index, -1 = default
    bool tangents_generated = false;
    int tangent_uv_set = 0;
};

class GltfLoader {
  public:
    GltfLoader(const std::string& path, const mat4& transform, Scene& scene)
        : m_file(path), m_transform(transform), m_scene(scene) {
        std::error_code ec;
        const fs::path absolute = fs::absolute(path, ec);
        m_base_dir = (ec ? fs::path(path) : absolute).parent_path().lexically_normal().string();
    }

    AssetImport run() {
        read();
        if (!m_info.ignored_extensions.empty()) {
            warn(m_file, "",
                 "ignoring unsupported extensions: " + join_names(m_info.ignored_extensions));
        }
        warn_dropped_features();
        if (!m_scene.textures) m_scene.textures = std::make_shared<TextureStore>();
        build_materials();
        traverse();
        m_problems.throw_if_any("cannot load " + m_file);
        m_scene.inputs.push_back(m_file);
        for (const auto& [request, approved] : m_info.files)
            m_scene.inputs.push_back(approved.path);
        return append();
    }

    /// The validated file and its primitives in object space, for tools (read_gltf_document).
    GltfDocument document(bool allow_missing_uv_sets) {
        m_allow_missing_uv_sets = allow_missing_uv_sets;
        read();
        m_scene.textures = std::make_shared<TextureStore>();
        GltfDocument d;
        d.file = m_file;
        d.base_dir = m_base_dir;
        d.textures = m_scene.textures;
        for (size_t i = 0; i < m_model.images.size(); ++i)
            d.image_files.push_back(image_file_of(i));
        for (size_t mesh = 0; mesh < m_model.meshes.size(); ++mesh) {
            for (size_t k = 0; k < m_model.meshes[mesh].primitives.size(); ++k) {
                ObjectPrimitive p = decode_attributes(mesh, k);
                GltfPrimitive& out = d.primitives.emplace_back();
                out.mesh = mesh;
                out.primitive = k;
                out.path = join_path(join_path(join_path("meshes", mesh), "primitives"), k);
                out.ok = p.ok;
                for (size_t c = 0; p.ok && c + 2 < p.indices.size(); c += 3)
                    out.degenerate.push_back(zero_area(p.positions[p.indices[c]],
                                                       p.positions[p.indices[c + 1]],
                                                       p.positions[p.indices[c + 2]]));
                out.positions = std::move(p.positions);
                out.normals = std::move(p.normals);
                out.tangents = std::move(p.tangents);
                out.uvs = std::move(p.uvs);
                out.indices = std::move(p.indices);
                out.material = p.material;
            }
        }
        m_problems.throw_if_any("cannot load " + m_file);
        d.model = std::make_shared<const tinygltf::Model>(std::move(m_model));
        return d;
    }

  private:
    void read() {
        const std::vector<uint8_t> bytes = read_whole_file(m_file);
        Container container = split_container(bytes, m_file);
        m_doc = parse_gltf_json(container.json, container.json_size, m_file);
        container.ctx.base_dir = m_base_dir;
        container.ctx.allow_missing_uv_sets = m_allow_missing_uv_sets;
        gltf::check_document(m_doc, container.ctx, m_info, m_problems);
        m_problems.throw_if_any("invalid glTF file " + m_file);

        tinygltf::TinyGLTF loader;
        loader.SetFsCallbacks(gltf::approved_files_only(m_info));
        loader.SetImageLoader(&capture_image, &m_embedded);
        std::string err, warnings;
        const bool ok = container.ctx.glb
                            ? loader.LoadBinaryFromMemory(&m_model, &err, &warnings, bytes.data(),
                                                          unsigned(bytes.size()), m_base_dir)
                            : loader.LoadASCIIFromString(&m_model, &err, &warnings, container.json,
                                                         unsigned(container.json_size), m_base_dir);
        if (!ok) throw InputError(Location{m_file, ""}, "tinygltf cannot read the file: " + err);
        check_model_matches_document();
    }

    /// tinygltf drops elements it cannot parse; the loader relies on it having read exactly
    /// what the document check validated.
    void check_model_matches_document() {
        const auto size_of = [&](const char* name) {
            const json* v = find_member(m_doc, {name});
            return v ? v->size() : size_t(0);
        };
        bool same = m_model.accessors.size() == size_of("accessors") &&
                    m_model.bufferViews.size() == size_of("bufferViews") &&
                    m_model.buffers.size() == size_of("buffers") &&
                    m_model.images.size() == size_of("images") &&
                    m_model.materials.size() == size_of("materials") &&
                    m_model.meshes.size() == size_of("meshes") &&
                    m_model.nodes.size() == size_of("nodes") &&
                    m_model.textures.size() == size_of("textures") &&
                    m_model.cameras.size() == size_of("cameras") &&
                    m_model.samplers.size() == size_of("samplers") &&
                    m_model.scenes.size() == size_of("scenes");
        const json* lights = find_member(m_doc, {"extensions", "KHR_lights_punctual", "lights"});
        same = same && m_model.lights.size() == (lights ? lights->size() : 0);
        for (size_t i = 0; same && i < m_model.meshes.size(); ++i)
            same = m_model.meshes[i].primitives.size() ==
                   m_doc.at("meshes").at(i).at("primitives").size();
        for (size_t i = 0; same && i < m_model.buffers.size(); ++i)
            same = m_model.buffers[i].data.size() ==
                   m_doc.at("buffers").at(i).at("byteLength").get<size_t>();
        if (!same)
            throw InputError(Location{m_file, ""},
                             "tinygltf read the file differently from Relief's check of it");
    }

    /// Reads an accessor into `T` values, normalised integers dequantised and sparse values
    /// substituted. The document check proved every byte range valid.
    template <typename T>
    std::vector<T> read_accessor(size_t index) {
        const tinygltf::Accessor& a = m_model.accessors[index];
        const size_t n = size_t(tinygltf::GetNumComponentsInType(uint32_t(a.type)));
        const size_t size = size_t(gltf::component_size(a.componentType));
        std::vector<T> out(a.count * n, T(0));
        if (a.bufferView >= 0) {
            const tinygltf::BufferView& view = m_model.bufferViews[size_t(a.bufferView)];
            const uint8_t* base =
                m_model.buffers[size_t(view.buffer)].data.data() + view.byteOffset + a.byteOffset;
            const size_t stride = view.byteStride ? view.byteStride : n * size;
            for (size_t i = 0; i < a.count; ++i)
                for (size_t c = 0; c < n; ++c)
                    out[i * n + c] = T(gltf::decode_component(base + i * stride + c * size,
                                                              a.componentType, a.normalized));
        }
        if (!a.sparse.isSparse) return out;
        const auto& sparse = a.sparse;
        const auto view_data = [&](int view_index, int offset) {
            const tinygltf::BufferView& view = m_model.bufferViews[size_t(view_index)];
            return m_model.buffers[size_t(view.buffer)].data.data() + view.byteOffset +
                   size_t(offset);
        };
        const uint8_t* indices = view_data(sparse.indices.bufferView, sparse.indices.byteOffset);
        const uint8_t* values = view_data(sparse.values.bufferView, sparse.values.byteOffset);
        const size_t index_size = size_t(gltf::component_size(sparse.indices.componentType));
        uint64_t previous = 0;
        for (size_t k = 0; k < size_t(sparse.count); ++k) {
            const auto target = uint64_t(gltf::decode_component(
                indices + k * index_size, sparse.indices.componentType, false));
            if (target >= a.count || (k > 0 && target <= previous)) {
                m_problems.add(m_file, "accessors[" + std::to_string(index) + "].sparse.indices",
                               "index " + std::to_string(target) + " at position " +
                                   std::to_string(k) +
                                   " is not increasing or not below the "
                                   "accessor's count " +
                                   std::to_string(a.count));
                return out;
            }
            previous = target;
            for (size_t c = 0; c < n; ++c)
                out[target * n + c] = T(gltf::decode_component(values + (k * n + c) * size,
                                                               a.componentType, a.normalized));
        }
        return out;
    }

    /// Reads a float attribute of N components, reporting NaN and Inf once per accessor.
    template <int N>
    std::vector<glm::vec<N, float>> read_attribute(int accessor, const std::string& path) {
        const std::vector<float> flat = read_accessor<float>(size_t(accessor));
        std::vector<glm::vec<N, float>> out(flat.size() / N);
        size_t bad = 0, first = 0;
        for (size_t i = 0; i < out.size(); ++i) {
            for (int c = 0; c < N; ++c) out[i][c] = flat[i * N + size_t(c)];
            if (!all_finite(out[i]) && bad++ == 0) first = i;
        }
        if (bad && m_nan_reported.insert(size_t(accessor)).second)
            m_problems.add(m_file, path,
                           "accessors[" + std::to_string(accessor) + "] element " +
                               std::to_string(first) + " is not finite (NaN or Inf)" +
                               (bad > 1 ? "; " + std::to_string(bad) + " such elements" : ""));
        return out;
    }

    /// Corner indices of the primitive's triangles (strips and fans converted).
    std::vector<uint32_t> triangle_corners(const tinygltf::Primitive& prim, size_t vertex_count,
                                           const std::string& path) {
        std::vector<uint32_t> corners;
        if (prim.indices >= 0) {
            corners = read_accessor<uint32_t>(size_t(prim.indices));
            size_t bad = 0, first = 0;
            for (size_t i = 0; i < corners.size(); ++i)
                if (corners[i] >= vertex_count && bad++ == 0) first = i;
            if (bad) {
                m_problems.add(m_file, join_path(path, "indices"),
                               "index " + std::to_string(corners[first]) + " at position " +
                                   std::to_string(first) + " of accessors[" +
                                   std::to_string(prim.indices) +
                                   "] is not below the vertex "
                                   "count " +
                                   std::to_string(vertex_count) +
                                   (bad > 1 ? "; " + std::to_string(bad) + " such indices" : ""));
                return {};
            }
        } else {
            corners.resize(vertex_count);
            for (size_t i = 0; i < vertex_count; ++i) corners[i] = uint32_t(i);
        }
        const size_t n = corners.size();
        if (prim.mode == TINYGLTF_MODE_TRIANGLES) {
            if (n % 3 != 0)
                m_problems.add(
                    m_file, path,
                    "mode TRIANGLES needs a multiple of 3 vertices, got " + std::to_string(n));
            return n % 3 == 0 ? corners : std::vector<uint32_t>{};
        }
        if (n < 3) {
            m_problems.add(
                m_file, path,
                "a triangle strip or fan needs at least 3 vertices, got " + std::to_string(n));
            return {};
        }
        std::vector<uint32_t> out;
        out.reserve((n - 2) * 3);
        for (size_t i = 0; i + 2 < n; ++i) {
            if (prim.mode == TINYGLTF_MODE_TRIANGLE_STRIP)  // spec 3.7.2.1: v_i, v_i+1+i%2, ...
                out.insert(out.end(), {corners[i], corners[i + 1 + i % 2], corners[i + 2 - i % 2]});
            else
                out.insert(out.end(), {corners[i + 1], corners[i + 2], corners[0]});
        }
        return out;
    }

    /// Removes zero-area triangles (drop_degenerate_triangles); strips and fans stitch with
    /// repeated indices on purpose.
    void drop_degenerate(ObjectPrimitive& p, int mode, const std::string& path) {
        if (!drop_degenerate_triangles(p.indices, p.positions, mode != TINYGLTF_MODE_TRIANGLES,
                                       m_file, path, m_problems))
            p.ok = false;
    }

    /// One warning per kind of data the file has and Relief does not render: skins (the bind
    /// pose renders), morph targets with non-zero weights (the base shape renders), vertex
    /// colour sets after COLOR_0, and skinning attributes.
    void warn_dropped_features() {
        std::vector<std::string> skinned, morphed, colour_sets;
        for (size_t i = 0; i < m_model.nodes.size(); ++i) {
            const tinygltf::Node& n = m_model.nodes[i];
            if (n.skin >= 0 && n.mesh >= 0) skinned.push_back(join_path("nodes", i));
            const bool weighted =
                std::any_of(n.weights.begin(), n.weights.end(), [](double w) { return w != 0.0; });
            if (weighted && n.mesh >= 0) morphed.push_back(join_path("nodes", i));
        }
        for (size_t m = 0; m < m_model.meshes.size(); ++m) {
            const tinygltf::Mesh& mesh = m_model.meshes[m];
            const bool weighted = std::any_of(mesh.weights.begin(), mesh.weights.end(),
                                              [](double w) { return w != 0.0; });
            bool targets = false;
            for (size_t k = 0; k < mesh.primitives.size(); ++k) {
                targets = targets || !mesh.primitives[k].targets.empty();
                for (const auto& [name, accessor] : mesh.primitives[k].attributes)
                    if (name.rfind("COLOR_", 0) == 0 && name != "COLOR_0")
                        colour_sets.push_back(
                            join_path(join_path(join_path(join_path("meshes", m), "primitives"), k),
                                      "attributes." + name));
            }
            if (weighted && targets) morphed.push_back(join_path("meshes", m));
        }
        const auto listed = [](const std::vector<std::string>& v) {
            std::string s;
            for (size_t i = 0; i < v.size() && i < 4; ++i) s += (i ? ", " : "") + v[i];
            if (v.size() > 4) s += " and " + std::to_string(v.size() - 4) + " more";
            return s;
        };
        if (!skinned.empty())
            warn(m_file, "",
                 "skins are not applied; the meshes render in their bind pose (" + listed(skinned) +
                     ")");
        if (!morphed.empty())
            warn(m_file, "",
                 "morph targets with non-zero weights are not applied; the base shapes render (" +
                     listed(morphed) + ")");
        if (!colour_sets.empty())
            warn(m_file, "",
                 "vertex colour sets after COLOR_0 are not used (" + listed(colour_sets) + ")");
    }

    /// The primitive's attributes and triangles as stored (strips and fans converted), checked
    /// but before degenerate triangles are dropped and tangents generated.
    ObjectPrimitive decode_attributes(size_t mesh, size_t index) {
        const tinygltf::Primitive& prim = m_model.meshes[mesh].primitives[index];
        const std::string path =
            join_path(join_path(join_path("meshes", mesh), "primitives"), index);
        ObjectPrimitive p;
        if (prim.mode < TINYGLTF_MODE_TRIANGLES) {
            warn(m_file, path, "points and lines are not rendered; primitive skipped");
            return p;
        }
        const auto attribute = [&](const std::string& name) {
            const auto it = prim.attributes.find(name);
            return it == prim.attributes.end() ? -1 : it->second;
        };
        const std::string ap = join_path(path, "attributes");
        const size_t before = m_problems.size();
        p.positions = read_attribute<3>(attribute("POSITION"), join_path(ap, "POSITION"));
        if (attribute("NORMAL") >= 0) {
            p.normals = read_attribute<3>(attribute("NORMAL"), join_path(ap, "NORMAL"));
            const bool zero = std::any_of(p.normals.begin(), p.normals.end(),
                                          [](const vec3& n) { return glm::dot(n, n) == 0.0f; });
            if (zero) {
                warn(m_file, join_path(ap, "NORMAL"), "zero-length normals; using flat shading");
                p.normals.clear();
            }
            for (vec3& n : p.normals) n = glm::normalize(n);  // MikkTSpace assumes unit normals
        }
        // Without normals, supplied tangents must be ignored (spec 3.7.2.1).
        if (attribute("TANGENT") >= 0 && !p.normals.empty()) {
            p.tangents = read_attribute<4>(attribute("TANGENT"), join_path(ap, "TANGENT"));
            for (vec4& t : p.tangents) t.w = t.w < 0.0f ? -1.0f : 1.0f;
        }
        for (int set = 0; set < kMaxUvSets; ++set) {
            const std::string name = "TEXCOORD_" + std::to_string(set);
            if (attribute(name) < 0) continue;
            p.uvs.resize(size_t(set) + 1);
            p.uvs[size_t(set)] = read_attribute<2>(attribute(name), join_path(ap, name));
        }
        // COLOR_0 multiplies the base colour (spec 3.7.2.1, 3.9.2); VEC3 or VEC4, floats or
        // normalised integers (the document check saw to both).
        if (const int c = attribute("COLOR_0"); c >= 0) {
            if (m_model.accessors[size_t(c)].type == TINYGLTF_TYPE_VEC4) {
                p.colors = read_attribute<4>(c, join_path(ap, "COLOR_0"));
            } else {
                for (const vec3& rgb : read_attribute<3>(c, join_path(ap, "COLOR_0")))
                    p.colors.emplace_back(rgb, 1.0f);
            }
        }
        p.indices = triangle_corners(prim, p.positions.size(), path);
        p.material = prim.material;
        p.ok = m_problems.size() == before && !p.indices.empty();
        return p;
    }

    ObjectPrimitive decode(size_t mesh, size_t index) {
        const tinygltf::Primitive& prim = m_model.meshes[mesh].primitives[index];
        const std::string path =
            join_path(join_path(join_path("meshes", mesh), "primitives"), index);
        ObjectPrimitive p = decode_attributes(mesh, index);
        if (!p.ok) return p;
        drop_degenerate(p, prim.mode, path);
        // glTF 3.7.2.1: a normal-mapped primitive without TANGENT gets MikkTSpace tangents
        // from the uv set of its normal texture.
        if (p.ok && p.tangents.empty() && prim.material >= 0) {
            const tinygltf::NormalTextureInfo& nt =
                m_model.materials[size_t(prim.material)].normalTexture;
            // KHR_texture_transform's texCoord overrides the textureInfo's.
            int set = nt.texCoord;
            if (const json* info = texture_info(size_t(prim.material), {"normalTexture"}))
                if (const json* tc =
                        find_member(*info, {"extensions", "KHR_texture_transform", "texCoord"});
                    tc && tc->is_number_integer())
                    set = tc->get<int>();
            if (nt.index >= 0) {
                if (add_mikktspace_tangents(p, p.positions, set)) {
                    p.tangents_generated = true;
                    p.tangent_uv_set = set;
                } else {
                    warn(m_file, path,
                         "the material's normalTexture reads TEXCOORD_" + std::to_string(set) +
                             ", which the primitive lacks; its normal map has no tangent frame");
                }
            }
        }
        return p;
    }

    const ObjectPrimitive& primitive(size_t mesh, size_t index) {
        const auto key = std::make_pair(mesh, index);
        auto it = m_decoded.find(key);
        if (it == m_decoded.end()) it = m_decoded.emplace(key, decode(mesh, index)).first;
        return it->second;
    }

    int default_material() {
        if (m_default_material < 0) {
            Material m;
            m.name = "default";
            m.bsdf = create_bsdf(json::object(), "default material");
            m_default_material = int(m_materials.size());
            m_materials.push_back(std::move(m));
        }
        return m_default_material;
    }

    void add_instance(size_t mesh_index, const glm::dmat4& world, const std::string& node_path) {
        const tinygltf::Mesh& mesh = m_model.meshes[mesh_index];
        const glm::dmat3 linear(world);
        const double det = glm::determinant(linear);
        if (!std::isfinite(det) || !(std::abs(det) > 0.0)) {
            warn(m_file, node_path, "the node's world transform is singular; mesh skipped");
            return;
        }
        const glm::dmat3 normal_matrix = glm::transpose(glm::inverse(linear));
        const double handedness = det < 0.0 ? -1.0 : 1.0;
        for (size_t k = 0; k < mesh.primitives.size(); ++k) {
            const ObjectPrimitive& p = primitive(mesh_index, k);
            if (!p.ok) continue;
            Mesh out;
            out.name = (mesh.name.empty() ? "mesh " + std::to_string(mesh_index) : mesh.name) +
                       " / primitive " + std::to_string(k);
            out.material = p.material >= 0 ? p.material : default_material();
            out.positions.reserve(p.positions.size());
            for (const vec3& v : p.positions)
                out.positions.push_back(vec3(world * glm::dvec4(v, 1)));
            out.normals = p.normals;
            out.tangents = p.tangents;
            out.tangents_generated = p.tangents_generated;
            out.tangent_uv_set = p.tangent_uv_set;
            out.object_to_world = mat3(linear);
            out.normal_to_world = mat3(normal_matrix);
            out.handedness = float(handedness);
            out.uvs = p.uvs;
            out.colors = p.colors;
            out.indices = p.indices;
            // A mirroring transform reverses the winding; swap to keep cross(p1-p0, p2-p0) front.
            if (det < 0.0)
                for (size_t i = 0; i < out.indices.size(); i += 3)
                    std::swap(out.indices[i + 1], out.indices[i + 2]);
            m_meshes.push_back(std::move(out));
        }
    }

    void add_camera(size_t index, const tinygltf::Node& node, const glm::dmat4& world) {
        const tinygltf::Camera& c = m_model.cameras[index];
        const std::string path = join_path("cameras", index);
        if (c.type != "perspective") {
            if (m_skipped_cameras.insert(index).second)
                warn(m_file, path, "orthographic cameras are not supported; skipped");
            return;
        }
        // Remove scale (and shear) so the camera frame is orthonormal and right-handed.
        const glm::dvec3 back(world[2]), up(world[1]);
        const glm::dvec3 z = glm::normalize(back);
        const glm::dvec3 y = glm::normalize(up - z * glm::dot(up, z));
        if (!all_finite(z) || !all_finite(y)) {
            warn(m_file, path, "the camera's node transform is singular; camera skipped");
            return;
        }
        Camera cam;
        cam.name = !c.name.empty()      ? c.name
                   : !node.name.empty() ? node.name
                                        : "camera " + std::to_string(index);
        cam.camera_to_world = mat4(glm::dmat4(glm::dvec4(glm::cross(y, z), 0), glm::dvec4(y, 0),
                                              glm::dvec4(z, 0), world[3]));
        cam.yfov = float(c.perspective.yfov);
        cam.aspect_ratio = float(c.perspective.aspectRatio);
        cam.znear = float(c.perspective.znear);
        m_cameras.push_back(std::move(cam));
    }

    void add_light(size_t index, size_t node_index, const glm::dmat4& world) {
        const tinygltf::Light& l = m_model.lights[index];
        const tinygltf::Node& node = m_model.nodes[node_index];
        Light light;
        light.type = l.type == "directional" ? LightType::Directional
                     : l.type == "spot"      ? LightType::Spot
                                             : LightType::Point;
        light.name = !l.name.empty()      ? l.name
                     : !node.name.empty() ? node.name
                                          : "light " + std::to_string(index);
        if (l.color.size() == 3) light.color = Color(l.color[0], l.color[1], l.color[2]);
        // KHR_lights_punctual gives candela (point, spot) and lux (directional); Relief's
        // lights are in W/sr and W/m^2 (docs/gltf.md, "Lights").
        light.intensity = float(gltf::light_units() == gltf::LightUnits::Photometric
                                    ? l.intensity * gltf::kWattsPerLumen
                                    : l.intensity);
        light.position = vec3(world[3]);
        light.direction = vec3(glm::normalize(glm::dmat3(world) * glm::dvec3(0, 0, -1)));
        light.range = float(l.range);
        light.inner_cone = float(l.spot.innerConeAngle);
        light.outer_cone = float(l.spot.outerConeAngle);
        if (!all_finite(light.direction)) {
            warn(m_file, join_path("nodes", node_index),
                 "the light's node transform is singular; light skipped");
            return;
        }
        m_lights.push_back(std::move(light));
    }

    void traverse() {
        std::vector<int> roots;
        if (m_model.defaultScene >= 0) {
            roots = m_model.scenes[size_t(m_model.defaultScene)].nodes;
        } else if (!m_model.scenes.empty()) {
            roots = m_model.scenes[0].nodes;
        } else {
            std::vector<bool> is_child(m_model.nodes.size(), false);
            for (const tinygltf::Node& n : m_model.nodes)
                for (int c : n.children) is_child[size_t(c)] = true;
            for (size_t i = 0; i < m_model.nodes.size(); ++i)
                if (!is_child[i]) roots.push_back(int(i));
        }
        // The document check rejected cycles and nodes with two parents: each node once.
        std::vector<std::pair<size_t, glm::dmat4>> stack;
        for (auto it = roots.rbegin(); it != roots.rend(); ++it)
            stack.emplace_back(size_t(*it), glm::dmat4(m_transform));
        while (!stack.empty()) {
            const auto [index, parent] = stack.back();
            stack.pop_back();
            const tinygltf::Node& node = m_model.nodes[index];
            const glm::dmat4 world = parent * local_transform(node);
            if (node.mesh >= 0) add_instance(size_t(node.mesh), world, join_path("nodes", index));
            if (node.camera >= 0) add_camera(size_t(node.camera), node, world);
            const json* light = find_member(m_doc.at("nodes").at(index),
                                            {"extensions", "KHR_lights_punctual", "light"});
            if (light) add_light(light->get<size_t>(), index, world);
            for (auto it = node.children.rbegin(); it != node.children.rend(); ++it)
                stack.emplace_back(size_t(*it), world);
        }
    }

    /// image_file_of, once its header has been read: "" after reporting an image OpenImageIO
    /// cannot read at images[index], where the glTF has it (not at each material that uses
    /// it, nor under the name of a temporary file).
    std::string image_file(size_t index) {
        if (const auto it = m_checked_images.find(index); it != m_checked_images.end())
            return it->second;
        std::string file = image_file_of(index);
        if (!file.empty()) {
            auto input = OIIO::ImageInput::open(file);
            if (!input) {
                const tinygltf::Image& image = m_model.images[index];
                std::string error = OIIO::geterror();
                for (size_t at; (at = error.find(file)) != std::string::npos;)
                    error.replace(at, file.size(), "the image");
                m_problems.add(
                    m_file, join_path("images", index),
                    (image.bufferView >= 0
                         ? "the image in bufferViews[" + std::to_string(image.bufferView) + "]"
                     : m_info.image_files[index].empty() ? std::string("the image in its data: URI")
                                                         : "\"" + image.uri + "\"") +
                        ": cannot read image: " + error);
                file.clear();
            }
        }
        return m_checked_images[index] = file;
    }

    /// The file OpenImageIO should read for an image: its own file, or the encoded bytes of a
    /// bufferView or data: URI written to the texture store's temporary folder.
    std::string image_file_of(size_t index) {
        if (!m_info.image_files[index].empty()) return m_info.image_files[index];
        if (const auto it = m_written_images.find(index); it != m_written_images.end())
            return it->second;
        const tinygltf::Image& image = m_model.images[index];
        const std::string path = join_path("images", index);
        std::string mime_type;
        const uint8_t* data = nullptr;
        size_t size = 0;
        if (image.bufferView >= 0) {
            const tinygltf::BufferView& view = m_model.bufferViews[size_t(image.bufferView)];
            data = m_model.buffers[size_t(view.buffer)].data.data() + view.byteOffset;
            size = view.byteLength;
            mime_type = image.mimeType;
        } else if (const auto it = m_embedded.find(int(index)); it != m_embedded.end()) {
            data = it->second.bytes.data();
            size = it->second.bytes.size();
            mime_type = it->second.mime_type;
        }
        const std::string extension = image_extension(mime_type);
        if (!data || extension.empty()) {
            m_problems.add(m_file, path,
                           data ? "unsupported image type \"" + mime_type +
                                      "\"; expected "
                                      "image/png or image/jpeg"
                                : "the image holds no data");
            return "";
        }
        const fs::path dir = m_scene.textures->temp_dir();
        fs::path file;
        std::error_code ec;
        for (int k = 0;; ++k) {
            file = dir / ("gltf-image-" + std::to_string(k) + extension);
            if (!fs::exists(file, ec)) break;
        }
        std::ofstream out(file, std::ios::binary);
        out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
        out.close();
        if (!out) {
            m_problems.add(m_file, path, "cannot write the embedded image to " + file.string());
            return "";
        }
        return m_written_images[index] = file.string();
    }

    /// A gltf_pbr texture parameter, or null after reporting a problem with its image. `info`:
    /// the textureInfo's JSON, for its KHR_texture_transform (offset, rotation, scale and a
    /// texCoord that overrides the textureInfo's).
    json texture_param(int texture, int uv_set, json factor, bool srgb, int channel,
                       const json* info) {
        const tinygltf::Texture& t = m_model.textures[size_t(texture)];
        const std::string file = image_file(size_t(t.source));
        if (file.empty()) return nullptr;
        const tinygltf::Sampler* sampler =
            t.sampler >= 0 ? &m_model.samplers[size_t(t.sampler)] : nullptr;
        json v = {{"texture", file},
                  {"factor", std::move(factor)},
                  {"uv", uv_set},
                  {"wrap_s", wrap_name(sampler ? sampler->wrapS : kWrapRepeat)},
                  {"wrap_t", wrap_name(sampler ? sampler->wrapT : kWrapRepeat)},
                  {"colorspace", srgb ? "srgb" : "linear"}};
        if (channel >= 0) v["channel"] = channel;
        if (const json* tt =
                info ? find_member(*info, {"extensions", "KHR_texture_transform"}) : nullptr;
            tt && tt->is_object()) {
            json transform = json::object();
            if (const json* o = find_member(*tt, {"offset"})) transform["offset"] = *o;
            if (const json* sc = find_member(*tt, {"scale"})) transform["scale"] = *sc;
            // glTF gives radians; a texture object's rotation is in degrees, as every angle
            // of the scene format.
            if (const json* r = find_member(*tt, {"rotation"}); r && r->is_number())
                transform["rotation"] = r->get<double>() * 180.0 / 3.14159265358979323846;
            if (!transform.empty()) v["transform"] = transform;
            if (const json* tc = find_member(*tt, {"texCoord"}); tc && tc->is_number_integer())
                v["uv"] = *tc;
        }
        return v;
    }

    /// The JSON of material i's textureInfo at `keys` (e.g. pbrMetallicRoughness,
    /// baseColorTexture), or null.
    const json* texture_info(size_t material, std::initializer_list<const char*> keys) const {
        const json* j = &m_doc.at("materials").at(material);
        for (const char* k : keys) {
            j = find_member(*j, {k});
            if (!j) return nullptr;
        }
        return j;
    }

    std::shared_ptr<const BsdfPlugin> create_bsdf(const json& params, const std::string& path) {
        try {
            return std::dynamic_pointer_cast<const BsdfPlugin>(
                create_plugin("gltf_pbr", PluginKind::Bsdf, params, m_file, path, m_base_dir,
                              *m_scene.textures, m_problems));
        } catch (const InputError& e) {
            m_problems.add(m_file, path, e.what());
        }
        return nullptr;
    }

    void build_materials() {
        for (size_t i = 0; i < m_model.materials.size(); ++i) {
            const tinygltf::Material& gm = m_model.materials[i];
            const tinygltf::PbrMetallicRoughness& pbr = gm.pbrMetallicRoughness;
            const std::string path = join_path("materials", i);
            json params = json::object();
            const auto set = [&](const char* key, int texture, int uv, json factor, bool srgb,
                                 int channel, const json* info) {
                if (texture < 0) {
                    params[key] = std::move(factor);
                } else if (json v =
                               texture_param(texture, uv, std::move(factor), srgb, channel, info);
                           !v.is_null()) {
                    params[key] = std::move(v);
                }
            };
            set("base_color", pbr.baseColorTexture.index, pbr.baseColorTexture.texCoord,
                pbr.baseColorFactor, true, -1,
                texture_info(i, {"pbrMetallicRoughness", "baseColorTexture"}));
            const tinygltf::TextureInfo& mr = pbr.metallicRoughnessTexture;
            const json* mr_info =
                texture_info(i, {"pbrMetallicRoughness", "metallicRoughnessTexture"});
            set("metallic", mr.index, mr.texCoord, pbr.metallicFactor, false, 2, mr_info);
            set("roughness", mr.index, mr.texCoord, pbr.roughnessFactor, false, 1, mr_info);
            if (gm.occlusionTexture.index >= 0) {
                set("occlusion", gm.occlusionTexture.index, gm.occlusionTexture.texCoord, 1.0,
                    false, 0, texture_info(i, {"occlusionTexture"}));
                params["occlusion_strength"] = gm.occlusionTexture.strength;
            }
            set("emissive", gm.emissiveTexture.index, gm.emissiveTexture.texCoord,
                gm.emissiveFactor, true, -1, texture_info(i, {"emissiveTexture"}));
            const json* strength =
                find_member(m_doc.at("materials").at(i),
                            {"extensions", "KHR_materials_emissive_strength", "emissiveStrength"});
            if (strength) params["emissive_strength"] = *strength;

            Material m;
            m.name = gm.name.empty() ? "material " + std::to_string(i) : gm.name;
            m.double_sided = gm.doubleSided;
            m.alpha_mode = gm.alphaMode == "MASK"    ? AlphaMode::Mask
                           : gm.alphaMode == "BLEND" ? AlphaMode::Blend
                                                     : AlphaMode::Opaque;
            m.alpha_cutoff = float(gm.alphaCutoff);
            m.bsdf = create_bsdf(params, path);
            if (gm.normalTexture.index >= 0) {
                json normal = json::object();
                const tinygltf::NormalTextureInfo& nt = gm.normalTexture;
                if (json v = texture_param(nt.index, nt.texCoord, {1.0, 1.0, 1.0}, false, -1,
                                           texture_info(i, {"normalTexture"}));
                    !v.is_null()) {
                    normal["texture"] = std::move(v);
                    normal["scale"] = nt.scale;
                    try {
                        if (auto d = std::dynamic_pointer_cast<const DetailPlugin>(
                                create_plugin("normal_map", PluginKind::Detail, normal, m_file,
                                              join_path(path, "normalTexture"), m_base_dir,
                                              *m_scene.textures, m_problems)))
                            m.detail.push_back(std::move(d));
                    } catch (const InputError& e) {
                        m_problems.add(m_file, join_path(path, "normalTexture"), e.what());
                    }
                }
            }
            m_materials.push_back(std::move(m));
        }
    }

    AssetImport append() {
        AssetImport r;
        r.first_mesh = m_scene.meshes.size();
        r.first_material = m_scene.materials.size();
        r.first_camera = m_scene.cameras.size();
        r.first_light = m_scene.lights.size();
        for (Mesh& mesh : m_meshes) {
            mesh.material += int(r.first_material);
            m_scene.meshes.push_back(std::move(mesh));
        }
        for (Material& m : m_materials) m_scene.materials.push_back(std::move(m));
        for (Camera& c : m_cameras) m_scene.cameras.push_back(std::move(c));
        for (Light& l : m_lights) m_scene.lights.push_back(std::move(l));
        r.mesh_count = m_scene.meshes.size() - r.first_mesh;
        r.material_count = m_scene.materials.size() - r.first_material;
        r.camera_count = m_scene.cameras.size() - r.first_camera;
        r.light_count = m_scene.lights.size() - r.first_light;
        if (m_scene.source.empty()) m_scene.source = m_file;
        return r;
    }

    std::string m_file;
    std::string m_base_dir;
    mat4 m_transform;
    Scene& m_scene;
    ProblemList m_problems;
    json m_doc;
    gltf::DocumentInfo m_info;
    tinygltf::Model m_model;
    std::map<int, EmbeddedImage> m_embedded;
    std::map<size_t, std::string> m_written_images;
    std::map<size_t, std::string> m_checked_images;  ///< image_file's answers
    std::map<std::pair<size_t, size_t>, ObjectPrimitive> m_decoded;
    std::set<size_t> m_nan_reported;
    std::set<size_t> m_skipped_cameras;
    int m_default_material = -1;
    bool m_allow_missing_uv_sets = false;
    std::vector<Mesh> m_meshes;
    std::vector<Material> m_materials;
    std::vector<Camera> m_cameras;
    std::vector<Light> m_lights;
};

}  // namespace

AssetImport append_gltf(const std::string& path, const mat4& transform, Scene& scene) {
    return GltfLoader(path, transform, scene).run();
}

GltfDocument read_gltf_document(const std::string& path, bool allow_missing_uv_sets) {
    Scene scene;
    return GltfLoader(path, mat4(1.0f), scene).document(allow_missing_uv_sets);
}

}  // namespace relief
