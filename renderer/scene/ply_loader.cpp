// renderer/scene/ply_loader.cpp: a PLY reader of Relief's own (the format as Greg Turk's
// description of 1994 gives it), bounded against hostile input: every count is checked against
// the bytes left before anything is allocated.
#include "renderer/scene/ply_loader.h"

#include <bit>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>

#include "renderer/scene/json_reader.h"
#include "renderer/shading/plugin.h"

namespace relief {

namespace {

namespace fs = std::filesystem;

constexpr uint64_t kMaxFileSize = 1ull << 32;  // 4 GiB
constexpr size_t kMaxHeader = 1 << 20;         // header bytes
constexpr uint64_t kMaxPolygon = 1 << 16;      // vertices of one face
constexpr uint64_t kMaxElementCount = 0xFFFFFFFFull;

enum class Format { Ascii, Little, Big };
enum class Type { Int8, Uint8, Int16, Uint16, Int32, Uint32, Float32, Float64 };

std::optional<Type> type_named(std::string_view s) {
    if (s == "char" || s == "int8") return Type::Int8;
    if (s == "uchar" || s == "uint8") return Type::Uint8;
    if (s == "short" || s == "int16") return Type::Int16;
    if (s == "ushort" || s == "uint16") return Type::Uint16;
    if (s == "int" || s == "int32") return Type::Int32;
    if (s == "uint" || s == "uint32") return Type::Uint32;
    if (s == "float" || s == "float32") return Type::Float32;
    if (s == "double" || s == "float64") return Type::Float64;
    return std::nullopt;
}

size_t type_size(Type t) {
    switch (t) {
        case Type::Int8:
        case Type::Uint8:
            return 1;
        case Type::Int16:
        case Type::Uint16:
            return 2;
        case Type::Int32:
        case Type::Uint32:
        case Type::Float32:
            return 4;
        case Type::Float64:
            return 8;
    }
    return 1;
}

bool is_integer(Type t) { return t != Type::Float32 && t != Type::Float64; }

/// The largest value of an unsigned integer type (colour normalisation), 1 for the others.
double type_max(Type t) {
    return t == Type::Uint8    ? 255.0
           : t == Type::Uint16 ? 65535.0
           : t == Type::Uint32 ? 4294967295.0
           : t == Type::Int8   ? 127.0
           : t == Type::Int16  ? 32767.0
           : t == Type::Int32  ? 2147483647.0
                               : 1.0;
}

struct Property {
    std::string name;
    Type type = Type::Float32;
    bool list = false;
    Type count_type = Type::Uint8;
};

struct Element {
    std::string name;
    uint64_t count = 0;
    std::vector<Property> properties;
    size_t header_line = 0;
    int find(std::string_view wanted) const {
        for (size_t i = 0; i < properties.size(); ++i)
            if (!properties[i].list && properties[i].name == wanted) return int(i);
        return -1;
    }
};

std::vector<std::string_view> split(std::string_view line) {
    std::vector<std::string_view> words;
    size_t i = 0;
    while (i < line.size()) {
        while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
        const size_t start = i;
        while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
        if (i > start) words.push_back(line.substr(start, i - start));
    }
    return words;
}

/// Reads the body value by value, in the file's format; errors name the line (ascii) or the
/// element and item (binary).
class Body {
  public:
    Body(std::string_view bytes, size_t offset, Format format, size_t first_line,
         const std::string& file)
        : m_bytes(bytes), m_pos(offset), m_format(format), m_line(first_line), m_file(file) {}

    void at(const Element& e, uint64_t item) {
        m_element = &e;
        m_item = item;
    }

    double value(Type t) {
        if (m_format == Format::Ascii) return ascii_value(t);
        const size_t n = type_size(t);
        if (m_bytes.size() - m_pos < n) fail("the file ends inside the data");
        unsigned char b[8];
        std::memcpy(b, m_bytes.data() + m_pos, n);
        m_pos += n;
        if (m_format == Format::Big) std::reverse(b, b + n);
        switch (t) {
            case Type::Int8:
                return double(int8_t(b[0]));
            case Type::Uint8:
                return double(b[0]);
            case Type::Int16:
                return double(load<int16_t>(b));
            case Type::Uint16:
                return double(load<uint16_t>(b));
            case Type::Int32:
                return double(load<int32_t>(b));
            case Type::Uint32:
                return double(load<uint32_t>(b));
            case Type::Float32:
                return double(load<float>(b));
            case Type::Float64:
                return load<double>(b);
        }
        return 0.0;
    }

    /// Bytes left, for bounds on counts before allocating.
    size_t left() const { return m_bytes.size() - m_pos; }

    [[noreturn]] void fail(const std::string& message) const {
        throw InputError(Location{m_file, where()}, message);
    }

    std::string where() const {
        if (m_format == Format::Ascii) return "line " + std::to_string(m_line);
        return m_element ? "element " + m_element->name + " " + std::to_string(m_item) : "data";
    }

  private:
    template <class T>
    static T load(const unsigned char* b) {
        T v;
        std::memcpy(&v, b, sizeof(T));
        return v;
    }

    double ascii_value(Type t) {
        while (m_pos < m_bytes.size() && (m_bytes[m_pos] == ' ' || m_bytes[m_pos] == '\t' ||
                                          m_bytes[m_pos] == '\r' || m_bytes[m_pos] == '\n')) {
            if (m_bytes[m_pos] == '\n') ++m_line;
            ++m_pos;
        }
        if (m_pos >= m_bytes.size()) fail("the file ends inside the data");
        const char* begin = m_bytes.data() + m_pos;
        const char* end = m_bytes.data() + m_bytes.size();
        double v = 0.0;
        const auto [ptr, ec] = std::from_chars(begin, end, v);
        if (ec == std::errc::result_out_of_range) fail("a number out of range");
        if (ec != std::errc() || (ptr < end && !std::isspace(static_cast<unsigned char>(*ptr))))
            fail("expected a number, got \"" +
                 std::string(begin, size_t(std::min<ptrdiff_t>(end - begin, 20))) + "\"");
        if (is_integer(t) && v != std::floor(v))
            fail("expected an integer, got " + std::string(begin, size_t(ptr - begin)));
        m_pos = size_t(ptr - m_bytes.data());
        return v;
    }

    std::string_view m_bytes;
    size_t m_pos;
    Format m_format;
    size_t m_line;
    const std::string& m_file;
    const Element* m_element = nullptr;
    uint64_t m_item = 0;
};

}  // namespace

ObjectMesh parse_ply(std::string_view bytes, const std::string& file) {
    const auto fail = [&](size_t line, const std::string& message) -> void {
        throw InputError(Location{file, "line " + std::to_string(line)}, message);
    };
    // The header: lines up to "end_header".
    std::vector<Element> elements;
    std::optional<Format> format;
    size_t pos = 0, line_no = 0;
    bool ended = false;
    while (!ended) {
        if (pos >= bytes.size() || pos > kMaxHeader)
            fail(line_no + 1, pos > kMaxHeader ? "the header is longer than 1 MiB"
                                               : "the file ends before \"end_header\"");
        const size_t nl = bytes.find('\n', pos);
        const std::string_view line =
            bytes.substr(pos, (nl == std::string_view::npos ? bytes.size() : nl) - pos);
        pos = nl == std::string_view::npos ? bytes.size() : nl + 1;
        ++line_no;
        const std::vector<std::string_view> w = split(line);
        if (line_no == 1) {
            if (w.size() != 1 || w[0] != "ply")
                fail(1, "not a PLY file (it does not start with \"ply\")");
            continue;
        }
        if (w.empty() || w[0] == "comment" || w[0] == "obj_info") continue;
        if (w[0] == "format") {
            if (w.size() != 3 || w[2] != "1.0")
                fail(line_no,
                     "expected \"format ascii|binary_little_endian|binary_big_endian 1.0\"");
            if (w[1] == "ascii")
                format = Format::Ascii;
            else if (w[1] == "binary_little_endian")
                format = Format::Little;
            else if (w[1] == "binary_big_endian")
                format = Format::Big;
            else
                fail(line_no, "unknown format \"" + std::string(w[1]) + "\"");
        } else if (w[0] == "element") {
            uint64_t count = 0;
            if (w.size() != 3 ||
                std::from_chars(w[2].data(), w[2].data() + w[2].size(), count).ec != std::errc())
                fail(line_no, "expected \"element NAME COUNT\"");
            if (count > kMaxElementCount)
                fail(line_no, "element " + std::string(w[1]) + " declares " + std::string(w[2]) +
                                  " items; at most 2^32 - 1 are read");
            elements.push_back(Element{std::string(w[1]), count, {}, line_no});
        } else if (w[0] == "property") {
            if (elements.empty()) fail(line_no, "a property before any element");
            Property p;
            if (w.size() == 5 && w[1] == "list") {
                const auto ct = type_named(w[2]), it = type_named(w[3]);
                if (!ct || !it || !is_integer(*ct))
                    fail(line_no,
                         "expected \"property list COUNT_TYPE ITEM_TYPE NAME\" with an "
                         "integer count type");
                p = Property{std::string(w[4]), *it, true, *ct};
            } else if (w.size() == 3) {
                const auto t = type_named(w[1]);
                if (!t) fail(line_no, "unknown property type \"" + std::string(w[1]) + "\"");
                p = Property{std::string(w[2]), *t, false, Type::Uint8};
            } else {
                fail(line_no, "expected \"property TYPE NAME\" or \"property list ...\"");
            }
            elements.back().properties.push_back(std::move(p));
        } else if (w[0] == "end_header") {
            ended = true;
        } else {
            fail(line_no, "unknown header line \"" + std::string(w[0]) + "\"");
        }
    }
    if (!format) fail(2, "the header has no \"format\" line");

    const Element* vertex = nullptr;
    const Element* face = nullptr;
    for (const Element& e : elements) {
        if (e.name == "vertex" && !vertex) vertex = &e;
        if (e.name == "face" && !face) face = &e;
    }
    if (!vertex) throw InputError(Location{file, ""}, "has no \"vertex\" element");
    if (!face) throw InputError(Location{file, ""}, "has no \"face\" element (a point cloud?)");
    const int px = vertex->find("x"), py = vertex->find("y"), pz = vertex->find("z");
    if (px < 0 || py < 0 || pz < 0)
        fail(vertex->header_line, "the vertex element needs properties x, y and z");
    const int pnx = vertex->find("nx"), pny = vertex->find("ny"), pnz = vertex->find("nz");
    const bool has_normals = pnx >= 0 && pny >= 0 && pnz >= 0;
    int pu = -1, pv = -1;
    for (auto [u, v] :
         {std::pair{"u", "v"}, {"s", "t"}, {"texture_u", "texture_v"}, {"texture_s", "texture_t"}})
        if (pu < 0 && vertex->find(u) >= 0 && vertex->find(v) >= 0)
            pu = vertex->find(u), pv = vertex->find(v);
    const int pr = vertex->find("red"), pg = vertex->find("green"), pb = vertex->find("blue"),
              pa = vertex->find("alpha");
    const bool has_colors = pr >= 0 && pg >= 0 && pb >= 0;
    int pindices = -1;
    for (size_t i = 0; i < face->properties.size(); ++i)
        if (face->properties[i].list && (face->properties[i].name == "vertex_indices" ||
                                         face->properties[i].name == "vertex_index"))
            pindices = int(i);
    if (pindices < 0) fail(face->header_line, "the face element needs a vertex_indices list");
    if (face->properties[size_t(pindices)].type == Type::Float32 ||
        face->properties[size_t(pindices)].type == Type::Float64)
        fail(face->header_line, "vertex_indices must be integers");

    ObjectMesh m;
    m.name = fs::path(file).filename().string();
    m.path = "element face";
    Body body(bytes, pos, *format, line_no + 1, file);
    std::vector<double> values;
    size_t skipped_faces = 0;
    for (const Element& e : elements) {
        // Each item takes at least one byte per value (binary: its size; ascii: a digit and a
        // separator): a count the bytes left cannot hold is refused before anything is reserved.
        uint64_t min_item = 0;
        for (const Property& p : e.properties)
            min_item += *format == Format::Ascii ? 2 : type_size(p.list ? p.count_type : p.type);
        if (min_item > 0 && e.count > body.left() / min_item)
            fail(e.header_line, "element " + e.name + " declares " + std::to_string(e.count) +
                                    " items, more than the file's remaining " +
                                    std::to_string(body.left()) + " bytes can hold");
        const bool is_vertex = &e == vertex, is_face = &e == face;
        if (is_vertex) {
            m.positions.reserve(size_t(e.count));
            if (has_normals) m.normals.reserve(size_t(e.count));
            if (pu >= 0) m.uvs.reserve(size_t(e.count));
            if (has_colors) m.colors.reserve(size_t(e.count));
        }
        values.assign(e.properties.size(), 0.0);
        for (uint64_t item = 0; item < e.count; ++item) {
            body.at(e, item);
            for (size_t k = 0; k < e.properties.size(); ++k) {
                const Property& p = e.properties[k];
                if (!p.list) {
                    values[k] = body.value(p.type);
                    continue;
                }
                const double count = body.value(p.count_type);
                if (count < 0 || count > double(kMaxPolygon))
                    body.fail("a list of " + format_number(count, 12) + " items; at most " +
                              std::to_string(kMaxPolygon) + " are read");
                const size_t n = size_t(count);
                if (n > body.left() / (*format == Format::Ascii ? 2 : type_size(p.type)))
                    body.fail("the file ends inside the data");
                if (is_face && int(k) == pindices) {
                    std::vector<uint32_t> polygon(n);
                    for (size_t j = 0; j < n; ++j) {
                        const double index = body.value(p.type);
                        if (index < 0 || index >= double(vertex->count))
                            body.fail("vertex index " + format_number(index, 12) +
                                      " out of range: the file has " +
                                      std::to_string(vertex->count) + " vertices");
                        polygon[j] = uint32_t(index);
                    }
                    if (n < 3) ++skipped_faces;
                    for (size_t j = 2; j < n; ++j)
                        m.indices.insert(m.indices.end(), {polygon[0], polygon[j - 1], polygon[j]});
                } else {
                    for (size_t j = 0; j < n; ++j) body.value(p.type);
                }
            }
            if (!is_vertex) continue;
            const auto f = [&](int k) { return float(values[size_t(k)]); };
            m.positions.emplace_back(f(px), f(py), f(pz));
            if (has_normals) m.normals.emplace_back(f(pnx), f(pny), f(pnz));
            if (pu >= 0) m.uvs.emplace_back(f(pu), 1.0f - f(pv));
            if (has_colors) {
                vec4 c(1.0f);
                const int channels[] = {pr, pg, pb, pa};
                for (int ch = 0; ch < 4; ++ch) {
                    if (channels[ch] < 0) continue;
                    const Type t = vertex->properties[size_t(channels[ch])].type;
                    float v = f(channels[ch]);
                    if (is_integer(t)) {
                        v = float(double(v) / type_max(t));
                        if (ch < 3) v = srgb_to_linear(std::clamp(v, 0.0f, 1.0f));
                    }
                    c[ch] = v;
                }
                m.colors.push_back(c);
            }
        }
    }
    if (skipped_faces)
        warn_at(file, "element face",
                "skipped " + std::to_string(skipped_faces) + " faces with fewer than 3 vertices");
    return m;
}

AssetImport append_ply(const std::string& path, const mat4& transform, Scene& scene) {
    std::error_code ec;
    const fs::file_status status = fs::status(path, ec);
    if (!fs::exists(status)) throw InputError(Location{path, ""}, "file not found");
    if (!fs::is_regular_file(status)) throw InputError(Location{path, ""}, "not a regular file");
    const uint64_t size = fs::file_size(path, ec);
    if (ec || size == 0) throw InputError(Location{path, ""}, "the file is empty");
    if (size > kMaxFileSize) throw InputError(Location{path, ""}, "the file is larger than 4 GiB");
    std::string bytes(size_t(size), '\0');
    std::ifstream in(path, std::ios::binary);
    if (!in.read(bytes.data(), std::streamsize(size)))
        throw InputError(Location{path, ""}, "cannot read the file");
    ObjectMesh mesh = parse_ply(bytes, path);

    if (!scene.textures) scene.textures = std::make_shared<TextureStore>();
    AssetImport r;
    r.first_mesh = scene.meshes.size();
    r.first_material = scene.materials.size();
    r.first_camera = scene.cameras.size();
    r.first_light = scene.lights.size();
    ProblemList problems;
    Material material;
    material.name = "default";
    const nlohmann::json params = {
        {"base_color", {0.8, 0.8, 0.8, 1.0}}, {"metallic", 0.0}, {"roughness", 0.5}};
    material.bsdf = std::dynamic_pointer_cast<const BsdfPlugin>(
        create_plugin("gltf_pbr", PluginKind::Bsdf, params, path, "default material",
                      fs::absolute(path).parent_path().string(), *scene.textures, problems));
    problems.throw_if_any(path);
    mesh.material = int(scene.materials.size());
    scene.materials.push_back(std::move(material));
    append_object_mesh(std::move(mesh), transform, path, problems, scene);
    problems.throw_if_any(path);
    r.mesh_count = scene.meshes.size() - r.first_mesh;
    r.material_count = 1;
    if (scene.source.empty()) scene.source = path;
    return r;
}

}  // namespace relief
