// renderer/scene/displace.cpp: Relief's own tessellation and displacement (docs/displacement.md).
//
// Every base triangle is split into three quads (corner, edge midpoint, centroid, edge midpoint),
// each an (n+1) x (n+1) vertex grid, so that a base edge carries 2n micro-edges: the level. The
// same grids are either triangulated (`tessellate`: Embree triangles) or handed to Embree as grid
// primitives (`embree_grid`), with identical micro-triangles: every cell is split as Embree splits
// a grid cell, ((i,j), (i+1,j), (i,j+1)) and ((i+1,j+1), (i,j+1), (i+1,j)).
//
// Watertight by construction:
//  - a base edge's level is a property of the edge (the larger of both sides' requirements), and
//    a triangle tessellated finer than one of its edges snaps that edge's vertices onto the
//    edge's own points (the extra cells collapse into degenerate triangles, which no ray hits);
//  - vertices weld by position within a tolerance (weld_positions), and vertices on base edges
//    and corners are computed from the welded endpoints in a canonical order, so both sides get
//    bit-identical base positions, also across uv seams and hard normals;
//  - those shared vertices move by one displacement: the mean of every side's height along the
//    normalized sum of every side's smooth normal (a cube's corner moves along its diagonal).
// Elsewhere a vertex moves by (h(uv) - midlevel) D along its unit smooth normal: the surface
// bump mapping and POM assume (docs/height-maps.md). Its shading normal is the height field's
// normal there, cross(dP/du + D h_u N, dP/dv + D h_v N) with the base triangle's dP/du, dP/dv, the
// formula of bump_map and parallax, so that shading differs between the modes only by what the
// technique does.
#include "renderer/scene/displace.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <sstream>
#include <unordered_map>

#include "renderer/shading/height_source.h"
#include "renderer/shading/plugin.h"
#include "renderer/util/error.h"
#include "renderer/util/memory.h"

namespace relief {

namespace {

constexpr size_t kMaxMicroTriangles = size_t(200) * 1000 * 1000;

/// A base edge's size on screen (pixels, at its midpoint's depth; 0 behind the camera) and in
/// height texels (0 for procedural heights, which have none).
struct EdgeSize {
    float pixels = 0.0f;
    float texels = 0.0f;
};

EdgeSize edge_size(const HeightSource& height, const vec3& a, const vec3& b, vec2 uv_a, vec2 uv_b,
                   const Camera& camera, float pixels_per_unit_at_1) {
    EdgeSize s;
    const vec3 eye(camera.camera_to_world[3]);
    const vec3 forward = -glm::normalize(vec3(camera.camera_to_world[2]));
    const float z = glm::dot(0.5f * (a + b) - eye, forward);
    if (z > 1e-4f) s.pixels = glm::length(b - a) * pixels_per_unit_at_1 / z;
    const vec2 texel = height.texel_size();
    if (texel.x > 0.0f) {
        const vec2 d = glm::abs(uv_b - uv_a);
        s.texels = std::max(d.x / texel.x, d.y / texel.y);
    }
    return s;
}

/// Adaptive level of one base edge: micro-edges of `edge_pixels` on screen, at least 2 and at
/// most max_level (2 behind the camera). An image height adds a texel rule: with texel_density
/// 0 (renders) no finer than one micro-edge per texel; with texel_density d > 0 (comparison
/// references) also at least d micro-edges per texel where the edge is in front of the camera.
int adaptive_level(const DisplacementSpec& spec, const EdgeSize& size, float texel_density) {
    float level = size.pixels / spec.edge_pixels;
    if (size.texels > 0.0f) {
        if (texel_density <= 0.0f)
            level = std::min(level, size.texels);
        else if (size.pixels > 0.0f)
            level = std::max(level, size.texels * texel_density);
    }
    if (!std::isfinite(level)) level = float(spec.max_level);
    return std::clamp(int(std::ceil(level)), 2, std::max(2, spec.max_level));
}

struct EdgeKey {
    uint32_t a, b;  ///< welded vertex ids, a < b
    bool operator<(const EdgeKey& o) const { return a != o.a ? a < o.a : b < o.b; }
};

/// Where a grid vertex lies: a corner or base-edge point shared with other triangles (slot into
/// the shared accumulators), or the triangle's own.
struct VertexPlace {
    vec3 bary{0.0f};    ///< barycentric coordinates in the base triangle
    int64_t slot = -1;  ///< shared vertex, or -1
    bool canonical = false;
    uint32_t wa = 0, wb = 0;  ///< canonical endpoints (welded ids) for shared vertices
    float t = 0.0f;           ///< position along wa -> wb
};

/// Refuses a displacement of more than kMaxMicroTriangles micro-triangles on one mesh.
void check_micro_count(const Mesh& base, size_t micro_count) {
    if (micro_count > kMaxMicroTriangles)
        throw InputError("mesh \"" + base.name + "\": displacement would build " +
                         std::to_string(micro_count) + " micro-triangles (more than " +
                         std::to_string(kMaxMicroTriangles) +
                         "); lower `level`, `max_level` or raise `edge_length`");
}

/// `embree_subdiv`: the base mesh as Embree subdivision geometry with the same edge levels; Embree
/// tessellates and calls back for the displacement (renderer/accel/accel.cpp).
template <class EdgeOf>
Mesh subdiv_mesh(const Mesh& base, const DisplacementSpec& spec, const std::vector<uint32_t>& weld,
                 const std::map<EdgeKey, int>& edge_half, const EdgeOf& edge_of,
                 DisplacementStats& stats) {
    auto sd = std::make_shared<SubdivDisplacement>();
    sd->height = spec.height;
    const size_t tri_count = base.triangle_count();
    size_t micro_count = 0;
    sd->welded.resize(base.indices.size());
    sd->welded_normals.assign(base.positions.size(), vec3(0.0f));
    sd->edge_levels.resize(base.indices.size());
    for (size_t t = 0; t < tri_count; ++t) {
        const uint32_t* c = &base.indices[3 * t];
        vec3 face = glm::cross(base.positions[c[1]] - base.positions[c[0]],
                               base.positions[c[2]] - base.positions[c[0]]);
        const float face_len = glm::length(face);
        face = face_len > 0.0f ? face / face_len : vec3(0, 1, 0);
        int n_tri = 1;
        for (int k = 0; k < 3; ++k) {
            const uint32_t v = c[k];
            sd->welded[3 * t + size_t(k)] = weld[v];
            const vec3 n = base.normals.empty()
                               ? face
                               : glm::normalize(base.normal_to_world * base.normals[v]);
            sd->welded_normals[weld[v]] += n;
            const int half = edge_half.at(edge_of(c[k], c[(k + 1) % 3]));
            sd->edge_levels[3 * t + size_t(k)] = float(2 * half);
            n_tri = std::max(n_tri, half);
        }
        micro_count += 6 * size_t(n_tri) * size_t(n_tri);  // as Relief would dice
    }
    // Embree dices as finely: the same bound as Relief's own tessellation (a uniform level
    // 16384 cube, 805 M micro-triangles, took minutes in Embree's build).
    check_micro_count(base, micro_count);
    stats.micro_triangles += micro_count;
    for (vec3& n : sd->welded_normals) {
        const float len = glm::length(n);
        if (len > 0.0f) n /= len;
    }
    sd->uvs = base.uvs[size_t(spec.height->uv_set())];

    // Seams: the sides of every welded edge (in triangle order, so that every side sums the
    // same heights in the same order) and the mean height of every welded corner.
    std::map<EdgeKey, std::vector<SubdivDisplacement::EdgeSide>> sides;
    std::vector<double> corner_sum(base.positions.size(), 0.0);
    std::vector<uint32_t> corner_n(base.positions.size(), 0);
    sd->corners.resize(3 * tri_count);
    sd->on_edge_tolerance.resize(tri_count);
    for (size_t t = 0; t < tri_count; ++t) {
        const uint32_t* c = &base.indices[3 * t];
        float extent = 0.0f, min_altitude = kInfinity;
        for (int k = 0; k < 3; ++k) {
            const vec3& p = base.positions[c[k]];
            sd->corners[3 * t + size_t(k)] = p;
            extent = std::max({extent, std::abs(p.x), std::abs(p.y), std::abs(p.z)});
            const vec3& a = base.positions[c[(k + 1) % 3]];
            const vec3& b = base.positions[c[(k + 2) % 3]];
            const float len = glm::length(b - a);
            if (len > 0.0f)
                min_altitude = std::min(min_altitude, glm::length(glm::cross(b - a, p - a)) / len);
            const EdgeKey key = edge_of(c[k], c[(k + 1) % 3]);
            const bool forward = weld[c[k]] == key.a;
            const vec2 &uv0 = sd->uvs[c[k]], &uv1 = sd->uvs[c[(k + 1) % 3]];
            sides[key].push_back(forward ? SubdivDisplacement::EdgeSide{uv0, uv1}
                                         : SubdivDisplacement::EdgeSide{uv1, uv0});
            corner_sum[weld[c[k]]] += double(spec.height->height(sd->uvs[c[k]]));
            ++corner_n[weld[c[k]]];
        }
        // Float positions carry a relative error of about 6e-8 of their magnitude: a point on
        // an edge has a barycentric within a few of those over the triangle's smallest
        // altitude. The nearest interior points of the finest tessellation (16 384 micro-edges)
        // lie 6e-5 away, so 16 units of rounding separate them for any sane triangle.
        const float ratio = min_altitude > 0.0f ? extent / min_altitude : 1.0f;
        sd->on_edge_tolerance[t] = 16.0f * 1.2e-7f * std::max(1.0f, ratio);
    }
    std::map<EdgeKey, uint32_t> first;
    for (const auto& [key, list] : sides) {
        first[key] = uint32_t(sd->sides.size());
        sd->sides.insert(sd->sides.end(), list.begin(), list.end());
    }
    sd->edge_first.resize(3 * tri_count);
    sd->edge_count.resize(3 * tri_count);
    for (size_t t = 0; t < tri_count; ++t)
        for (int k = 0; k < 3; ++k) {
            const EdgeKey key =
                edge_of(base.indices[3 * t + size_t(k)], base.indices[3 * t + size_t((k + 1) % 3)]);
            sd->edge_first[3 * t + size_t(k)] = first.at(key);
            sd->edge_count[3 * t + size_t(k)] = uint32_t(sides.at(key).size());
        }
    sd->corner_heights.assign(base.positions.size(), 0.0f);
    for (size_t v = 0; v < base.positions.size(); ++v)
        if (corner_n[v] > 0) sd->corner_heights[v] = float(corner_sum[v] / double(corner_n[v]));

    Mesh out = base;
    out.name = base.name + " (displaced by Embree)";
    out.subdiv = sd;
    out.displaced = true;
    stats.base_triangles += tri_count;
    stats.bytes += sd->welded.size() * sizeof(uint32_t) + sd->welded_normals.size() * sizeof(vec3) +
                   sd->edge_levels.size() * sizeof(float) + sd->uvs.size() * sizeof(vec2) +
                   sd->corners.size() * sizeof(vec3) +
                   sd->on_edge_tolerance.size() * sizeof(float) +
                   (sd->edge_first.size() + sd->edge_count.size()) * sizeof(uint32_t) +
                   sd->sides.size() * sizeof(SubdivDisplacement::EdgeSide) +
                   sd->corner_heights.size() * sizeof(float);
    return out;
}

Mesh displace_mesh(const Mesh& base, const DisplacementSpec& spec, const Camera& camera,
                   int image_height, float texel_density, DisplacementStats& stats) {
    const bool as_grids = spec.method == DisplacementSpec::Method::EmbreeGrid;
    const HeightSource& height = *spec.height;
    const int uv_set = height.uv_set();
    if (base.uvs.size() <= size_t(uv_set) || base.uvs[size_t(uv_set)].empty())
        throw InputError("mesh \"" + base.name +
                         "\": displacement needs texture coordinates (uv set " +
                         std::to_string(uv_set) + ") to read its height");
    const auto& uvs = base.uvs[size_t(uv_set)];
    const size_t tri_count = base.triangle_count();
    const std::vector<uint32_t> weld = weld_positions(base);
    const float pixels_per_unit_at_1 = float(image_height) / (2.0f * std::tan(0.5f * camera.yfov));

    // Per welded edge: its level (half-edge segments n_e = level / 2) and its first shared slot.
    std::map<EdgeKey, int> edge_half;
    const auto edge_of = [&](uint32_t i, uint32_t j) {
        const uint32_t a = weld[i], b = weld[j];
        return a < b ? EdgeKey{a, b} : EdgeKey{b, a};
    };
    std::map<EdgeKey, EdgeSize> edge_sizes;
    for (size_t t = 0; t < tri_count; ++t) {
        for (int k = 0; k < 3; ++k) {
            const uint32_t i = base.indices[3 * t + size_t(k)];
            const uint32_t j = base.indices[3 * t + size_t((k + 1) % 3)];
            const EdgeSize size = edge_size(height, base.positions[i], base.positions[j], uvs[i],
                                            uvs[j], camera, pixels_per_unit_at_1);
            const int level =
                spec.adaptive ? adaptive_level(spec, size, texel_density) : std::max(2, spec.level);
            const EdgeKey key = edge_of(i, j);
            int& n = edge_half[key];
            n = std::max(n, (level + 1) / 2);
            EdgeSize& s = edge_sizes[key];
            s.pixels = std::max(s.pixels, size.pixels);
            s.texels = std::max(s.texels, size.texels);
        }
    }
    // Converged (docs/displacement.md): over the visible area, at least one micro-triangle per
    // height texel, that is micro-edges of at most one texel; a procedural height has no texels,
    // and there the micro-edges must be at most a pixel on screen.
    for (const auto& [key, n] : edge_half) {
        const EdgeSize& s = edge_sizes[key];
        const float px = s.pixels / float(2 * n), tx = s.texels / float(2 * n);
        stats.max_micro_edge_pixels = std::max(stats.max_micro_edge_pixels, px);
        if (!(s.pixels > 0.0f)) continue;  // behind the camera
        stats.max_micro_edge_texels = std::max(stats.max_micro_edge_texels, tx);
        if (s.texels > 0.0f ? tx > 1.0f : px > 1.0f) ++stats.unconverged_edges;
    }
    std::map<EdgeKey, int64_t> edge_slot;
    int64_t slots = int64_t(base.positions.size());  // corners: the welded id itself
    stats.min_level = stats.min_level == 0 ? INT32_MAX : stats.min_level;
    for (const auto& [key, n] : edge_half) {
        edge_slot[key] = slots;
        slots += 2 * n - 1;  // the points strictly between the endpoints
        stats.min_level = std::min(stats.min_level, 2 * n);
        stats.max_level = std::max(stats.max_level, 2 * n);
    }

    if (spec.method == DisplacementSpec::Method::EmbreeSubdiv)
        return subdiv_mesh(base, spec, weld, edge_half, edge_of, stats);

    // Per triangle: its grid size and where its vertices and triangles start.
    std::vector<int> tri_n(tri_count);
    std::vector<size_t> first_vertex(tri_count + 1, 0), first_triangle(tri_count + 1, 0);
    for (size_t t = 0; t < tri_count; ++t) {
        int n = 1;
        for (int k = 0; k < 3; ++k)
            n = std::max(n, edge_half[edge_of(base.indices[3 * t + size_t(k)],
                                              base.indices[3 * t + size_t((k + 1) % 3)])]);
        tri_n[t] = n;
        first_vertex[t + 1] = first_vertex[t] + 3 * size_t(n + 1) * size_t(n + 1);
        first_triangle[t + 1] = first_triangle[t] + 3 * 2 * size_t(n) * size_t(n);
    }
    const size_t vertex_count = first_vertex[tri_count];
    const size_t micro_count = first_triangle[tri_count];
    check_micro_count(base, micro_count);
    // What they take at the peak, Relief's arrays and Embree's BVH build together, against
    // this machine's memory (docs/displacement.md: 112 bytes per micro-triangle as a triangle
    // mesh once built, 23 as grids; a uniform level 4096 plane, 50 M micro-triangles, peaked
    // at 7.0 GB, 140 bytes each): 200 M micro-triangles as a mesh are 28 GB.
    const double bytes = double(micro_count) * (as_grids ? 30.0 : 140.0);
    const double memory = physical_memory_bytes();
    if (memory > 0.0 && bytes > 0.5 * memory) {
        char text[320];
        std::snprintf(
            text, sizeof text,
            "\": displacement would build %zu micro-triangles, about %.1f GB as %s, "
            "more than half of this machine's %.1f GB of memory; lower `level`, "
            "`max_level` or raise `edge_length`%s",
            micro_count, bytes / 1e9, as_grids ? "grids" : "a triangle mesh", memory / 1e9,
            as_grids ? "" : ", or use `method: embree_grid` (about 30 bytes each, not 140)");
        throw InputError("mesh \"" + base.name + text);
    }

    Mesh out;
    out.name = base.name + " (displaced)";
    out.material = base.material;
    out.displaced = true;
    // Grids end with one padding vertex (below): room for it now, so that it costs no copy.
    const size_t capacity = vertex_count + (as_grids ? 1 : 0);
    out.positions.reserve(capacity);
    out.normals.reserve(capacity);
    out.positions.resize(vertex_count);
    out.normals.resize(vertex_count);
    out.uvs.resize(base.uvs.size());
    for (auto& set : out.uvs) {
        set.reserve(capacity);
        set.resize(vertex_count);
    }
    if (!base.colors.empty()) {
        out.colors.reserve(capacity);
        out.colors.resize(vertex_count);
    }
    if (!as_grids) out.indices.resize(3 * micro_count);  // grids number their cells instead
    out.grids.resize(3 * tri_count);
    std::vector<vec3> direction(vertex_count);
    std::vector<float> heights(vertex_count);
    std::vector<int64_t> vertex_slot(vertex_count, -1);

    const float D = height.scale(), m = height.midlevel();
    tbb::parallel_for(size_t(0), tri_count, [&](size_t t) {
        const uint32_t c[3] = {base.indices[3 * t], base.indices[3 * t + 1],
                               base.indices[3 * t + 2]};
        const vec3 p[3] = {base.positions[c[0]], base.positions[c[1]], base.positions[c[2]]};
        vec3 face = glm::cross(p[1] - p[0], p[2] - p[0]);
        const float face_len = glm::length(face);
        face = face_len > 0.0f ? face / face_len : vec3(0, 1, 0);
        vec3 nrm[3];
        for (int k = 0; k < 3; ++k)
            nrm[k] = base.normals.empty() ? face : base.normal_to_world * base.normals[c[k]];
        // dP/du, dP/dv of the height's uv set (pbrt-v4's triangle derivatives).
        vec3 dpdu(0.0f), dpdv(0.0f);
        {
            const vec2 d02 = uvs[c[0]] - uvs[c[2]], d12 = uvs[c[1]] - uvs[c[2]];
            const float det = d02.x * d12.y - d02.y * d12.x;
            if (std::abs(det) > 1e-20f) {
                dpdu = (d12.y * (p[0] - p[2]) - d02.y * (p[1] - p[2])) / det;
                dpdv = (d02.x * (p[1] - p[2]) - d12.x * (p[0] - p[2])) / det;
            }
        }
        const int n = tri_n[t];
        const vec3 corner[3] = {vec3(1, 0, 0), vec3(0, 1, 0), vec3(0, 0, 1)};
        const vec3 centroid(1.0f / 3.0f);
        const size_t quad_vertices = size_t(n + 1) * size_t(n + 1);
        const size_t quad_triangles = 2 * size_t(n) * size_t(n);
        for (int q = 0; q < 3; ++q) {
            Mesh::Grid& grid = out.grids[3 * t + size_t(q)];
            grid.first_vertex = uint32_t(first_vertex[t] + size_t(q) * quad_vertices);
            grid.width = grid.height = uint32_t(n + 1);
            grid.first_triangle = uint32_t(first_triangle[t] + size_t(q) * quad_triangles);
        }
        // One task per grid row (a plane has only two base triangles).
        tbb::parallel_for(0, 3 * (n + 1), [&](int row) {
            const int q = row / (n + 1), j = row % (n + 1);
            const int next = (q + 1) % 3, prev = (q + 2) % 3;
            const vec3 A = corner[q], B = 0.5f * (corner[q] + corner[next]),
                       Dm = 0.5f * (corner[prev] + corner[q]);
            size_t v = first_vertex[t] + size_t(q) * quad_vertices + size_t(j) * size_t(n + 1);
            {
                for (int i = 0; i <= n; ++i, ++v) {
                    const float s = float(i) / float(n), tt = float(j) / float(n);
                    VertexPlace place;
                    // Base-edge points: index along the edge in the edge's own partition.
                    const auto on_edge = [&](int from, int to, int index_2n) {
                        const EdgeKey key = edge_of(c[from], c[to]);
                        const int ne = edge_half.at(key);
                        // Snap onto the edge's points (its level may be lower than n).
                        const int e = int(std::lround(double(index_2n) * ne / n));
                        const bool forward = weld[c[from]] == key.a;
                        const int ec = forward ? e : 2 * ne - e;  // from key.a
                        if (ec == 0 || ec == 2 * ne) {
                            place.slot = ec == 0 ? key.a : key.b;
                            place.wa = place.wb = uint32_t(place.slot);
                            place.t = 0.0f;
                        } else {
                            place.slot = edge_slot.at(key) + (ec - 1);
                            place.wa = key.a;
                            place.wb = key.b;
                            place.t = float(ec) / float(2 * ne);
                        }
                        place.canonical = true;
                    };
                    if (i == 0 && j == 0) {
                        place.slot = weld[c[q]];
                        place.wa = place.wb = weld[c[q]];
                        place.canonical = true;
                    } else if (j == 0) {
                        on_edge(q, next, i);  // corner q -> midpoint of (q, next)
                    } else if (i == 0) {
                        on_edge(q, prev, j);  // corner q -> midpoint of (prev, q)
                    } else if (i == n && j == n) {
                        place.bary = centroid;
                    } else if (i == n) {
                        place.bary = (1.0f - tt) * B + tt * centroid;  // shared with quad next
                    } else if (j == n) {
                        place.bary = (1.0f - s) * Dm + s * centroid;  // shared with quad prev
                    } else {
                        place.bary = (1.0f - s) * (1.0f - tt) * A + s * (1.0f - tt) * B +
                                     s * tt * centroid + (1.0f - s) * tt * Dm;
                    }
                    vec3 pos;
                    if (place.canonical) {
                        const vec3& pa = base.positions[place.wa];
                        const vec3& pb = base.positions[place.wb];
                        pos = place.wa == place.wb ? pa : pa + (pb - pa) * place.t;
                        // Barycentric coordinates of that point in this triangle, for uvs.
                        const vec3 e1 = p[1] - p[0], e2 = p[2] - p[0], r = pos - p[0];
                        const float d11 = glm::dot(e1, e1), d12 = glm::dot(e1, e2),
                                    d22 = glm::dot(e2, e2);
                        const float r1 = glm::dot(r, e1), r2 = glm::dot(r, e2);
                        const float det = d11 * d22 - d12 * d12;
                        if (det > 0.0f) {
                            const float b1 = (d22 * r1 - d12 * r2) / det;
                            const float b2 = (d11 * r2 - d12 * r1) / det;
                            place.bary = vec3(1.0f - b1 - b2, b1, b2);
                        } else {
                            place.bary = centroid;
                        }
                        vertex_slot[v] = place.slot;
                    } else {
                        pos = place.bary.x * p[0] + place.bary.y * p[1] + place.bary.z * p[2];
                    }
                    const vec3& b = place.bary;
                    for (size_t set = 0; set < base.uvs.size(); ++set) {
                        const auto& u = base.uvs[set];
                        out.uvs[set][v] = b.x * u[c[0]] + b.y * u[c[1]] + b.z * u[c[2]];
                    }
                    if (!base.colors.empty()) {
                        const auto& k = base.colors;
                        out.colors[v] = b.x * k[c[0]] + b.y * k[c[1]] + b.z * k[c[2]];
                    }
                    vec3 nv = b.x * nrm[0] + b.y * nrm[1] + b.z * nrm[2];
                    const float nv_len = glm::length(nv);
                    nv = nv_len > 0.0f ? nv / nv_len : face;
                    const HeightSample hs = height.eval(out.uvs[size_t(uv_set)][v]);
                    out.positions[v] = pos;
                    direction[v] = nv;
                    heights[v] = hs.h;
                    out.normals[v] = relief_normal(dpdu, dpdv, nv, D, hs);  // for shading
                }
            }
        });
        // Cells as Embree splits them.
        if (as_grids) return;
        tbb::parallel_for(0, 3 * n, [&](int row) {
            const int q = row / n, j = row % n;
            const size_t v0 = first_vertex[t] + size_t(q) * quad_vertices;
            const auto at = [&](int i, int jj) {
                return uint32_t(v0 + size_t(jj) * size_t(n + 1) + size_t(i));
            };
            size_t tri = first_triangle[t] + size_t(q) * quad_triangles + 2 * size_t(j) * size_t(n);
            for (int i = 0; i < n; ++i, tri += 2) {
                uint32_t* idx = &out.indices[3 * tri];
                idx[0] = at(i, j), idx[1] = at(i + 1, j), idx[2] = at(i, j + 1);
                idx[3] = at(i + 1, j + 1), idx[4] = at(i, j + 1), idx[5] = at(i + 1, j);
            }
        });
    });

    // Shared vertices: one displacement for every side, accumulated in vertex order (the same
    // sums in every run, whatever the thread count).
    std::vector<vec3> sum_n(size_t(slots), vec3(0.0f));
    std::vector<double> sum_h(size_t(slots), 0.0);
    std::vector<uint32_t> count(size_t(slots), 0);
    for (size_t v = 0; v < vertex_count; ++v) {
        const int64_t s = vertex_slot[v];
        if (s < 0) continue;
        sum_n[size_t(s)] += direction[v];
        sum_h[size_t(s)] += heights[v];
        ++count[size_t(s)];
    }
    tbb::parallel_for(size_t(0), vertex_count, [&](size_t v) {
        const int64_t s = vertex_slot[v];
        vec3 dir = direction[v];
        float h = heights[v];
        if (s >= 0) {
            const float len = glm::length(sum_n[size_t(s)]);
            if (len > 0.0f) dir = sum_n[size_t(s)] / len;
            h = float(sum_h[size_t(s)] / double(count[size_t(s)]));
        }
        out.positions[v] += dir * ((h - m) * D);
    });

    if (as_grids) {
        // One padding vertex (a copy of the last) so that Embree can share the positions
        // instead of copying them: it reads 16 bytes at the last vertex (Mesh::padded).
        out.positions.push_back(out.positions.back());
        out.normals.push_back(out.normals.back());
        for (auto& set : out.uvs) set.push_back(set.back());
        if (!out.colors.empty()) out.colors.push_back(out.colors.back());
        out.padded = true;
    }
    stats.base_triangles += tri_count;
    stats.micro_triangles += micro_count;
    stats.micro_vertices += vertex_count;
    stats.bytes += vertex_count * (sizeof(vec3) * 2 + sizeof(vec2) * base.uvs.size()) +
                   out.indices.size() * sizeof(uint32_t) + out.grids.size() * sizeof(Mesh::Grid);
    return out;
}

}  // namespace

// Not only bit-identical positions weld: the sides of a seam often differ in the last bits (a
// cube's face corners at -0.5 + 1/3 and 0.5 - 2/3; most exporters), and an unwelded seam would
// be displaced twice, along two normals, and open wherever the relief pushes outwards.
std::vector<uint32_t> weld_positions(const Mesh& mesh) {
    vec3 lo(kInfinity), hi(-kInfinity);
    for (const vec3& p : mesh.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
    const float diagonal = mesh.positions.empty() ? 0.0f : glm::length(hi - lo);
    const float eps = std::max(1e-6f * diagonal, 1e-30f);
    // Cells of size eps: a vertex's group representative lies in one of its 27 neighbour cells.
    struct CellHash {
        size_t operator()(const glm::ivec3& c) const {
            return (size_t(uint32_t(c.x)) * 73856093u) ^ (size_t(uint32_t(c.y)) * 19349663u) ^
                   (size_t(uint32_t(c.z)) * 83492791u);
        }
    };
    std::unordered_map<glm::ivec3, std::vector<uint32_t>, CellHash> cells;
    const auto cell_of = [&](const vec3& p) {
        const glm::dvec3 q = glm::floor(glm::dvec3(p - lo) / double(eps));
        return glm::ivec3(glm::clamp(q, glm::dvec3(-2e9), glm::dvec3(2e9)));
    };
    std::vector<uint32_t> weld(mesh.positions.size());
    for (size_t i = 0; i < mesh.positions.size(); ++i) {
        const vec3& p = mesh.positions[i];
        const glm::ivec3 c = cell_of(p);
        uint32_t found = uint32_t(i);
        for (int dz = -1; dz <= 1 && found == i; ++dz)
            for (int dy = -1; dy <= 1 && found == i; ++dy)
                for (int dx = -1; dx <= 1 && found == i; ++dx) {
                    const auto it = cells.find(c + glm::ivec3(dx, dy, dz));
                    if (it == cells.end()) continue;
                    for (uint32_t r : it->second) {
                        const vec3 d = glm::abs(mesh.positions[r] - p);
                        if (d.x <= eps && d.y <= eps && d.z <= eps && r < found) found = r;
                    }
                }
        weld[i] = found;
        if (found == i) cells[c].push_back(uint32_t(i));
    }
    return weld;
}

std::string DisplacementStats::summary() const {
    if (meshes == 0) return "";
    std::ostringstream s;
    s.setf(std::ios::fixed);
    s.precision(2);
    s << "displacement " << method << ": " << double(micro_triangles) / 1e6
      << " M micro-triangles from " << base_triangles << " base triangles, levels " << min_level
      << "-" << max_level << ", " << seconds << " s, " << double(bytes) / (1024.0 * 1024.0)
      << " MiB of vertex data; largest micro-edge " << max_micro_edge_pixels << " px";
    if (max_micro_edge_texels > 0.0f) s << ", " << max_micro_edge_texels << " height texels";
    s << ": " << convergence();
    return s.str();
}

float SubdivDisplacement::height_at(uint32_t tri, const vec3& p, vec2 uv) const {
    const vec3* c = &corners[3 * size_t(tri)];
    // Barycentric coordinates of p (on the pinned, flat base triangle), in double.
    const glm::dvec3 e1 = glm::dvec3(c[1]) - glm::dvec3(c[0]),
                     e2 = glm::dvec3(c[2]) - glm::dvec3(c[0]);
    const glm::dvec3 r = glm::dvec3(p) - glm::dvec3(c[0]);
    const double d11 = glm::dot(e1, e1), d12 = glm::dot(e1, e2), d22 = glm::dot(e2, e2);
    const double det = d11 * d22 - d12 * d12;
    if (!(det > 0.0)) return height->height(uv);
    const double b1 = (d22 * glm::dot(r, e1) - d12 * glm::dot(r, e2)) / det;
    const double b2 = (d11 * glm::dot(r, e2) - d12 * glm::dot(r, e1)) / det;
    const double b[3] = {1.0 - b1 - b2, b1, b2};
    const double tol = on_edge_tolerance[tri];
    const int zeros =
        int(std::abs(b[0]) < tol) + int(std::abs(b[1]) < tol) + int(std::abs(b[2]) < tol);
    if (zeros == 0) return height->height(uv);
    if (zeros >= 2) {  // a corner: the one p is at
        const int k = b[0] > b[1] ? (b[0] > b[2] ? 0 : 2) : (b[1] > b[2] ? 1 : 2);
        return corner_heights[welded[3 * size_t(tri) + size_t(k)]];
    }
    // On the face edge opposite the zero barycentric: from corner (k + 1) % 3 to (k + 2) % 3.
    const int k = std::abs(b[0]) < tol ? 0 : std::abs(b[1]) < tol ? 1 : 2;
    const size_t edge = 3 * size_t(tri) + size_t((k + 1) % 3);
    const int ia = (k + 1) % 3, ib = (k + 2) % 3;
    const bool forward =
        welded[3 * size_t(tri) + size_t(ia)] < welded[3 * size_t(tri) + size_t(ib)];
    // Along the welded edge from its lower welded end: the same number on every side.
    const glm::dvec3 A(c[forward ? ia : ib]), B(c[forward ? ib : ia]);
    const double t =
        std::clamp(glm::dot(glm::dvec3(p) - A, B - A) / glm::dot(B - A, B - A), 0.0, 1.0);
    const float tf = float(t);
    double sum = 0.0;
    const uint32_t n = edge_count[edge];
    for (uint32_t i = 0; i < n; ++i) {
        const EdgeSide& s = sides[edge_first[edge] + i];
        sum += double(height->height(s.uv_a + (s.uv_b - s.uv_a) * tf));
    }
    return float(sum / double(std::max(n, 1u)));
}

std::string DisplacementStats::convergence() const {
    std::ostringstream s;
    s.setf(std::ios::fixed);
    s.precision(2);
    if (unconverged_edges == 0) {
        s << "converged (visible micro-edges of at most 1 height texel, or of 1 px where the "
             "height is procedural)";
    } else {
        s << "NOT converged on " << unconverged_edges << " base edges: ";
        if (max_micro_edge_texels > 1.0f)
            s << "micro-edges span up to " << max_micro_edge_texels
              << " height texels, so sub-texel relief is shaded but not diced (lower "
                 "`edge_length` about that many times, or raise `level`/`max_level`)";
        else
            s << "micro-edges of up to " << max_micro_edge_pixels
              << " px (raise `level`/`max_level` or lower `edge_length`)";
    }
    return s.str();
}

DisplacementStats displace_scene(Scene& scene, const Camera& camera, int /*image_width*/,
                                 int image_height, float texel_density) {
    DisplacementStats stats;
    const auto start = std::chrono::steady_clock::now();
    std::vector<std::string> methods;
    for (Mesh& mesh : scene.meshes) {
        if (mesh.material < 0) continue;
        Material& material = scene.materials[size_t(mesh.material)];
        const DisplacementSpec* spec = nullptr;
        for (const auto& d : material.detail)
            if (d->displacement()) spec = d->displacement();
        if (!spec || spec->height->is_constant()) continue;  // scale 0: the base geometry
        Mesh displaced = displace_mesh(mesh, *spec, camera, image_height, texel_density, stats);
        const char* method = spec->method == DisplacementSpec::Method::EmbreeGrid ? "embree_grid"
                             : spec->method == DisplacementSpec::Method::EmbreeSubdiv
                                 ? "embree_subdiv"
                                 : "tessellate";
        if (spec->method != DisplacementSpec::Method::EmbreeGrid) displaced.grids.clear();
        if (std::find(methods.begin(), methods.end(), method) == methods.end())
            methods.push_back(method);
        mesh = std::move(displaced);
        ++stats.meshes;
    }
    // The geometry carries the relief now; the techniques have nothing left to do per hit, but
    // on Embree's subdivision surfaces, whose shading normal comes from the height per hit.
    for (Material& material : scene.materials)
        std::erase_if(material.detail, [](const auto& d) {
            return d->displacement() != nullptr &&
                   d->displacement()->method != DisplacementSpec::Method::EmbreeSubdiv;
        });
    for (size_t i = 0; i < methods.size(); ++i) stats.method += (i ? ", " : "") + methods[i];
    if (stats.min_level == INT32_MAX) stats.min_level = 0;  // meshes without triangles
    stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return stats;
}

}  // namespace relief
