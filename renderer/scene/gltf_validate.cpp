// renderer/scene/gltf_validate.cpp: the glTF document check. It runs on the parsed JSON
// before tinygltf sees it, because tinygltf 2.7 accepts many files the spec forbids and reads
// out of bounds on some (shared/reference/LOADER-HAZARDS.md). After it passes, every index,
// count and byte range the loader uses is known to be valid. Uris are checked, and the files
// they name approved, by gltf_uri.cpp.
#include <filesystem>
#include <limits>
#include <optional>
#include <set>

#include "renderer/math/math.h"
#include "renderer/scene/gltf_checker.h"
#include "renderer/scene/gltf_private.h"
#include "renderer/scene/gltf_uri.h"
#include "renderer/scene/json_reader.h"
#include "renderer/scene/scene.h"

namespace relief::gltf {

namespace fs = std::filesystem;
using nlohmann::json;

int component_size(int component_type) {
    switch (component_type) {
        case kByte:
        case kUnsignedByte:
            return 1;
        case kShort:
        case kUnsignedShort:
            return 2;
        case kUnsignedInt:
        case kFloat:
            return 4;
        default:
            return 0;
    }
}

int component_count(const std::string& type) {
    if (type == "SCALAR") return 1;
    if (type == "VEC2") return 2;
    if (type == "VEC3") return 3;
    if (type == "VEC4") return 4;
    if (type == "MAT2") return 4;
    if (type == "MAT3") return 9;
    if (type == "MAT4") return 16;
    return 0;
}

uint64_t element_size(const std::string& type, int component_type) {
    const uint64_t size = uint64_t(component_size(component_type));
    // Matrix columns start on 4-byte boundaries (spec 3.6.2.4 "Data Alignment").
    if (type == "MAT2" && size == 1) return 8;
    if (type == "MAT3" && size == 1) return 12;
    if (type == "MAT3" && size == 2) return 24;
    return size * uint64_t(component_count(type));
}

std::string describe(const json& v) {
    std::string s = v.dump(-1, ' ', false, json::error_handler_t::replace);
    if (s.size() > 48) s = s.substr(0, 45) + "...";
    return s;
}

namespace {

constexpr double kPiD = 3.14159265358979323846;

/// a * b + c without wrapping; false on overflow.
bool mul_add(uint64_t a, uint64_t b, uint64_t c, uint64_t& out) {
    const uint64_t max = std::numeric_limits<uint64_t>::max();
    if (a != 0 && b > (max - c) / a) return false;
    out = a * b + c;
    return true;
}

struct ViewInfo {
    bool ok = false;
    uint64_t length = 0;
    uint64_t stride = 0;
    uint64_t offset = 0;  ///< byteOffset into its buffer
};

struct AccessorInfo {
    bool ok = false;
    std::string type;
    int component_type = 0;
    bool normalized = false;
    uint64_t count = 0;
    int64_t view = -1;
};

/// A texture a material reads: where it is declared and which TEXCOORD set it uses.
struct UvUse {
    std::string path;
    uint64_t set = 0;
};

/// Whether a component format is allowed for an attribute semantic (spec 3.7.2.1, and
/// KHR_mesh_quantization when the file uses it).
bool attribute_format_allowed(const std::string& semantic, int ct, bool normalized,
                              bool quantized) {
    const bool unorm = normalized && (ct == kUnsignedByte || ct == kUnsignedShort);
    const bool small_int =
        ct == kByte || ct == kUnsignedByte || ct == kShort || ct == kUnsignedShort;
    const bool snorm = normalized && (ct == kByte || ct == kShort);
    if (semantic == "POSITION") return ct == kFloat || (quantized && small_int);
    if (semantic == "NORMAL" || semantic == "TANGENT") return ct == kFloat || (quantized && snorm);
    if (semantic.rfind("TEXCOORD_", 0) == 0)
        return ct == kFloat || unorm || (quantized && small_int);
    if (semantic.rfind("COLOR_", 0) == 0 || semantic.rfind("WEIGHTS_", 0) == 0)
        return ct == kFloat || unorm;
    if (semantic.rfind("JOINTS_", 0) == 0)
        return !normalized && (ct == kUnsignedByte || ct == kUnsignedShort);
    return true;
}

/// The accessor type an attribute semantic needs ("" = not checked).
std::vector<std::string> attribute_types(const std::string& semantic) {
    if (semantic == "POSITION" || semantic == "NORMAL") return {"VEC3"};
    if (semantic == "TANGENT") return {"VEC4"};
    if (semantic.rfind("TEXCOORD_", 0) == 0) return {"VEC2"};
    if (semantic.rfind("COLOR_", 0) == 0) return {"VEC3", "VEC4"};
    if (semantic.rfind("JOINTS_", 0) == 0 || semantic.rfind("WEIGHTS_", 0) == 0) return {"VEC4"};
    return {};
}

class DocumentChecker {
  public:
    DocumentChecker(const json& doc, const DocumentContext& ctx, DocumentInfo& info,
                    ProblemList& problems)
        : m_doc(doc),
          m_ctx(ctx),
          m_info(info),
          m_check(ctx.file, problems),
          m_uris(ctx, info, problems) {}

    void run() {
        for (const char* name :
             {"accessors", "animations", "buffers", "bufferViews", "cameras", "images", "materials",
              "meshes", "nodes", "samplers", "scenes", "skins", "textures"})
            m_sections[name] = &section(name);
        find_lights();
        check_asset();
        check_extensions();
        check_buffers();
        check_buffer_views();
        check_accessors();
        check_images();
        check_samplers();
        check_textures();
        check_materials();
        check_meshes();
        check_cameras();
        check_lights();
        check_nodes();
        check_scenes();
        check_skins();
        for_each("animations", [](const json&, auto&) {});
    }

  private:
    const json& section(const char* name) {
        static const json kEmpty = json::array();
        const auto it = m_doc.find(name);
        if (it == m_doc.end()) return kEmpty;
        if (!it->is_array()) {
            m_check.error(name, "expected an array, got " + describe(*it));
            return kEmpty;
        }
        return *it;
    }
    size_t count(const char* name) const { return m_sections.at(name)->size(); }

    /// Calls f(element, path) for each element of a top-level array that is an object.
    template <typename F>
    void for_each(const char* name, F&& f) {
        const json& list = *m_sections.at(name);
        for (size_t i = 0; i < list.size(); ++i) {
            const std::string path = join_path(name, i);
            if (!list[i].is_object())
                m_check.error(path, "expected an object, got " + describe(list[i]));
            else
                f(list[i], path);
        }
    }

    void find_lights() {
        static const json kEmpty = json::array();
        m_lights = &kEmpty;
        const json* ext = m_check.object(m_doc, "extensions", "");
        if (!ext) return;
        const json* khr = m_check.object(*ext, "KHR_lights_punctual", "extensions");
        if (!khr) return;
        const json* lights = m_check.array(*khr, "lights", "extensions.KHR_lights_punctual");
        if (lights) m_lights = lights;
    }

    void check_asset() {
        const json* asset = m_check.object(m_doc, "asset", "", true);
        if (!asset) return;
        const auto is_2x = [](const std::string& v) {
            if (v.size() < 3 || v.compare(0, 2, "2.") != 0) return false;
            return v.find_first_not_of("0123456789", 2) == std::string::npos;
        };
        if (const auto version = m_check.string(*asset, "version", "asset", true))
            if (!is_2x(*version))
                m_check.error("asset.version", "glTF version \"" + *version +
                                                   "\" is not supported; Relief reads 2.x");
        if (const auto min_version = m_check.string(*asset, "minVersion", "asset"))
            if (*min_version != "2.0")
                m_check.error("asset.minVersion",
                              "\"" + *min_version + "\" is newer than the glTF 2.0 Relief reads");
    }

    void check_extensions() {
        auto supported = [](const std::string& name) {
            return std::find(kSupportedExtensions.begin(), kSupportedExtensions.end(), name) !=
                   kSupportedExtensions.end();
        };
        if (const json* required = m_check.array(m_doc, "extensionsRequired", "")) {
            for (size_t i = 0; i < required->size(); ++i) {
                const json& e = (*required)[i];
                const std::string path = join_path("extensionsRequired", i);
                if (!e.is_string())
                    m_check.error(path, "expected a string, got " + describe(e));
                else if (const std::string name = e.get<std::string>();
                         name == "KHR_draco_mesh_compression" || name == "EXT_meshopt_compression")
                    m_check.error(path, "the file's geometry is compressed (" + name +
                                            "), which Relief does not decode; export it without "
                                            "compression (Blender: uncheck Compression)");
                else if (!supported(name))
                    m_check.error(path, "extension \"" + name +
                                            "\" is required but not supported; Relief supports " +
                                            join_names(kSupportedExtensions));
            }
        }
        if (const json* used = m_check.array(m_doc, "extensionsUsed", "")) {
            for (size_t i = 0; i < used->size(); ++i) {
                const json& e = (*used)[i];
                if (!e.is_string()) {
                    m_check.error(join_path("extensionsUsed", i),
                                  "expected a string, got " + describe(e));
                    continue;
                }
                const std::string name = e.get<std::string>();
                if (name == "KHR_mesh_quantization") m_quantized = true;
                if (!supported(name)) m_info.ignored_extensions.push_back(name);
            }
        }
    }

    void check_buffers() {
        m_buffer_length.assign(count("buffers"), 0);
        for_each("buffers", [&](const json& b, const std::string& path) {
            const size_t i = index_of(path);
            const auto length = m_check.uint(b, "byteLength", path, true, 1);
            const auto uri = m_check.string(b, "uri", path);
            m_check.string(b, "name", path);
            if (!length) return;
            const std::string uri_path = join_path(path, "uri");
            if (uri && uri->rfind("data:", 0) == 0) {
                const auto size = m_uris.check_data_uri(
                    *uri, uri_path, {"application/octet-stream", "application/gltf-buffer"});
                if (size && *size != *length)
                    m_check.error(join_path(path, "byteLength"),
                                  "is " + std::to_string(*length) + " but the data URI holds " +
                                      std::to_string(*size) + " bytes");
                else if (size)
                    m_buffer_length[i] = *length;
            } else if (uri) {
                const std::string file = m_uris.resolve_uri(*uri, uri_path);
                if (file.empty()) return;
                std::error_code ec;
                const uint64_t size = fs::file_size(file, ec);
                if (ec || size < *length) {
                    m_check.error(join_path(path, "byteLength"),
                                  "is " + std::to_string(*length) + " but " + file + " has " +
                                      std::to_string(ec ? 0 : size) + " bytes");
                    return;
                }
                m_uris.approve(*uri, file, true, *length, uri_path);
                m_buffer_length[i] = *length;
            } else if (m_ctx.glb && i == 0) {
                if (!m_ctx.has_bin_chunk)
                    m_check.error(path, "has no uri and the GLB file has no BIN chunk");
                else if (*length > m_ctx.bin_chunk_size)
                    m_check.error(join_path(path, "byteLength"),
                                  "is " + std::to_string(*length) + " but the GLB BIN chunk " +
                                      "holds " + std::to_string(m_ctx.bin_chunk_size) + " bytes");
                else
                    m_buffer_length[i] = *length;
            } else {
                m_check.error(uri_path, m_ctx.glb ? "required: only buffers[0] may use the GLB "
                                                    "BIN chunk"
                                                  : "required member is missing (only .glb "
                                                    "files may omit it)");
            }
        });
    }

    /// The index in a path "name[i]".
    static size_t index_of(const std::string& path) {
        return std::stoul(path.substr(path.rfind('[') + 1));
    }

    void check_buffer_views() {
        m_views.assign(count("bufferViews"), ViewInfo{});
        for_each("bufferViews", [&](const json& v, const std::string& path) {
            ViewInfo& view = m_views[index_of(path)];
            const auto buffer = m_check.index(v, "buffer", path, count("buffers"), "buffers", true);
            const auto length = m_check.uint(v, "byteLength", path, true, 1);
            const auto offset = m_check.uint(v, "byteOffset", path, false);
            const auto stride = m_check.uint(v, "byteStride", path, false, 4, 252);
            m_check.int_enum(v, "target", path, {34962, 34963});
            m_check.string(v, "name", path);
            if (stride && *stride % 4 != 0)
                m_check.error(join_path(path, "byteStride"),
                              "must be a multiple of 4, got " + std::to_string(*stride));
            if (!buffer || !length || (v.contains("byteOffset") && !offset) ||
                (v.contains("byteStride") && (!stride || *stride % 4 != 0)))
                return;
            const uint64_t buffer_length = m_buffer_length[*buffer];
            if (buffer_length == 0) return;  // the buffer itself was reported
            uint64_t end = 0;
            if (!mul_add(1, *length, offset.value_or(0), end) || end > buffer_length) {
                m_check.error(join_path(path, "byteLength"),
                              "bytes " + std::to_string(offset.value_or(0)) + " + " +
                                  std::to_string(*length) + " run past the end of buffers[" +
                                  std::to_string(*buffer) + "] (" + std::to_string(buffer_length) +
                                  " bytes)");
                return;
            }
            view = ViewInfo{true, *length, stride.value_or(0), offset.value_or(0)};
        });
    }

    /// Checks that `n` elements of `element` bytes at `offset` with `stride` fit in a view.
    bool fits(uint64_t view, uint64_t offset, uint64_t n, uint64_t element, uint64_t stride,
              const std::string& path, const std::string& what) {
        uint64_t end = 0;
        if (!mul_add(stride, n - 1, offset, end) || !mul_add(1, element, end, end) ||
            end > m_views[view].length) {
            m_check.error(path, what + " (" + std::to_string(n) + " x " + std::to_string(stride) +
                                    " bytes from offset " + std::to_string(offset) +
                                    ") does not fit in bufferViews[" + std::to_string(view) +
                                    "] (" + std::to_string(m_views[view].length) + " bytes)");
            return false;
        }
        return true;
    }

    void check_accessors() {
        m_accessors.assign(count("accessors"), AccessorInfo{});
        for_each("accessors", [&](const json& a, const std::string& path) {
            AccessorInfo& info = m_accessors[index_of(path)];
            const auto view =
                m_check.index(a, "bufferView", path, count("bufferViews"), "bufferViews");
            const auto offset = m_check.uint(a, "byteOffset", path, false);
            const auto ct = m_check.int_enum(
                a, "componentType", path,
                {kByte, kUnsignedByte, kShort, kUnsignedShort, kUnsignedInt, kFloat}, true);
            const bool normalized = m_check.boolean(a, "normalized", path).value_or(false);
            const auto n = m_check.uint(a, "count", path, true, 1);
            const auto type = m_check.string_enum(
                a, "type", path, {"SCALAR", "VEC2", "VEC3", "VEC4", "MAT2", "MAT3", "MAT4"}, true);
            m_check.string(a, "name", path);
            const size_t components = type ? size_t(component_count(*type)) : 0;
            m_check.numbers(a, "min", path, components);
            m_check.numbers(a, "max", path, components);
            bool ok = ct && n && type && (view || !a.contains("bufferView")) &&
                      (offset || !a.contains("byteOffset"));
            if (ct && normalized && (*ct == kFloat || *ct == kUnsignedInt)) {
                m_check.error(join_path(path, "normalized"),
                              "must not be true for FLOAT or UNSIGNED_INT components");
                ok = false;
            }
            if (!view && a.contains("byteOffset") && !a.contains("bufferView")) {
                m_check.error(join_path(path, "byteOffset"), "is only allowed with a bufferView");
                ok = false;
            }
            if (!ok) return;
            const uint64_t element = element_size(*type, int(*ct));
            if (view) {
                const ViewInfo& v = m_views[*view];
                if (!v.ok) return;
                if (v.stride != 0 && v.stride < element) {
                    m_check.error(join_path(join_path("bufferViews", *view), "byteStride"),
                                  "is " + std::to_string(v.stride) + " bytes, less than the " +
                                      std::to_string(element) + "-byte elements of " + path);
                    return;
                }
                // glTF 2.0, 3.6.2.4: an accessor's offset into its view, and into its buffer,
                // is a multiple of its component size (tinygltf reads misaligned data as is).
                const uint64_t component = element_size("SCALAR", int(*ct));
                if (offset.value_or(0) % component != 0) {
                    m_check.error(join_path(path, "byteOffset"),
                                  "is " + std::to_string(*offset) + ", not a multiple of the " +
                                      std::to_string(component) + "-byte component size");
                    return;
                }
                if ((v.offset + offset.value_or(0)) % component != 0) {
                    m_check.error(join_path(join_path("bufferViews", *view), "byteOffset"),
                                  "is " + std::to_string(v.offset) + ", so " + path +
                                      " starts at byte " +
                                      std::to_string(v.offset + offset.value_or(0)) +
                                      " of its buffer, not a multiple of its " +
                                      std::to_string(component) + "-byte component size");
                    return;
                }
                if (!fits(*view, offset.value_or(0), *n, element, v.stride ? v.stride : element,
                          join_path(path, "count"), "the accessor's data"))
                    return;
            } else if (*n > kMaxImplicitElements) {
                m_check.error(join_path(path, "count"), "is " + std::to_string(*n) +
                                                            "; an accessor without bufferView "
                                                            "may have at most " +
                                                            std::to_string(kMaxImplicitElements));
                return;
            }
            if (a.contains("sparse") && !check_sparse(a, path, *n, element)) return;
            info = AccessorInfo{true, *type, int(*ct), normalized, *n, view ? int64_t(*view) : -1};
        });
    }

    bool check_sparse(const json& a, const std::string& path, uint64_t n, uint64_t element) {
        const json* sparse = m_check.object(a, "sparse", path);
        if (!sparse) return false;
        const std::string sp = join_path(path, "sparse");
        const auto sn = m_check.uint(*sparse, "count", sp, true, 1, std::min(n, kMaxInt));
        const json* indices = m_check.object(*sparse, "indices", sp, true);
        const json* values = m_check.object(*sparse, "values", sp, true);
        if (!sn || !indices || !values) return false;
        const std::string ip = join_path(sp, "indices"), vp = join_path(sp, "values");
        const size_t views = count("bufferViews");
        const auto iv = m_check.index(*indices, "bufferView", ip, views, "bufferViews", true);
        const auto io = m_check.uint(*indices, "byteOffset", ip, false, 0, kMaxInt);
        const auto ict = m_check.int_enum(*indices, "componentType", ip,
                                          {kUnsignedByte, kUnsignedShort, kUnsignedInt}, true);
        const auto vv = m_check.index(*values, "bufferView", vp, views, "bufferViews", true);
        const auto vo = m_check.uint(*values, "byteOffset", vp, false, 0, kMaxInt);
        if (!iv || !ict || !vv || (indices->contains("byteOffset") && !io) ||
            (values->contains("byteOffset") && !vo) || !m_views[*iv].ok || !m_views[*vv].ok)
            return false;
        const uint64_t isize = uint64_t(component_size(int(*ict)));
        const bool indices_fit = fits(*iv, io.value_or(0), *sn, isize, isize,
                                      join_path(ip, "byteOffset"), "the sparse indices");
        const bool values_fit = fits(*vv, vo.value_or(0), *sn, element, element,
                                     join_path(vp, "byteOffset"), "the sparse values");
        return indices_fit && values_fit;
    }

    void check_images() {
        m_info.image_files.assign(count("images"), "");
        for_each("images", [&](const json& img, const std::string& path) {
            const size_t i = index_of(path);
            const auto uri = m_check.string(img, "uri", path);
            const auto view =
                m_check.index(img, "bufferView", path, count("bufferViews"), "bufferViews");
            m_check.string(img, "mimeType", path);
            m_check.string(img, "name", path);
            if (img.contains("uri") && img.contains("bufferView")) {
                m_check.error(path, "has both uri and bufferView; exactly one is allowed");
            } else if (!img.contains("uri") && !img.contains("bufferView")) {
                m_check.error(path, "needs a uri or a bufferView");
            } else if (view && !img.contains("mimeType")) {
                m_check.error(join_path(path, "mimeType"),
                              "required member is missing (the image is in a bufferView)");
            } else if (uri && uri->rfind("data:", 0) == 0) {
                m_uris.check_data_uri(*uri, join_path(path, "uri"),
                                      {"image/png", "image/jpeg", "image/bmp", "image/gif"});
            } else if (uri) {
                const std::string file = m_uris.resolve_uri(*uri, join_path(path, "uri"));
                if (file.empty()) return;
                m_uris.approve(*uri, file, false, 0, join_path(path, "uri"));
                m_info.image_files[i] = file;
            }
        });
    }

    void check_samplers() {
        for_each("samplers", [&](const json& s, const std::string& path) {
            m_check.int_enum(s, "magFilter", path, {9728, 9729});
            m_check.int_enum(s, "minFilter", path, {9728, 9729, 9984, 9985, 9986, 9987});
            m_check.int_enum(s, "wrapS", path, {33071, 33648, 10497});
            m_check.int_enum(s, "wrapT", path, {33071, 33648, 10497});
            m_check.string(s, "name", path);
        });
    }

    void check_textures() {
        m_texture_has_source.assign(count("textures"), false);
        for_each("textures", [&](const json& t, const std::string& path) {
            m_check.index(t, "sampler", path, count("samplers"), "samplers");
            const auto source = m_check.index(t, "source", path, count("images"), "images");
            m_check.string(t, "name", path);
            m_texture_has_source[index_of(path)] = source.has_value();
        });
    }

    /// Checks a textureInfo member and records its uv set; returns it (nullptr if absent/bad).
    const json* check_texture_info(const json& obj, const char* key, const std::string& path,
                                   std::vector<UvUse>& uses) {
        const json* info = m_check.object(obj, key, path);
        if (!info) return nullptr;
        const std::string p = join_path(path, key);
        const auto index = m_check.index(*info, "index", p, count("textures"), "textures", true);
        auto set = m_check.uint(*info, "texCoord", p, false, 0, kMaxInt);
        // KHR_texture_transform: two-number offset and scale, a rotation, and a texCoord that
        // overrides the textureInfo's (the uv set the texture then reads).
        if (const json* ext = m_check.object(*info, "extensions", p)) {
            const std::string ep = join_path(p, "extensions");
            if (const json* t = m_check.object(*ext, "KHR_texture_transform", ep)) {
                const std::string tp = join_path(ep, "KHR_texture_transform");
                m_check.numbers(*t, "offset", tp, 2);
                m_check.numbers(*t, "scale", tp, 2);
                m_check.number(*t, "rotation", tp, false);
                if (const auto over = m_check.uint(*t, "texCoord", tp, false, 0, kMaxInt)) {
                    set = over;
                    if (*over >= uint64_t(kMaxUvSets)) {
                        m_check.error(join_path(tp, "texCoord"),
                                      "TEXCOORD_" + std::to_string(*over) + " is beyond the " +
                                          std::to_string(kMaxUvSets) + " UV sets Relief keeps");
                        return info;
                    }
                    uses.push_back(UvUse{join_path(tp, "texCoord"), *over});
                    if (index && !m_texture_has_source[*index])
                        m_check.error(join_path(p, "index"),
                                      "textures[" + std::to_string(*index) +
                                          "] has no usable source image (only PNG/JPEG sources "
                                          "are read)");
                    return info;
                }
            }
        }
        if (index && !m_texture_has_source[*index])
            m_check.error(join_path(p, "index"),
                          "textures[" + std::to_string(*index) +
                              "] has no usable source image (only PNG/JPEG sources are read)");
        if (set && *set >= uint64_t(kMaxUvSets)) {
            m_check.error(join_path(p, "texCoord"),
                          "TEXCOORD_" + std::to_string(*set) + " is beyond the " +
                              std::to_string(kMaxUvSets) + " UV sets Relief keeps");
            return info;
        }
        uses.push_back(UvUse{p, set.value_or(0)});
        return info;
    }

    void check_materials() {
        m_material_uvs.assign(count("materials"), {});
        for_each("materials", [&](const json& m, const std::string& path) {
            std::vector<UvUse>& uses = m_material_uvs[index_of(path)];
            m_check.string(m, "name", path);
            if (const json* pbr = m_check.object(m, "pbrMetallicRoughness", path)) {
                const std::string pp = join_path(path, "pbrMetallicRoughness");
                m_check.numbers(*pbr, "baseColorFactor", pp, 4, Range::closed(0, 1));
                m_check.number(*pbr, "metallicFactor", pp, false, Range::closed(0, 1));
                m_check.number(*pbr, "roughnessFactor", pp, false, Range::closed(0, 1));
                check_texture_info(*pbr, "baseColorTexture", pp, uses);
                check_texture_info(*pbr, "metallicRoughnessTexture", pp, uses);
            }
            if (const json* normal = check_texture_info(m, "normalTexture", path, uses))
                m_check.number(*normal, "scale", join_path(path, "normalTexture"), false);
            if (const json* occlusion = check_texture_info(m, "occlusionTexture", path, uses))
                m_check.number(*occlusion, "strength", join_path(path, "occlusionTexture"), false,
                               Range::closed(0, 1));
            check_texture_info(m, "emissiveTexture", path, uses);
            m_check.numbers(m, "emissiveFactor", path, 3, Range::closed(0, 1));
            m_check.string_enum(m, "alphaMode", path, {"OPAQUE", "MASK", "BLEND"});
            m_check.number(m, "alphaCutoff", path, false, Range::at_least(0));
            m_check.boolean(m, "doubleSided", path);
            if (const json* ext = m_check.object(m, "extensions", path)) {
                const std::string ep = join_path(path, "extensions");
                if (const json* es = m_check.object(*ext, "KHR_materials_emissive_strength", ep))
                    m_check.number(*es, "emissiveStrength",
                                   join_path(ep, "KHR_materials_emissive_strength"), false,
                                   Range::at_least(0));
            }
        });
    }

    /// The vertex count of a primitive's POSITION accessor, when it is a valid one.
    std::optional<uint64_t> position_count(const json& attributes) const {
        const auto it = attributes.find("POSITION");
        if (it == attributes.end() || !it->is_number_unsigned() ||
            it->get<uint64_t>() >= count("accessors") || !m_accessors[it->get<uint64_t>()].ok)
            return std::nullopt;
        return m_accessors[it->get<uint64_t>()].count;
    }

    void check_attributes(const json& attributes, const std::string& path) {
        const size_t n = count("accessors");
        const std::optional<uint64_t> position_count = this->position_count(attributes);
        for (const auto& [semantic, value] : attributes.items()) {
            const std::string p = join_path(path, semantic);
            const auto index = m_check.index_value(value, p, n, "accessors");
            if (!index || !m_accessors[*index].ok) continue;
            const AccessorInfo& a = m_accessors[*index];
            const std::vector<std::string> types = attribute_types(semantic);
            if (!types.empty() && std::find(types.begin(), types.end(), a.type) == types.end())
                m_check.error(p, "accessors[" + std::to_string(*index) + "] has type " + a.type +
                                     "; " + semantic + " needs " + types[0]);
            else if (!attribute_format_allowed(semantic, a.component_type, a.normalized,
                                               m_quantized))
                m_check.error(p, "accessors[" + std::to_string(*index) + "] has componentType " +
                                     std::to_string(a.component_type) +
                                     (a.normalized ? " (normalized)" : "") +
                                     ", which glTF does not allow for " + semantic);
            else if (position_count && a.count != *position_count)
                m_check.error(p, "accessors[" + std::to_string(*index) + "] has " +
                                     std::to_string(a.count) + " elements but POSITION has " +
                                     std::to_string(*position_count));
        }
        check_attribute_sets(attributes, path);
    }

    /// Indexed semantics (TEXCOORD_n, COLOR_n, JOINTS_n, WEIGHTS_n) number their sets from 0
    /// without gaps (spec 3.7.2.1): a mesh with TEXCOORD_1 alone has no set 0 to read.
    void check_attribute_sets(const json& attributes, const std::string& path) {
        for (const std::string prefix : {"TEXCOORD_", "COLOR_", "JOINTS_", "WEIGHTS_"}) {
            std::set<uint64_t> sets;
            for (const auto& [semantic, value] : attributes.items()) {
                if (semantic.rfind(prefix, 0) != 0) continue;
                const std::string digits = semantic.substr(prefix.size());
                const bool number = !digits.empty() && digits.size() <= 9 &&
                                    std::all_of(digits.begin(), digits.end(),
                                                [](char c) { return c >= '0' && c <= '9'; }) &&
                                    (digits == "0" || digits[0] != '0');
                if (!number) {
                    m_check.error(join_path(path, semantic), "not a glTF attribute: " + prefix +
                                                                 "n needs a set number n "
                                                                 "(0, 1, 2, ...)");
                    continue;
                }
                sets.insert(std::stoull(digits));
            }
            uint64_t expected = 0;
            for (const uint64_t set : sets) {
                if (set != expected) {
                    m_check.error(join_path(path, prefix + std::to_string(set)),
                                  "is given without " + prefix + std::to_string(expected) +
                                      "; a primitive's " + prefix +
                                      "n sets start at 0 and have no "
                                      "gaps (glTF 2.0, 3.7.2.1)");
                    break;
                }
                ++expected;
            }
        }
    }

    /// A morph target's attribute (spec 3.7.2.2): displacements of the base attribute, one per
    /// vertex (POSITION, NORMAL and TANGENT as VEC3, TEXCOORD_n as VEC2, COLOR_n as VEC3 or
    /// VEC4). Relief renders the base mesh, but `tangents --write` copies targets per vertex.
    void check_target_accessor(size_t index, const std::string& semantic, const json* attributes,
                               const std::string& path) {
        const AccessorInfo& a = m_accessors[index];
        const std::string what = "accessors[" + std::to_string(index) + "]";
        // As the base attribute's, but a tangent's displacement has no handedness w.
        const bool allowed = semantic == "POSITION" || semantic == "NORMAL" ||
                             semantic == "TANGENT" || semantic.rfind("TEXCOORD_", 0) == 0 ||
                             semantic.rfind("COLOR_", 0) == 0;
        const std::vector<std::string> types =
            semantic == "TANGENT" ? std::vector<std::string>{"VEC3"} : attribute_types(semantic);
        if (!allowed) {
            m_check.error(path,
                          "is not a morph target attribute (POSITION, NORMAL, TANGENT, "
                          "TEXCOORD_n, COLOR_n)");
            return;
        }
        if (std::find(types.begin(), types.end(), a.type) == types.end()) {
            m_check.error(path, what + " has type " + a.type + "; a " + semantic +
                                    " morph target needs " + types[0]);
            return;
        }
        const std::optional<uint64_t> vertices =
            attributes ? position_count(*attributes) : std::nullopt;
        if (vertices && a.count != *vertices)
            m_check.error(path, what + " has " + std::to_string(a.count) +
                                    " elements but POSITION has " + std::to_string(*vertices));
    }

    void check_primitive(const json& prim, const std::string& path) {
        const json* attributes = m_check.object(prim, "attributes", path, true);
        const auto indices = m_check.index(prim, "indices", path, count("accessors"), "accessors");
        const auto material =
            m_check.index(prim, "material", path, count("materials"), "materials");
        const auto mode = m_check.int_enum(prim, "mode", path, {0, 1, 2, 3, 4, 5, 6});
        if (const json* targets = m_check.array(prim, "targets", path)) {
            for (size_t t = 0; t < targets->size(); ++t) {
                const std::string tp = join_path(join_path(path, "targets"), t);
                if (!(*targets)[t].is_object()) {
                    m_check.error(tp, "expected an object, got " + describe((*targets)[t]));
                    continue;
                }
                if ((*targets)[t].empty())
                    m_check.error(tp, "a morph target names at least one attribute");
                for (const auto& [semantic, value] : (*targets)[t].items()) {
                    const std::string sp = join_path(tp, semantic);
                    const auto index =
                        m_check.index_value(value, sp, count("accessors"), "accessors");
                    if (index && m_accessors[*index].ok)
                        check_target_accessor(*index, semantic, attributes, sp);
                }
            }
        }
        if (!attributes) return;
        const std::string ap = join_path(path, "attributes");
        if (!attributes->contains("POSITION"))
            m_check.error(ap, "POSITION is missing; Relief needs vertex positions");
        check_attributes(*attributes, ap);
        if (indices && m_accessors[*indices].ok) {
            const AccessorInfo& a = m_accessors[*indices];
            const std::string ip = join_path(path, "indices");
            if (a.type != "SCALAR" || a.normalized ||
                (a.component_type != kUnsignedByte && a.component_type != kUnsignedShort &&
                 a.component_type != kUnsignedInt))
                m_check.error(ip, "accessors[" + std::to_string(*indices) +
                                      "] must be SCALAR with UNSIGNED_BYTE, UNSIGNED_SHORT or "
                                      "UNSIGNED_INT components (not normalized)");
            else if (a.view >= 0 && m_views[size_t(a.view)].stride != 0)
                m_check.error(join_path(join_path("bufferViews", size_t(a.view)), "byteStride"),
                              "must not be defined for index data (" + ip + ")");
        }
        const bool triangles = !mode || *mode >= 4;
        if (!material || !triangles) return;
        for (const UvUse& use : m_material_uvs[*material]) {
            const std::string name = "TEXCOORD_" + std::to_string(use.set);
            if (!attributes->contains(name) && !m_ctx.allow_missing_uv_sets)
                m_check.error(ap, name + " is missing but " + use.path + " reads it");
        }
    }

    void check_meshes() {
        for_each("meshes", [&](const json& mesh, const std::string& path) {
            m_check.string(mesh, "name", path);
            m_check.numbers(mesh, "weights", path, 0);
            const json* primitives = m_check.array(mesh, "primitives", path, true, 1);
            if (!primitives) return;
            for (size_t j = 0; j < primitives->size(); ++j) {
                const std::string pp = join_path(join_path(path, "primitives"), j);
                if (!(*primitives)[j].is_object())
                    m_check.error(pp, "expected an object, got " + describe((*primitives)[j]));
                else
                    check_primitive((*primitives)[j], pp);
            }
            // Every primitive has as many morph targets as the mesh has weights (3.7.2.2).
            std::optional<size_t> targets;
            for (size_t j = 0; j < primitives->size(); ++j) {
                const json& prim = (*primitives)[j];
                const auto it = prim.is_object() ? prim.find("targets") : prim.end();
                const size_t n = it != prim.end() && it->is_array() ? it->size() : 0;
                if (!targets) {
                    targets = n;
                } else if (n != *targets) {
                    m_check.error(join_path(join_path(path, "primitives"), j),
                                  "has " + std::to_string(n) +
                                      " morph targets but primitive 0 has " +
                                      std::to_string(*targets) +
                                      "; every primitive of a mesh has the same number");
                    break;
                }
            }
            const auto weights = mesh.find("weights");
            if (targets && weights != mesh.end() && weights->is_array() &&
                weights->size() != *targets)
                m_check.error(join_path(path, "weights"), "has " + std::to_string(weights->size()) +
                                                              " values but the mesh has " +
                                                              std::to_string(*targets) +
                                                              " morph targets");
        });
    }

    void check_cameras() {
        for_each("cameras", [&](const json& cam, const std::string& path) {
            m_check.string(cam, "name", path);
            const auto type =
                m_check.string_enum(cam, "type", path, {"perspective", "orthographic"}, true);
            if (!type) return;
            const json* p = m_check.object(cam, type->c_str(), path, true);
            if (!p) return;
            const std::string pp = join_path(path, *type);
            std::optional<double> znear, zfar;
            if (*type == "perspective") {
                m_check.number(*p, "yfov", pp, true, Range::open(0, kPiD));
                m_check.number(*p, "aspectRatio", pp, false, Range::above(0));
                znear = m_check.number(*p, "znear", pp, true, Range::above(0));
                zfar = m_check.number(*p, "zfar", pp, false, Range::above(0));
            } else {
                for (const char* key : {"xmag", "ymag"})
                    if (const auto mag = m_check.number(*p, key, pp, true); mag && *mag == 0)
                        m_check.error(join_path(pp, key), "must not be zero");
                znear = m_check.number(*p, "znear", pp, true, Range::at_least(0));
                zfar = m_check.number(*p, "zfar", pp, true, Range::above(0));
            }
            if (znear && zfar && *zfar <= *znear)
                m_check.error(
                    join_path(pp, "zfar"),
                    "must be greater than znear (" + format_number(*znear, kMessageDigits) + ")");
        });
    }

    void check_lights() {
        const std::string base = "extensions.KHR_lights_punctual.lights";
        for (size_t i = 0; i < m_lights->size(); ++i) {
            const json& light = (*m_lights)[i];
            const std::string path = join_path(base, i);
            if (!light.is_object()) {
                m_check.error(path, "expected an object, got " + describe(light));
                continue;
            }
            m_check.string(light, "name", path);
            const auto type =
                m_check.string_enum(light, "type", path, {"directional", "point", "spot"}, true);
            m_check.numbers(light, "color", path, 3, Range::closed(0, 1));
            m_check.number(light, "intensity", path, false, Range::at_least(0));
            m_check.number(light, "range", path, false, Range::above(0));
            if (type != "spot") continue;
            const json* spot = m_check.object(light, "spot", path, true);
            if (!spot) continue;
            const std::string sp = join_path(path, "spot");
            const auto inner =
                m_check.number(*spot, "innerConeAngle", sp, false, Range::closed(0, kPiD / 2));
            const auto outer =
                m_check.number(*spot, "outerConeAngle", sp, false, Range::closed(0, kPiD / 2));
            const bool inner_ok = inner || !spot->contains("innerConeAngle");
            const bool outer_ok = outer || !spot->contains("outerConeAngle");
            if (inner_ok && outer_ok && inner.value_or(0) >= outer.value_or(kPiD / 4))
                m_check.error(join_path(sp, "innerConeAngle"),
                              "must be less than outerConeAngle (" +
                                  format_number(inner.value_or(0), kMessageDigits) + " >= " +
                                  format_number(outer.value_or(kPiD / 4), kMessageDigits) + ")");
        }
    }

    void check_nodes() {
        const size_t n = count("nodes");
        m_parent.assign(n, -1);
        for_each("nodes", [&](const json& node, const std::string& path) {
            const size_t i = index_of(path);
            m_check.string(node, "name", path);
            m_check.index(node, "camera", path, count("cameras"), "cameras");
            m_check.index(node, "mesh", path, count("meshes"), "meshes");
            m_check.index(node, "skin", path, count("skins"), "skins");
            if (m_check.numbers(node, "matrix", path, 16) && node.contains("matrix")) {
                // Column-major: elements 3, 7, 11 and 15 are the last row, which the spec's
                // requirement that a matrix decompose into TRS makes (0, 0, 0, 1).
                const json& m = node["matrix"];
                if (m[3].get<double>() != 0.0 || m[7].get<double>() != 0.0 ||
                    m[11].get<double>() != 0.0 || m[15].get<double>() != 1.0)
                    m_check.error(join_path(path, "matrix"),
                                  "its last row is (" + describe(m[3]) + ", " + describe(m[7]) +
                                      ", " + describe(m[11]) + ", " + describe(m[15]) +
                                      "), not (0, 0, 0, 1): a node matrix must be affine");
            }
            m_check.numbers(node, "translation", path, 3);
            m_check.numbers(node, "scale", path, 3);
            m_check.numbers(node, "weights", path, 0);
            if (m_check.numbers(node, "rotation", path, 4, Range::closed(-1, 1)) &&
                node.contains("rotation")) {
                double len2 = 0;
                for (const json& q : node["rotation"]) len2 += q.get<double>() * q.get<double>();
                if (!(len2 > 1e-12))
                    m_check.error(join_path(path, "rotation"), "is not a unit quaternion");
            }
            if (node.contains("matrix") && (node.contains("translation") ||
                                            node.contains("rotation") || node.contains("scale")))
                m_check.error(join_path(path, "matrix"),
                              "a node has a matrix or translation/rotation/scale, not both");
            if (const json* ext = m_check.object(node, "extensions", path)) {
                const std::string ep = join_path(path, "extensions");
                if (const json* light = m_check.object(*ext, "KHR_lights_punctual", ep))
                    m_check.index(*light, "light", join_path(ep, "KHR_lights_punctual"),
                                  m_lights->size(), "lights", true);
            }
            const json* children = m_check.array(node, "children", path);
            if (!children) return;
            const std::string cp = join_path(path, "children");
            for (size_t k = 0; k < children->size(); ++k) {
                const auto child =
                    m_check.index_value((*children)[k], join_path(cp, k), n, "nodes");
                if (!child) continue;
                if (*child == i)
                    m_check.error(cp, "nodes[" + std::to_string(i) + "] lists itself as a child");
                else if (m_parent[*child] >= 0)
                    m_check.error(cp, "nodes[" + std::to_string(*child) +
                                          "] already has a "
                                          "parent, nodes[" +
                                          std::to_string(m_parent[*child]) +
                                          "]; a node may have only one");
                else
                    m_parent[*child] = int64_t(i);
            }
        });
        find_cycles();
    }

    /// With one parent per node, a cycle is a loop of parent links; report each once.
    void find_cycles() {
        std::vector<int> state(m_parent.size(), 0);  // 0 new, 1 on the current walk, 2 done
        for (size_t start = 0; start < m_parent.size(); ++start) {
            std::vector<size_t> walk;
            int64_t v = int64_t(start);
            while (v >= 0 && state[size_t(v)] == 0) {
                state[size_t(v)] = 1;
                walk.push_back(size_t(v));
                v = m_parent[size_t(v)];
            }
            if (v >= 0 && state[size_t(v)] == 1) {
                const int64_t p = m_parent[size_t(v)];
                m_check.error(join_path(join_path("nodes", size_t(p)), "children"),
                              "nodes[" + std::to_string(v) +
                                  "] is its own ancestor: the node "
                                  "hierarchy has a cycle");
            }
            for (size_t w : walk) state[w] = 2;
        }
    }

    void check_scenes() {
        for_each("scenes", [&](const json& scene, const std::string& path) {
            m_check.string(scene, "name", path);
            const json* nodes = m_check.array(scene, "nodes", path);
            if (!nodes) return;
            const std::string np = join_path(path, "nodes");
            std::set<uint64_t> seen;
            for (size_t k = 0; k < nodes->size(); ++k) {
                const auto node =
                    m_check.index_value((*nodes)[k], join_path(np, k), count("nodes"), "nodes");
                if (!node) continue;
                if (!seen.insert(*node).second)
                    m_check.error(np, "lists nodes[" + std::to_string(*node) + "] twice");
                else if (m_parent[*node] >= 0)
                    m_check.error(np, "nodes[" + std::to_string(*node) + "] is not a root: it " +
                                          "is a child of nodes[" + std::to_string(m_parent[*node]) +
                                          "]");
            }
        });
        m_check.index(m_doc, "scene", "", count("scenes"), "scenes");
        m_check.array(m_doc, "scenes", "", false, 1);  // defined, then not empty
    }

    /// Skins are not rendered (Relief draws the bind pose), but their references must hold:
    /// joints and skeleton are nodes, inverseBindMatrices a MAT4 accessor with one per joint.
    void check_skins() {
        for_each("skins", [&](const json& skin, const std::string& path) {
            const json* joints = m_check.array(skin, "joints", path, true, 1);
            if (joints)
                for (size_t k = 0; k < joints->size(); ++k)
                    m_check.index_value((*joints)[k], join_path(join_path(path, "joints"), k),
                                        count("nodes"), "nodes");
            m_check.index(skin, "skeleton", path, count("nodes"), "nodes");
            const auto ibm =
                m_check.index(skin, "inverseBindMatrices", path, count("accessors"), "accessors");
            if (!ibm || !m_accessors[*ibm].ok) return;
            const AccessorInfo& a = m_accessors[*ibm];
            const std::string ip = join_path(path, "inverseBindMatrices");
            if (a.type != "MAT4" || a.component_type != kFloat)
                m_check.error(ip, "accessors[" + std::to_string(*ibm) +
                                      "] must be MAT4 of FLOAT, got " + a.type);
            else if (joints && a.count < joints->size())
                m_check.error(ip, "accessors[" + std::to_string(*ibm) + "] has " +
                                      std::to_string(a.count) + " matrices for " +
                                      std::to_string(joints->size()) + " joints");
        });
    }

    const json& m_doc;
    const DocumentContext& m_ctx;
    DocumentInfo& m_info;
    Checker m_check;
    UriChecker m_uris;
    std::map<std::string, const json*> m_sections;
    const json* m_lights = nullptr;
    bool m_quantized = false;
    std::vector<uint64_t> m_buffer_length;  ///< 0 = unusable
    std::vector<ViewInfo> m_views;
    std::vector<AccessorInfo> m_accessors;
    std::vector<bool> m_texture_has_source;
    std::vector<std::vector<UvUse>> m_material_uvs;
    std::vector<int64_t> m_parent;
};

}  // namespace

void check_document(const json& doc, const DocumentContext& ctx, DocumentInfo& info,
                    ProblemList& problems) {
    if (!doc.is_object()) {
        problems.add(ctx.file, "", "the glTF JSON must be an object, got " + describe(doc));
        return;
    }
    DocumentChecker(doc, ctx, info, problems).run();
}

}  // namespace relief::gltf
