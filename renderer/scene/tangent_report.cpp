// renderer/scene/tangent_report.cpp: the tangent report, dump and writer of `relief tangents`.
// Everything reads the loader's object-space decode (read_gltf_document) and generates with
// the loader's own code (add_mikktspace_tangents, mikktspace_tangents + weld_tangents), so
// the figures are those of the tangents Relief renders with.
#include "renderer/scene/tangent_report.h"

#include <tiny_gltf.h>

#include <array>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <numeric>

#include "renderer/scene/gltf_private.h"
#include "renderer/scene/tangents.h"
#include "renderer/util/atomic_file.h"
#include "renderer/util/error.h"

namespace relief {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kDegenerateSine = 1e-7;  // as the loader: |cross| <= this * longest edge^2
constexpr double kRadToDeg = 57.29577951308232;

bool has_attribute(const tinygltf::Primitive& prim, const std::string& name) {
    return prim.attributes.count(name) > 0;
}

const tinygltf::Primitive& model_primitive(const GltfDocument& doc, const GltfPrimitive& p) {
    return doc.model->meshes[p.mesh].primitives[p.primitive];
}

/// The normalTexture of a primitive's material, or null.
const tinygltf::NormalTextureInfo* normal_texture(const GltfDocument& doc, int material) {
    if (material < 0) return nullptr;
    const tinygltf::NormalTextureInfo& nt = doc.model->materials[size_t(material)].normalTexture;
    return nt.index >= 0 ? &nt : nullptr;
}

bool has_uvs(const GltfPrimitive& p, int set) {
    return set >= 0 && size_t(set) < p.uvs.size() && !p.uvs[size_t(set)].empty();
}

/// Indices of the triangles the loader keeps (zero-area ones dropped).
std::vector<uint32_t> kept_indices(const GltfPrimitive& p) {
    std::vector<uint32_t> out;
    out.reserve(p.indices.size());
    for (size_t t = 0; t < p.degenerate.size(); ++t)
        if (!p.degenerate[t]) out.insert(out.end(), &p.indices[3 * t], &p.indices[3 * t + 3]);
    return out;
}

/// What add_mikktspace_tangents gives the primitive, as one tangent per kept corner.
std::vector<vec4> generated_corners(const GltfPrimitive& p, int uv_set) {
    struct Mesh {
        std::vector<vec3> positions, normals;
        std::vector<vec4> tangents;
        std::vector<std::vector<vec2>> uvs;
        std::vector<uint32_t> indices;
    } m{p.positions, p.normals, {}, p.uvs, kept_indices(p)};
    if (!add_mikktspace_tangents(m, m.positions, uv_set)) return {};
    std::vector<vec4> out;
    out.reserve(m.indices.size());
    for (uint32_t i : m.indices) out.push_back(m.tangents[i]);
    return out;
}

/// Signed uv area x2 of a triangle in (u, 1 - v), MikkTSpace's v-up view of glTF uvs: negative
/// means mirrored (glTF w = -1). Zero when degenerate relative to the longest uv edge.
double signed_uv_area(const vec2& a, const vec2& b, const vec2& c) {
    const glm::dvec2 e1(double(b.x) - a.x, double(a.y) - b.y),
        e2(double(c.x) - a.x, double(a.y) - c.y);
    const double area = e1.x * e2.y - e1.y * e2.x;
    const double longest =
        std::max({glm::dot(e1, e1), glm::dot(e2, e2), glm::dot(e2 - e1, e2 - e1)});
    return std::abs(area) <= kDegenerateSine * longest ? 0.0 : area;
}

struct UnionFind {
    std::vector<uint32_t> parent;
    explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
    uint32_t find(uint32_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    }
    void unite(uint32_t a, uint32_t b) { parent[find(a)] = find(b); }
};

/// UV islands: triangles joined over edges whose two ends are the same (position, uv) pairs.
void count_islands(const GltfPrimitive& p, int uv_set, PrimitiveTangentReport& r) {
    const std::vector<vec2>& uv = p.uvs[size_t(uv_set)];
    std::map<std::array<float, 5>, uint32_t> weld;
    std::vector<uint32_t> welded(p.positions.size());
    for (size_t v = 0; v < p.positions.size(); ++v) {
        const std::array<float, 5> key{p.positions[v].x, p.positions[v].y, p.positions[v].z,
                                       uv[v].x, uv[v].y};
        welded[v] = weld.emplace(key, uint32_t(weld.size())).first->second;
    }
    const size_t triangles = p.indices.size() / 3;
    UnionFind islands(triangles);
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> edge_owner;
    std::vector<double> area(triangles);
    for (size_t t = 0; t < triangles; ++t) {
        const uint32_t* c = &p.indices[3 * t];
        area[t] = signed_uv_area(uv[c[0]], uv[c[1]], uv[c[2]]);
        if (area[t] == 0.0) ++r.degenerate_uv_triangles;
        for (int e = 0; e < 3; ++e) {
            uint32_t a = welded[c[e]], b = welded[c[(e + 1) % 3]];
            if (a == b) continue;
            if (a > b) std::swap(a, b);
            const auto [it, inserted] = edge_owner.emplace(std::make_pair(a, b), uint32_t(t));
            if (!inserted) islands.unite(uint32_t(t), it->second);
        }
    }
    std::map<uint32_t, double> island_area;
    for (size_t t = 0; t < triangles; ++t) island_area[islands.find(uint32_t(t))] += area[t];
    r.uv_islands = island_area.size();
    for (const auto& [root, a] : island_area)
        if (a < 0.0) ++r.mirrored_uv_islands;
}

size_t mixed_w(const std::vector<vec4>& corners) {
    size_t n = 0;
    for (size_t c = 0; c + 2 < corners.size(); c += 3)
        if ((corners[c].w < 0) != (corners[c + 1].w < 0) ||
            (corners[c].w < 0) != (corners[c + 2].w < 0))
            ++n;
    return n;
}

std::vector<vec4> supplied_corners(const GltfPrimitive& p, const std::vector<uint32_t>& idx) {
    std::vector<vec4> out;
    out.reserve(idx.size());
    for (uint32_t i : idx) out.push_back(p.tangents[i]);
    return out;
}

PrimitiveTangentReport report_primitive(const GltfDocument& doc, const GltfPrimitive& p) {
    const tinygltf::Primitive& prim = model_primitive(doc, p);
    PrimitiveTangentReport r;
    r.mesh = p.mesh;
    r.primitive = p.primitive;
    r.path = p.path;
    r.material = p.material;
    r.triangles = p.ok;
    if (!p.ok) return r;
    const tinygltf::NormalTextureInfo* nt = normal_texture(doc, p.material);
    r.normal_texture = nt != nullptr;
    r.has_normals = !p.normals.empty();
    r.has_tangent_attribute = has_attribute(prim, "TANGENT");
    r.tangents_ignored = r.has_tangent_attribute && p.tangents.empty();
    r.uv_set = nt ? nt->texCoord : 0;
    r.has_uv_set = has_uvs(p, r.uv_set);
    r.triangle_count = p.indices.size() / 3;
    for (bool d : p.degenerate) r.degenerate_position_triangles += d ? 1 : 0;
    if (!p.tangents.empty())
        r.source = TangentSource::Supplied;
    else if (nt)
        r.source = r.has_uv_set ? TangentSource::Generated : TangentSource::Missing;
    if (r.has_uv_set) count_islands(p, r.uv_set, r);

    const std::vector<uint32_t> kept = kept_indices(p);
    if (r.source == TangentSource::Generated)
        r.mixed_w_triangles = mixed_w(generated_corners(p, r.uv_set));
    if (r.source != TangentSource::Supplied) return r;
    // Supplied: orthogonality and length per vertex, agreement per kept corner.
    r.mixed_w_triangles = mixed_w(supplied_corners(p, p.indices));
    for (size_t v = 0; v < p.tangents.size(); ++v) {
        const glm::dvec3 t(p.tangents[v]);
        const double len = glm::length(t);
        if (std::abs(len - 1.0) > kUnitTolerance) ++r.non_unit_tangents;
        if (len > 0.0)
            r.max_normal_dot_tangent = std::max(
                r.max_normal_dot_tangent, std::abs(glm::dot(glm::dvec3(p.normals[v]), t / len)));
    }
    if (!r.has_uv_set) return r;
    const std::vector<vec4> generated = generated_corners(p, r.uv_set);
    if (generated.size() != kept.size()) return r;
    r.compared = true;
    for (size_t c = 0; c < kept.size(); ++c) {
        const glm::dvec3 a(p.tangents[kept[c]]), b(generated[c]);
        const double la = glm::length(a), lb = glm::length(b);
        if (la > 0.0 && lb > 0.0) {
            const double cosine = std::clamp(glm::dot(a, b) / (la * lb), -1.0, 1.0);
            r.max_angle_to_mikktspace_degrees =
                std::max(r.max_angle_to_mikktspace_degrees, std::acos(cosine) * kRadToDeg);
        }
        if ((p.tangents[kept[c]].w < 0) != (generated[c].w < 0)) ++r.sign_disagreements;
    }
    return r;
}

// ---- writing ------------------------------------------------------------------------------

constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;

size_t element_bytes(const tinygltf::Accessor& a) {
    return size_t(tinygltf::GetComponentSizeInBytes(uint32_t(a.componentType))) *
           size_t(tinygltf::GetNumComponentsInType(uint32_t(a.type)));
}

/// An accessor's elements as tightly packed bytes of its own component type, sparse values
/// substituted (the document check proved every range valid).
std::vector<uint8_t> accessor_bytes(const tinygltf::Model& m, const tinygltf::Accessor& a) {
    const size_t size = element_bytes(a);
    std::vector<uint8_t> out(a.count * size, 0);
    const auto view_data = [&](int view) {
        const tinygltf::BufferView& v = m.bufferViews[size_t(view)];
        return std::make_pair(m.buffers[size_t(v.buffer)].data.data() + v.byteOffset, v);
    };
    if (a.bufferView >= 0) {
        const auto [base, view] = view_data(a.bufferView);
        const size_t stride = view.byteStride ? view.byteStride : size;
        for (size_t i = 0; i < a.count; ++i)
            std::memcpy(&out[i * size], base + a.byteOffset + i * stride, size);
    }
    if (a.sparse.isSparse) {
        const uint8_t* idx =
            view_data(a.sparse.indices.bufferView).first + a.sparse.indices.byteOffset;
        const uint8_t* val =
            view_data(a.sparse.values.bufferView).first + a.sparse.values.byteOffset;
        const int isz = tinygltf::GetComponentSizeInBytes(uint32_t(a.sparse.indices.componentType));
        for (size_t k = 0; k < size_t(a.sparse.count); ++k) {
            uint32_t target = 0;
            std::memcpy(&target, idx + k * size_t(isz), size_t(isz));
            if (target < a.count) std::memcpy(&out[target * size], val + k * size, size);
        }
    }
    return out;
}

/// Appends accessors to a model, each with its own bufferView in one new buffer.
class AccessorWriter {
  public:
    explicit AccessorWriter(tinygltf::Model& m) : m_model(m) {
        m_buffer = int(m.buffers.size());
        m.buffers.emplace_back();
    }

    /// A new accessor over `bytes` (count tightly packed elements of `like`'s type);
    /// min/max recomputed when `like` had them or `force_min_max`.
    int add(const std::vector<uint8_t>& bytes, size_t count, const tinygltf::Accessor& like,
            int target, bool force_min_max) {
        const size_t size = element_bytes(like);
        // Vertex attributes must start every element on a 4-byte boundary (glTF 3.6.2.4).
        const size_t stride = target == kArrayBuffer ? (size + 3) / 4 * 4 : size;
        std::vector<uint8_t>& data = m_model.buffers[size_t(m_buffer)].data;
        while (data.size() % 4) data.push_back(0);
        tinygltf::BufferView view;
        view.buffer = m_buffer;
        view.byteOffset = data.size();
        view.byteLength = count == 0 ? 0 : (count - 1) * stride + size;
        if (stride != size) view.byteStride = stride;
        view.target = target;
        data.resize(data.size() + view.byteLength, 0);
        for (size_t i = 0; i < count; ++i)
            std::memcpy(&data[view.byteOffset + i * stride], &bytes[i * size], size);
        m_model.bufferViews.push_back(view);

        tinygltf::Accessor a;
        a.bufferView = int(m_model.bufferViews.size() - 1);
        a.componentType = like.componentType;
        a.type = like.type;
        a.normalized = like.normalized;
        a.count = count;
        a.name = like.name;
        if (force_min_max || !like.minValues.empty()) {
            const size_t n = size_t(tinygltf::GetNumComponentsInType(uint32_t(like.type)));
            const size_t csize = size / n;
            a.minValues.assign(n, std::numeric_limits<double>::infinity());
            a.maxValues.assign(n, -std::numeric_limits<double>::infinity());
            for (size_t i = 0; i < count; ++i)
                for (size_t c = 0; c < n; ++c) {
                    const double v = gltf::decode_component(&bytes[i * size + c * csize],
                                                            a.componentType, false);
                    a.minValues[c] = std::min(a.minValues[c], v);
                    a.maxValues[c] = std::max(a.maxValues[c], v);
                }
            if (count == 0) a.minValues.clear(), a.maxValues.clear();
        }
        m_model.accessors.push_back(a);
        return int(m_model.accessors.size() - 1);
    }

    /// A copy of accessor `index` with element k = old element vertex_of_new[k].
    int remap(int index, const std::vector<uint32_t>& vertex_of_new, bool force_min_max) {
        const tinygltf::Accessor like = m_model.accessors[size_t(index)];
        const std::vector<uint8_t> old = accessor_bytes(m_model, like);
        const size_t size = element_bytes(like);
        std::vector<uint8_t> bytes(vertex_of_new.size() * size);
        for (size_t k = 0; k < vertex_of_new.size(); ++k)
            std::memcpy(&bytes[k * size], &old[size_t(vertex_of_new[k]) * size], size);
        return add(bytes, vertex_of_new.size(), like, kArrayBuffer, force_min_max);
    }

    template <class T>
    int add_values(const std::vector<T>& values, int component_type, int type, int target) {
        tinygltf::Accessor like;
        like.componentType = component_type;
        like.type = type;
        std::vector<uint8_t> bytes(values.size() * sizeof(T));
        std::memcpy(bytes.data(), values.data(), bytes.size());
        return add(bytes, values.size(), like, target, false);
    }

  private:
    tinygltf::Model& m_model;
    int m_buffer = -1;
};

/// Adds TANGENT to one primitive; "" on success, else why not.
std::string add_tangents(tinygltf::Model& m, const GltfPrimitive& p, AccessorWriter& writer,
                         int uv_set) {
    tinygltf::Primitive& prim = m.meshes[p.mesh].primitives[p.primitive];
    if (!p.ok) return "points or lines";
    if (p.normals.empty()) return "no NORMAL (tangents without normals are ignored)";
    if (!has_uvs(p, uv_set)) return "no TEXCOORD_" + std::to_string(uv_set);
    const std::vector<uint32_t> kept = kept_indices(p);
    if (kept.empty()) return "every triangle has zero area";
    const TangentInput input{p.positions, p.normals, p.uvs[size_t(uv_set)], kept};
    const std::vector<CornerTangent> corners = mikktspace_tangents(input);
    const TangentWelding welded = weld_tangents(kept, corners, p.positions.size());
    for (auto& [name, accessor] : prim.attributes)
        accessor = writer.remap(accessor, welded.vertex_of_new, name == "POSITION");
    for (auto& target : prim.targets)
        for (auto& [name, accessor] : target)
            accessor = writer.remap(accessor, welded.vertex_of_new, name == "POSITION");
    prim.attributes["TANGENT"] = writer.add_values(welded.tangents, TINYGLTF_COMPONENT_TYPE_FLOAT,
                                                   TINYGLTF_TYPE_VEC4, kArrayBuffer);
    if (welded.vertex_of_new.size() <= 65535) {
        const std::vector<uint16_t> idx(welded.indices.begin(), welded.indices.end());
        prim.indices = writer.add_values(idx, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                                         TINYGLTF_TYPE_SCALAR, kElementArrayBuffer);
    } else {
        prim.indices = writer.add_values(welded.indices, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
                                         TINYGLTF_TYPE_SCALAR, kElementArrayBuffer);
    }
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    return "";
}

std::string mime_of(const std::string& file) {
    const std::string ext = fs::path(file).extension().string();
    if (ext == ".jpg" || ext == ".jpeg") return "image/jpeg";
    return "image/" + ext.substr(ext.empty() ? 0 : 1);
}

/// A uri of `file` relative to `dir` when the file is inside it (the loader refuses ".."),
/// percent-encoding what a uri cannot hold; "" when it is outside.
std::string uri_inside(const std::string& file, const fs::path& dir) {
    std::error_code ec;
    const fs::path rel = fs::relative(fs::absolute(file), fs::absolute(dir), ec);
    if (ec || rel.empty() || *rel.begin() == "..") return "";
    std::string out;
    const char* hex = "0123456789ABCDEF";
    for (unsigned char c : rel.generic_string()) {
        if (std::isalnum(c) || std::strchr("-._~/", c)) {
            out += char(c);
        } else {
            out += '%';
            out += hex[c >> 4];
            out += hex[c & 15];
        }
    }
    return out;
}

/// RFC 4648 base64 (tinygltf 2.7 declares its encoder only inside its implementation).
std::string base64(const std::vector<unsigned char>& bytes) {
    static const char* kAlphabet =
        "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    out.reserve((bytes.size() + 2) / 3 * 4);
    for (size_t i = 0; i < bytes.size(); i += 3) {
        const uint32_t n = uint32_t(bytes[i]) << 16 |
                           (i + 1 < bytes.size() ? uint32_t(bytes[i + 1]) << 8 : 0) |
                           (i + 2 < bytes.size() ? uint32_t(bytes[i + 2]) : 0);
        out += kAlphabet[n >> 18 & 63];
        out += kAlphabet[n >> 12 & 63];
        out += i + 1 < bytes.size() ? kAlphabet[n >> 6 & 63] : '=';
        out += i + 2 < bytes.size() ? kAlphabet[n & 63] : '=';
    }
    return out;
}

bool keep_image_uri(const std::string*, const std::string*, const tinygltf::Image*, bool,
                    std::string*, void*) {
    return false;  // the writer keeps each image's uri as set below and writes no image files
}

}  // namespace

const char* tangent_source_name(TangentSource source) {
    switch (source) {
        case TangentSource::Supplied:
            return "supplied";
        case TangentSource::Generated:
            return "generated";
        case TangentSource::Missing:
            return "missing";
        default:
            return "none";
    }
}

std::vector<PrimitiveTangentReport> tangent_report(const GltfDocument& doc) {
    std::vector<PrimitiveTangentReport> out;
    for (const GltfPrimitive& p : doc.primitives) out.push_back(report_primitive(doc, p));
    return out;
}

json tangent_report_json(const std::string& model,
                         const std::vector<PrimitiveTangentReport>& report) {
    json prims = json::array();
    for (const PrimitiveTangentReport& r : report) {
        json j = {{"mesh", r.mesh},
                  {"primitive", r.primitive},
                  {"path", r.path},
                  {"triangles", r.triangles}};
        if (r.triangles) {
            j.update({{"material", r.material},
                      {"normal_texture", r.normal_texture},
                      {"has_normals", r.has_normals},
                      {"has_tangent_attribute", r.has_tangent_attribute},
                      {"tangents_ignored", r.tangents_ignored},
                      {"source", tangent_source_name(r.source)},
                      {"uv_set", r.uv_set},
                      {"has_uv_set", r.has_uv_set},
                      {"triangle_count", r.triangle_count},
                      {"degenerate_position_triangles", r.degenerate_position_triangles},
                      {"degenerate_uv_triangles", r.degenerate_uv_triangles},
                      {"uv_islands", r.uv_islands},
                      {"mirrored_uv_islands", r.mirrored_uv_islands},
                      {"mixed_w_triangles", r.mixed_w_triangles}});
            if (r.source == TangentSource::Supplied) {
                j["max_normal_dot_tangent"] = r.max_normal_dot_tangent;
                j["non_unit_tangents"] = r.non_unit_tangents;
                if (r.compared) {
                    j["max_angle_to_mikktspace_degrees"] = r.max_angle_to_mikktspace_degrees;
                    j["sign_disagreements_with_mikktspace"] = r.sign_disagreements;
                }
            }
        }
        prims.push_back(std::move(j));
    }
    return {{"model", model}, {"primitives", std::move(prims)}};
}

json tangent_dump_json(const GltfDocument& doc) {
    json prims = json::array();
    for (const GltfPrimitive& p : doc.primitives) {
        const PrimitiveTangentReport r = report_primitive(doc, p);
        if (r.source != TangentSource::Supplied && r.source != TangentSource::Generated) continue;
        const std::vector<vec4> corners = r.source == TangentSource::Supplied
                                              ? supplied_corners(p, kept_indices(p))
                                              : generated_corners(p, r.uv_set);
        json dropped = json::array(), list = json::array();
        for (size_t t = 0; t < p.degenerate.size(); ++t)
            if (p.degenerate[t]) dropped.push_back(t);
        for (const vec4& t : corners) list.push_back({t.x, t.y, t.z, t.w});
        prims.push_back({{"mesh", p.mesh},
                         {"primitive", p.primitive},
                         {"source", tangent_source_name(r.source)},
                         {"uv_set", r.uv_set},
                         {"dropped_triangles", std::move(dropped)},
                         {"corners", std::move(list)}});
    }
    return {{"model", doc.file}, {"primitives", std::move(prims)}};
}

TangentWriteResult write_with_tangents(const GltfDocument& doc, const std::string& out) {
    std::error_code ec;
    if (fs::equivalent(out, doc.file, ec) ||
        fs::weakly_canonical(out, ec) == fs::weakly_canonical(doc.file, ec))
        throw InputError(Location{out, ""}, "refusing to overwrite the input file");
    const std::string ext = fs::path(out).extension().string();
    if (ext != ".gltf" && ext != ".glb")
        throw InputError(Location{out, ""}, "the output must be a .gltf or .glb file");

    tinygltf::Model m = *doc.model;
    TangentWriteResult result;
    AccessorWriter writer(m);
    for (const GltfPrimitive& p : doc.primitives) {
        if (has_attribute(model_primitive(doc, p), "TANGENT") && !p.tangents.empty()) continue;
        const tinygltf::NormalTextureInfo* nt = normal_texture(doc, p.material);
        const std::string why = add_tangents(m, p, writer, nt ? nt->texCoord : 0);
        if (why.empty())
            result.added.push_back(p.path);
        else
            result.skipped.push_back(p.path + ": " + why);
    }
    if (m.buffers.back().data.empty()) m.buffers.pop_back();
    // Buffers: embedded (.gltf) or the BIN chunk plus embedded (.glb); nothing beside the file.
    for (tinygltf::Buffer& b : m.buffers) b.uri.clear();
    const fs::path out_dir = fs::absolute(out).parent_path();
    for (size_t i = 0; i < m.images.size(); ++i) {
        tinygltf::Image& image = m.images[i];
        if (image.bufferView >= 0 || doc.image_files[i].empty()) continue;
        if (!image.uri.empty()) {
            image.uri = uri_inside(doc.image_files[i], out_dir);
            if (!image.uri.empty()) continue;
        }
        // A data: URI image (the loader wrote its bytes to a temporary file), or a file outside
        // the output's folder: embedded as a data: URI.
        std::ifstream in(doc.image_files[i], std::ios::binary);
        const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)),
                                               std::istreambuf_iterator<char>());
        image.uri = "data:" + mime_of(doc.image_files[i]) + ";base64," + base64(bytes);
    }
    write_atomically(out, [&](const std::string& tmp) {
        tinygltf::TinyGLTF gltf;
        gltf.SetImageWriter(&keep_image_uri, nullptr);
        if (!gltf.WriteGltfSceneToFile(&m, tmp, false, true, true, ext == ".glb"))
            throw InputError(Location{out, ""}, "cannot write the file");
    });
    return result;
}

}  // namespace relief
