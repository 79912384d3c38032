// tests/common/tangent_meshes.cpp: see tangent_meshes.h.
#include "tests/common/tangent_meshes.h"

#include <tiny_gltf.h>

#include <cmath>
#include <cstring>
#include <numeric>
#include <stdexcept>

#include "renderer/math/sampler.h"

namespace relief::test {
namespace {

// Reads element i of a float accessor of N components, or of a normalised unsigned
// byte/short one (dequantised as glTF 3.11 defines).
template <int N>
glm::vec<N, float> read_element(const tinygltf::Model& model, const tinygltf::Accessor& a,
                                size_t i) {
    const tinygltf::BufferView& view = model.bufferViews[size_t(a.bufferView)];
    const tinygltf::Buffer& buffer = model.buffers[size_t(view.buffer)];
    const size_t component = size_t(tinygltf::GetComponentSizeInBytes(uint32_t(a.componentType)));
    const size_t stride = view.byteStride ? view.byteStride : component * N;
    const unsigned char* p = buffer.data.data() + view.byteOffset + a.byteOffset + i * stride;
    glm::vec<N, float> v;
    for (int k = 0; k < N; ++k) {
        const unsigned char* q = p + size_t(k) * component;
        if (a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT) {
            std::memcpy(&v[k], q, sizeof(float));
        } else if (a.normalized && a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE) {
            v[k] = float(*q) / 255.0f;
        } else if (a.normalized && a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
            uint16_t s;
            std::memcpy(&s, q, sizeof s);
            v[k] = float(s) / 65535.0f;
        } else {
            throw std::runtime_error("accessor component type " + std::to_string(a.componentType) +
                                     " is not supported");
        }
    }
    return v;
}

template <int N>
std::vector<glm::vec<N, float>> read_attribute(const tinygltf::Model& model, int accessor) {
    const tinygltf::Accessor& a = model.accessors[size_t(accessor)];
    if (a.bufferView < 0 || a.sparse.isSparse)
        throw std::runtime_error("accessor " + std::to_string(accessor) +
                                 ": sparse or view-less accessors are not supported");
    std::vector<glm::vec<N, float>> out(a.count);
    for (size_t i = 0; i < a.count; ++i) out[i] = read_element<N>(model, a, i);
    return out;
}

std::vector<uint32_t> read_indices(const tinygltf::Model& model, int accessor) {
    const tinygltf::Accessor& a = model.accessors[size_t(accessor)];
    const tinygltf::BufferView& view = model.bufferViews[size_t(a.bufferView)];
    const unsigned char* p =
        model.buffers[size_t(view.buffer)].data.data() + view.byteOffset + a.byteOffset;
    std::vector<uint32_t> out(a.count);
    for (size_t i = 0; i < a.count; ++i) {
        if (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE) {
            out[i] = p[i];
        } else if (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
            uint16_t s;
            std::memcpy(&s, p + 2 * i, sizeof s);
            out[i] = s;
        } else {
            std::memcpy(&out[i], p + 4 * i, sizeof(uint32_t));
        }
    }
    return out;
}

bool no_image(tinygltf::Image*, const int, std::string*, std::string*, int, int,
              const unsigned char*, int, void*) {
    return true;
}

// A smooth height field over [0,1]^2 and its unit normal.
float height(float x, float y) { return 0.08f * std::sin(3.0f * x + 1.0f) * std::cos(2.5f * y); }
vec3 height_normal(float x, float y) {
    const float dx = 0.08f * 3.0f * std::cos(3.0f * x + 1.0f) * std::cos(2.5f * y);
    const float dy = -0.08f * 2.5f * std::sin(3.0f * x + 1.0f) * std::sin(2.5f * y);
    return glm::normalize(vec3(-dx, -dy, 1.0f));
}

// A welded (nx+1) x (ny+1) bumpy grid with uvs uv(x, y); cells alternate their diagonal.
template <class UvFn>
TangentMesh bumpy_grid(std::string name, int nx, int ny, UvFn uv) {
    TangentMesh m;
    m.name = std::move(name);
    for (int j = 0; j <= ny; ++j) {
        for (int i = 0; i <= nx; ++i) {
            const float x = float(i) / float(nx), y = float(j) / float(ny);
            m.positions.push_back(vec3(x, y, height(x, y)));
            m.normals.push_back(height_normal(x, y));
            m.uvs.push_back(uv(i, j, x, y));
        }
    }
    const auto at = [&](int i, int j) { return uint32_t(j * (nx + 1) + i); };
    for (int j = 0; j < ny; ++j) {
        for (int i = 0; i < nx; ++i) {
            const uint32_t a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
            if ((i + j) % 2 == 0)
                m.indices.insert(m.indices.end(), {a, b, c, a, c, d});
            else
                m.indices.insert(m.indices.end(), {a, b, d, b, c, d});
        }
    }
    return m;
}

float fold(float x) { return x <= 0.5f ? x : 1.0f - x; }

}  // namespace

std::vector<TangentMesh> read_gltf_meshes(const std::string& path) {
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(no_image, nullptr);
    tinygltf::Model model;
    std::string error, warning;
    if (!loader.LoadASCIIFromFile(&model, &error, &warning, path))
        throw std::runtime_error(path + ": " + error);
    std::vector<TangentMesh> out;
    for (size_t mi = 0; mi < model.meshes.size(); ++mi) {
        for (size_t pi = 0; pi < model.meshes[mi].primitives.size(); ++pi) {
            const tinygltf::Primitive& prim = model.meshes[mi].primitives[pi];
            const auto attribute = [&](const char* name) {
                const auto it = prim.attributes.find(name);
                return it == prim.attributes.end() ? -1 : it->second;
            };
            if (prim.mode != TINYGLTF_MODE_TRIANGLES || attribute("POSITION") < 0 ||
                attribute("NORMAL") < 0 || attribute("TEXCOORD_0") < 0)
                continue;
            TangentMesh m;
            m.name = path.substr(path.find_last_of('/') + 1) + " meshes[" + std::to_string(mi) +
                     "].primitives[" + std::to_string(pi) + "]";
            m.positions = read_attribute<3>(model, attribute("POSITION"));
            m.normals = read_attribute<3>(model, attribute("NORMAL"));
            for (vec3& n : m.normals) n = glm::normalize(n);
            m.uvs = read_attribute<2>(model, attribute("TEXCOORD_0"));
            if (attribute("TANGENT") >= 0)
                m.tangents = read_attribute<4>(model, attribute("TANGENT"));
            if (prim.indices >= 0) {
                m.indices = read_indices(model, prim.indices);
            } else {
                m.indices.resize(m.positions.size());
                std::iota(m.indices.begin(), m.indices.end(), 0u);
            }
            out.push_back(std::move(m));
        }
    }
    return out;
}

TangentMesh unindexed(const TangentMesh& mesh) {
    TangentMesh m;
    m.name = mesh.name + " (unindexed)";
    for (uint32_t v : mesh.indices) {
        m.indices.push_back(uint32_t(m.positions.size()));
        m.positions.push_back(mesh.positions[v]);
        m.normals.push_back(mesh.normals[v]);
        m.uvs.push_back(mesh.uvs[v]);
        if (!mesh.tangents.empty()) m.tangents.push_back(mesh.tangents[v]);
    }
    return m;
}

TangentMesh scrambled(const TangentMesh& mesh, uint32_t seed) {
    const size_t n = mesh.positions.size();
    std::vector<uint32_t> slot(n);  // new index of old vertex v
    std::iota(slot.begin(), slot.end(), 0u);
    for (size_t i = n; i > 1; --i) std::swap(slot[i - 1], slot[hash_u32(uint32_t(i) ^ seed) % i]);
    TangentMesh m;
    m.name = mesh.name + " (scrambled " + std::to_string(seed) + ")";
    m.positions.resize(n);
    m.normals.resize(n);
    m.uvs.resize(n);
    for (size_t v = 0; v < n; ++v) {
        m.positions[slot[v]] = mesh.positions[v];
        m.normals[slot[v]] = mesh.normals[v];
        m.uvs[slot[v]] = mesh.uvs[v];
    }
    for (size_t c = 0; c < mesh.indices.size(); ++c) {
        const uint32_t v = mesh.indices[c];
        if (hash_u32(uint32_t(c) * 2654435761u ^ seed) % 3 == 0) {  // a private copy
            m.indices.push_back(uint32_t(m.positions.size()));
            m.positions.push_back(mesh.positions[v]);
            m.normals.push_back(mesh.normals[v]);
            m.uvs.push_back(mesh.uvs[v]);
        } else {
            m.indices.push_back(slot[v]);
        }
    }
    return m;
}

TangentMesh make_mirrored_grid(int nx, int ny) {
    return bumpy_grid("mirrored grid", nx, ny, [](int, int, float x, float y) {
        return vec2(0.1f + 0.8f * fold(x), 0.2f + 0.7f * fold(y));
    });
}

TangentMesh make_rotated_islands(int cells) {
    TangentMesh m;
    m.name = "rotated islands";
    constexpr int kSub = 2;  // each island is kSub x kSub quads
    for (int cj = 0; cj < cells; ++cj) {
        for (int ci = 0; ci < cells; ++ci) {
            const int island = cj * cells + ci;
            const float angle = float(island) * 0.7f + (island % 4 == 0 ? kPi / 2 : 0.0f);
            const float mirror = island % 3 == 1 ? -1.0f : 1.0f;
            const float scale = 0.05f + 0.01f * float(island % 5);
            const vec2 centre(0.5f + 0.3f * std::cos(float(island)),
                              0.5f + 0.3f * std::sin(float(island)));
            const uint32_t base = uint32_t(m.positions.size());
            for (int j = 0; j <= kSub; ++j) {
                for (int i = 0; i <= kSub; ++i) {
                    const float lx = float(i) / kSub, ly = float(j) / kSub;
                    const float x = (float(ci) + lx) / float(cells),
                                y = (float(cj) + ly) / float(cells);
                    m.positions.push_back(vec3(x, y, height(x, y)));
                    m.normals.push_back(height_normal(x, y));
                    const vec2 local(mirror * (lx - 0.5f), ly - 0.5f);
                    const float c = std::cos(angle), s = std::sin(angle);
                    m.uvs.push_back(centre + scale * vec2(c * local.x - s * local.y,
                                                          s * local.x + c * local.y));
                }
            }
            for (int j = 0; j < kSub; ++j) {
                for (int i = 0; i < kSub; ++i) {
                    const uint32_t a = base + uint32_t(j * (kSub + 1) + i);
                    const uint32_t b = a + 1, d = a + kSub + 1, c = d + 1;
                    m.indices.insert(m.indices.end(), {a, b, c, a, c, d});
                }
            }
        }
    }
    return m;
}

TangentMesh make_zero_uv_area_grid(int n) {
    // Rows 3 and 4 share v (a strip of collinear uvs), columns n/2 and n/2+1 share u, and u is
    // mirrored at x = 0.5, so the strips touch both handedness groups.
    TangentMesh m = bumpy_grid("zero uv area grid", n, n, [n](int i, int j, float, float) {
        const int row = j == 4 ? 3 : j;
        const int col = i == n / 2 + 1 ? n / 2 : i;
        const float u = fold(float(col) / float(n));
        return vec2(u, float(row) / float(n));
    });
    // Single triangles with all three uvs equal, on copies of grid vertices (so the copies
    // weld only with each other): their corners are reached by no group.
    const size_t triangles = m.triangle_count();
    for (size_t t = 5; t < triangles; t += 17) {
        for (int k = 0; k < 3; ++k) {
            const uint32_t v = m.indices[3 * t + size_t(k)];
            m.positions.push_back(m.positions[v]);
            m.normals.push_back(m.normals[v]);
            m.uvs.push_back(vec2(0.25f, 0.75f));
            m.indices[3 * t + size_t(k)] = uint32_t(m.positions.size() - 1);
        }
    }
    return m;
}

TangentMesh make_degenerate_position_grid(int n) {
    const TangentMesh grid = bumpy_grid(
        "degenerate position grid", n, n,
        [](int, int, float x, float y) { return vec2(0.9f * x + 0.05f, 0.8f * y + 0.1f); });
    TangentMesh m = grid;
    m.indices.clear();
    const size_t triangles = grid.triangle_count();
    for (size_t t = 0; t < triangles; ++t) {
        const uint32_t a = grid.indices[3 * t], b = grid.indices[3 * t + 1],
                       c = grid.indices[3 * t + 2];
        m.indices.insert(m.indices.end(), {a, b, c});
        switch (t % 7) {
            case 0:
                m.indices.insert(m.indices.end(), {a, a, b});
                break;
            case 2:
                m.indices.insert(m.indices.end(), {c, b, b});
                break;
            case 3:
                m.indices.insert(m.indices.end(), {c, c, c});
                break;
            case 5: {
                // A copy of a with a uv of its own: welds with no good corner.
                m.positions.push_back(grid.positions[a]);
                m.normals.push_back(grid.normals[a]);
                m.uvs.push_back(vec2(0.5f, 0.123f));
                const uint32_t a2 = uint32_t(m.positions.size() - 1);
                m.indices.insert(m.indices.end(), {a2, a, c});
                break;
            }
            default:
                break;
        }
    }
    return m;
}

TangentMesh make_seam_sphere(int segments, int rings) {
    TangentMesh m;
    m.name = "seam sphere";
    const auto add = [&](float theta, float phi, vec2 uv) {
        const vec3 p(std::sin(theta) * std::cos(phi), std::cos(theta),
                     -std::sin(theta) * std::sin(phi));
        m.positions.push_back(p);
        m.normals.push_back(glm::normalize(p));
        m.uvs.push_back(uv);
        return uint32_t(m.positions.size() - 1);
    };
    const uint32_t north = add(0.0f, 0.0f, vec2(0.5f, 0.0f));
    const uint32_t body = uint32_t(m.positions.size());
    for (int j = 1; j < rings; ++j)
        for (int i = 0; i <= segments; ++i)  // column `segments` repeats column 0 with u = 1
            add(kPi * float(j) / float(rings), 2.0f * kPi * float(i % segments) / float(segments),
                vec2(float(i) / float(segments), float(j) / float(rings)));
    const uint32_t south = add(kPi, 0.0f, vec2(0.5f, 1.0f));
    const uint32_t stride = uint32_t(segments + 1);
    for (int i = 0; i < segments; ++i) {
        const uint32_t c = body + uint32_t(i);
        m.indices.insert(m.indices.end(), {north, c, c + 1});
        for (int j = 0; j + 2 < rings; ++j) {
            const uint32_t a = c + uint32_t(j) * stride, b = a + 1, d = a + stride, e = d + 1;
            m.indices.insert(m.indices.end(), {a, d, e, a, e, b});
        }
        const uint32_t a = body + uint32_t(rings - 2) * stride + uint32_t(i);
        m.indices.insert(m.indices.end(), {a, south, a + 1});
    }
    return m;
}

TangentMesh make_fins() {
    TangentMesh m;
    m.name = "fins";
    const vec3 n = glm::normalize(vec3(0.3f, 0.2f, 1.0f));
    const auto add = [&](vec3 p, vec2 uv) {
        m.positions.push_back(p);
        m.normals.push_back(n);
        m.uvs.push_back(uv);
        return uint32_t(m.positions.size() - 1);
    };
    const uint32_t a = add(vec3(0, 0, 0), vec2(0.5f, 0.9f)),
                   b = add(vec3(0, 1, 0), vec2(0.5f, 0.1f));
    const uint32_t c1 = add(vec3(1, 0.4f, 0.2f), vec2(0.9f, 0.5f));
    const uint32_t c2 = add(vec3(-0.6f, 0.5f, 0.8f), vec2(0.2f, 0.4f));
    const uint32_t c3 = add(vec3(-0.5f, 0.6f, -0.8f), vec2(0.95f, 0.6f));
    const uint32_t c4 = add(vec3(0.2f, 0.3f, -1.0f), vec2(0.9f, 0.55f));  // mirrored
    m.indices = {a, b, c1, b, a, c2, a, b, c3, b, a, c4};
    return m;
}

TangentMesh make_large_grid(int triangles) {
    const int n = std::max(1, int(std::sqrt(double(triangles) / 2.0)));
    TangentMesh m =
        bumpy_grid("large grid", n, n, [](int, int, float x, float y) { return vec2(fold(x), y); });
    return m;
}

double angle_degrees(const vec3& a, const vec3& b) {
    const glm::dvec3 x(a), y(b);
    return std::atan2(glm::length(glm::cross(x, y)), glm::dot(x, y)) * 180.0 / M_PI;
}

}  // namespace relief::test
