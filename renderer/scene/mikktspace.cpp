// renderer/scene/mikktspace.cpp: MikkTSpace vertex tangents (Mikkelsen 2008), written from the
// published algorithm: weld corners, set
// degenerate triangles aside, per-triangle derivatives, groups of one handedness around each
// vertex, subgroups by angle, angle-weighted averages, degenerate corners copied last.
//
// The decisions that change a result by more than rounding (which corners weld, which
// triangles are degenerate or "group with any", the handedness, which triangles pair across an
// edge) follow the reference's rules exactly, in float arithmetic, so that the tangents agree
// with other MikkTSpace implementations (tests/oracle). This file is compiled with
// -ffp-contract=off (as the whole project is, CMakeLists.txt): a fused multiply-add in the signed
// uv area would turn an exactly zero area into a tiny one of either sign.
#include "renderer/scene/mikktspace.h"

#include <algorithm>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#include "renderer/math/sampler.h"

namespace relief {
namespace {

constexpr uint32_t kNone = 0xffffffffu;

// Per-triangle flags.
constexpr uint8_t kGroupWithAny = 1;      // zero uv area or zero derivative: joins any group
constexpr uint8_t kOrientPreserving = 2;  // positive signed uv area (raw glTF uvs)

// The reference's zero test: a magnitude at or below the smallest normal float is zero.
bool not_zero(float x) { return std::abs(x) > std::numeric_limits<float>::min(); }
bool not_zero(const vec3& v) { return not_zero(v.x) || not_zero(v.y) || not_zero(v.z); }

// Normalises v unless it is (numerically) zero, which is left as it is.
vec3 normalize_if_not_zero(const vec3& v) {
    if (!not_zero(v)) return v;
    return v * (1.0f / std::sqrt(glm::dot(v, v)));
}

// v without its component along the unit normal n, normalised unless zero.
vec3 project_on_plane(const vec3& v, const vec3& n) {
    return normalize_if_not_zero(v - n * glm::dot(n, v));
}

// Float bits for hashing, with -0 folded onto +0 (they compare equal).
uint32_t key_bits(float x) {
    if (x == 0.0f) return 0;
    uint32_t b;
    std::memcpy(&b, &x, sizeof b);
    return b;
}

// Gives every corner the id of its welded vertex: corners weld when position, normal and uv
// compare equal (float ==, so NaN never welds), whatever their input vertex index. Ids are
// dense, in order of first use. Corners sharing an input index are equal by construction, so
// only the referenced vertices are hashed (unlike the reference, corners of one index with a
// NaN attribute therefore share an id; their tangents are replaced by valid ones anyway).
std::vector<uint32_t> weld_corners(const TangentInput& mesh) {
    const size_t vertex_count = mesh.positions.size();
    std::vector<uint32_t> id_of_vertex(vertex_count, kNone);
    const auto same = [&](uint32_t a, uint32_t b) {
        return mesh.positions[a] == mesh.positions[b] && mesh.normals[a] == mesh.normals[b] &&
               mesh.uvs[a] == mesh.uvs[b];
    };
    const auto hash = [&](uint32_t v) {
        const vec3& p = mesh.positions[v];
        const vec3& n = mesh.normals[v];
        const vec2& t = mesh.uvs[v];
        uint32_t h = 0;
        for (float x : {p.x, p.y, p.z, n.x, n.y, n.z, t.x, t.y}) h = hash_combine(h, key_bits(x));
        return h;
    };
    size_t table_size = 16;
    while (table_size < 2 * std::min(vertex_count, mesh.indices.size())) table_size *= 2;
    std::vector<uint32_t> table(table_size, kNone);  // representative input vertex per slot
    std::vector<uint32_t> id_of_rep;                 // welded id of a representative, by slot
    id_of_rep.assign(table_size, kNone);
    uint32_t next_id = 0;
    for (uint32_t v : mesh.indices) {
        if (id_of_vertex[v] != kNone) continue;
        size_t slot = size_t(hash(v)) & (table_size - 1);
        while (table[slot] != kNone && !same(table[slot], v)) slot = (slot + 1) & (table_size - 1);
        if (table[slot] == kNone) {
            table[slot] = v;
            id_of_rep[slot] = next_id++;
        }
        id_of_vertex[v] = id_of_rep[slot];
    }
    std::vector<uint32_t> welded(mesh.indices.size());
    for (size_t c = 0; c < welded.size(); ++c) welded[c] = id_of_vertex[mesh.indices[c]];
    return welded;
}

// What the algorithm keeps per triangle.
struct Triangle {
    vec3 os{0.0f}, ot{0.0f};  // unit dP/ds and dP/dt (raw uvs), or zero
    float mag_s = 0.0f, mag_t = 0.0f;
    uint8_t flags = kGroupWithAny;
    uint32_t neighbour[3] = {kNone, kNone, kNone};  // across edge (corner k, corner k+1)
    uint32_t group[3] = {kNone, kNone, kNone};      // group of corner k
};

// A tangent space as the reference computes it, on raw glTF uvs.
struct Space {
    vec3 os{1, 0, 0}, ot{0, 1, 0};
    float mag_s = 1.0f, mag_t = 1.0f;
    bool orient_preserving = false;
    bool assigned = false;  // false: the reference's default, no group reached the corner
};

uint32_t next_corner(uint32_t k) { return k < 2 ? k + 1 : 0; }
uint32_t prev_corner(uint32_t k) { return k > 0 ? k - 1 : 2; }

// Derivatives (Mikkelsen 2008, eq. 18 and 19), magnitudes and orientation of one triangle.
void init_triangle(const TangentInput& mesh, size_t t, Triangle& tri) {
    const uint32_t* v = &mesh.indices[3 * t];
    const vec3 d1 = mesh.positions[v[1]] - mesh.positions[v[0]];
    const vec3 d2 = mesh.positions[v[2]] - mesh.positions[v[0]];
    const vec2 t21 = mesh.uvs[v[1]] - mesh.uvs[v[0]];
    const vec2 t31 = mesh.uvs[v[2]] - mesh.uvs[v[0]];
    const float area_x2 = t21.x * t31.y - t21.y * t31.x;
    const vec3 os = t31.y * d1 - t21.y * d2;
    const vec3 ot = -t31.x * d1 + t21.x * d2;
    if (area_x2 > 0.0f) tri.flags |= kOrientPreserving;
    if (!not_zero(area_x2)) return;
    const float abs_area = std::abs(area_x2);
    const float len_s = std::sqrt(glm::dot(os, os));
    const float len_t = std::sqrt(glm::dot(ot, ot));
    const float sign = area_x2 > 0.0f ? 1.0f : -1.0f;
    if (not_zero(len_s)) tri.os = os * (sign / len_s);
    if (not_zero(len_t)) tri.ot = ot * (sign / len_t);
    tri.mag_s = len_s / abs_area;
    tri.mag_t = len_t / abs_area;
    if (not_zero(tri.mag_s) && not_zero(tri.mag_t)) tri.flags &= uint8_t(~kGroupWithAny);
}

// Pairs good triangles across shared edges: an edge a->b meets an edge b->a of another
// triangle. Where more than two triangles share an edge, each unpaired edge takes the next
// unpaired opposite edge in triangle order, as the reference does.
void find_neighbours(const std::vector<uint32_t>& welded, const std::vector<uint32_t>& good,
                     std::vector<Triangle>& tris) {
    struct Edge {
        uint64_t key;     // (min id, max id)
        uint32_t corner;  // 3 * triangle + k: the edge from corner k to corner k+1
    };
    std::vector<Edge> edges;
    edges.reserve(3 * good.size());
    for (uint32_t t : good) {
        for (uint32_t k = 0; k < 3; ++k) {
            const uint32_t a = welded[3 * t + k], b = welded[3 * t + next_corner(k)];
            edges.push_back({uint64_t(std::min(a, b)) << 32 | std::max(a, b), 3 * t + k});
        }
    }
    std::sort(edges.begin(), edges.end(), [](const Edge& x, const Edge& y) {
        return x.key != y.key ? x.key < y.key : x.corner < y.corner;
    });
    const auto forward = [&](uint32_t corner) {
        return welded[corner] < welded[3 * (corner / 3) + next_corner(corner % 3)];
    };
    for (size_t i = 0; i < edges.size(); ++i) {
        const uint32_t a = edges[i].corner;
        if (tris[a / 3].neighbour[a % 3] != kNone) continue;
        for (size_t j = i + 1; j < edges.size() && edges[j].key == edges[i].key; ++j) {
            const uint32_t b = edges[j].corner;
            if (forward(a) == forward(b) || tris[b / 3].neighbour[b % 3] != kNone) continue;
            tris[a / 3].neighbour[a % 3] = b / 3;
            tris[b / 3].neighbour[b % 3] = a / 3;
            break;
        }
    }
}

// Which corner of triangle t is welded vertex w (good triangles have three distinct ids).
uint32_t corner_of(const std::vector<uint32_t>& welded, uint32_t t, uint32_t w) {
    return welded[3 * t] == w ? 0 : welded[3 * t + 1] == w ? 1 : 2;
}

// The triangles around one welded vertex that share one handedness and are connected across
// edges through that vertex.
struct Group {
    uint32_t vertex;  // welded id
    bool orient_preserving;
    uint32_t first, count;  // range in the member buffer
};

// Builds the groups (step 4 of the algorithm above): every corner of a triangle that is not "group
// with any" seeds a group unless one already holds it, and the group floods across the edges
// through its vertex to triangles of the same handedness. A "group with any" triangle takes
// the handedness of the first group that reaches it (the reference's one order dependency,
// here the same order: triangles, then corners, ascending). The member set of a flood is
// independent of visiting order, so an explicit stack replaces the reference's recursion.
std::vector<Group> build_groups(const std::vector<uint32_t>& welded,
                                const std::vector<uint32_t>& good, std::vector<Triangle>& tris,
                                std::vector<uint32_t>& members) {
    std::vector<Group> groups;
    std::vector<uint32_t> stack;
    members.clear();
    members.reserve(3 * good.size());
    for (uint32_t f : good) {
        for (uint32_t k = 0; k < 3; ++k) {
            Triangle& seed = tris[f];
            if ((seed.flags & kGroupWithAny) || seed.group[k] != kNone) continue;
            const uint32_t g = uint32_t(groups.size());
            Group group{welded[3 * f + k], (seed.flags & kOrientPreserving) != 0,
                        uint32_t(members.size()), 0};
            seed.group[k] = g;
            members.push_back(f);
            stack.clear();
            const auto push_neighbours = [&](uint32_t t, uint32_t corner) {
                // The reference visits the left neighbour first; order does not matter here.
                if (tris[t].neighbour[prev_corner(corner)] != kNone)
                    stack.push_back(tris[t].neighbour[prev_corner(corner)]);
                if (tris[t].neighbour[corner] != kNone) stack.push_back(tris[t].neighbour[corner]);
            };
            push_neighbours(f, k);
            while (!stack.empty()) {
                const uint32_t t = stack.back();
                stack.pop_back();
                Triangle& tri = tris[t];
                const uint32_t c = corner_of(welded, t, group.vertex);
                if (tri.group[c] != kNone) continue;
                if ((tri.flags & kGroupWithAny) && tri.group[0] == kNone && tri.group[1] == kNone &&
                    tri.group[2] == kNone) {
                    tri.flags &= uint8_t(~kOrientPreserving);
                    if (group.orient_preserving) tri.flags |= kOrientPreserving;
                }
                if (((tri.flags & kOrientPreserving) != 0) != group.orient_preserving) continue;
                tri.group[c] = g;
                members.push_back(t);
                push_neighbours(t, c);
            }
            group.count = uint32_t(members.size()) - group.first;
            groups.push_back(group);
        }
    }
    return groups;
}

// The angle-weighted average of the projected derivatives of `subgroup` (ascending triangle
// order) at welded vertex w with unit normal n (step 6).
Space eval_space(const TangentInput& mesh, const std::vector<uint32_t>& welded,
                 const std::vector<Triangle>& tris, const std::vector<uint32_t>& subgroup,
                 uint32_t w, const vec3& n) {
    Space s;
    s.os = s.ot = vec3(0.0f);
    s.mag_s = s.mag_t = 0.0f;
    float angle_sum = 0.0f;
    for (uint32_t t : subgroup) {
        const Triangle& tri = tris[t];
        if (tri.flags & kGroupWithAny) continue;
        const uint32_t k = corner_of(welded, t, w);
        const vec3 os = project_on_plane(tri.os, n);
        const vec3 ot = project_on_plane(tri.ot, n);
        const vec3 p = mesh.positions[mesh.indices[3 * t + k]];
        const vec3 e_prev =
            project_on_plane(mesh.positions[mesh.indices[3 * t + prev_corner(k)]] - p, n);
        const vec3 e_next =
            project_on_plane(mesh.positions[mesh.indices[3 * t + next_corner(k)]] - p, n);
        const float angle = std::acos(std::clamp(glm::dot(e_prev, e_next), -1.0f, 1.0f));
        s.os += angle * os;
        s.ot += angle * ot;
        s.mag_s += angle * tri.mag_s;
        s.mag_t += angle * tri.mag_t;
        angle_sum += angle;
    }
    s.os = normalize_if_not_zero(s.os);
    s.ot = normalize_if_not_zero(s.ot);
    if (angle_sum > 0.0f) {
        s.mag_s /= angle_sum;
        s.mag_t /= angle_sum;
    }
    return s;
}

// Groups with more members than this skip the pairwise angle test when the threshold is 180
// degrees: there only exactly opposite derivatives (cos == -1) would split a group, and the
// pairwise test would cost O(members^2) at a vertex shared by a huge fan.
constexpr uint32_t kMaxPairwiseMembers = 512;

// Splits each group into subgroups by the angular threshold and writes the tangent space of
// every grouped corner (step 5). A corner's subgroup is every member whose
// projected derivatives are both within the threshold of its own (always itself and every
// "group with any" member); equal subgroups are evaluated once.
void generate_spaces(const TangentInput& mesh, const std::vector<uint32_t>& welded,
                     const std::vector<Triangle>& tris, const std::vector<Group>& groups,
                     const std::vector<uint32_t>& members, float threshold_cos,
                     std::vector<Space>& spaces) {
    std::vector<vec3> os, ot;
    std::vector<uint32_t> subgroup;
    std::vector<std::vector<uint32_t>> unique;
    std::vector<Space> unique_space;
    for (const Group& group : groups) {
        const uint32_t* begin = &members[group.first];
        const uint32_t count = group.count;
        const vec3 n =
            mesh.normals[mesh.indices[3 * begin[0] + corner_of(welded, begin[0], group.vertex)]];
        os.resize(count);
        ot.resize(count);
        for (uint32_t i = 0; i < count; ++i) {
            os[i] = project_on_plane(tris[begin[i]].os, n);
            ot[i] = project_on_plane(tris[begin[i]].ot, n);
        }
        const bool pairwise = threshold_cos > -1.0f || count <= kMaxPairwiseMembers;
        unique.clear();
        unique_space.clear();
        for (uint32_t i = 0; i < count; ++i) {
            const uint32_t f = begin[i];
            subgroup.clear();
            for (uint32_t j = 0; j < count; ++j) {
                const uint32_t t = begin[j];
                const bool any = ((tris[f].flags | tris[t].flags) & kGroupWithAny) != 0;
                if (!pairwise || any || f == t ||
                    (glm::dot(os[i], os[j]) > threshold_cos &&
                     glm::dot(ot[i], ot[j]) > threshold_cos))
                    subgroup.push_back(t);
            }
            std::sort(subgroup.begin(), subgroup.end());
            size_t u = 0;
            while (u < unique.size() && unique[u] != subgroup) ++u;
            if (u == unique.size()) {
                unique.push_back(subgroup);
                unique_space.push_back(eval_space(mesh, welded, tris, subgroup, group.vertex, n));
            }
            Space& out = spaces[3 * f + corner_of(welded, f, group.vertex)];
            out = unique_space[u];
            out.orient_preserving = group.orient_preserving;
            out.assigned = true;
        }
    }
}

// A unit tangent orthogonal to n for corners the algorithm leaves undefined: the reference's
// default (1, 0, 0) made orthogonal to n, or any tangent of n when they are parallel.
vec3 fallback_tangent(const vec3& n, const vec3& preferred) {
    if (!(glm::dot(n, n) > 0.0f) || !std::isfinite(n.x + n.y + n.z)) return vec3(1, 0, 0);
    const vec3 unit_n = glm::normalize(n);
    const Frame frame = Frame::from_zx(unit_n, preferred);
    return std::isfinite(frame.x.x + frame.x.y + frame.x.z) ? frame.x : vec3(1, 0, 0);
}

bool is_unit(const vec3& v) {
    const float len2 = glm::dot(v, v);
    return std::isfinite(len2) && std::abs(len2 - 1.0f) < 1e-3f;
}

// A unit bitangent for a replaced tangent: sign * cross(n, t), or any unit vector orthogonal
// to t when n is unusable.
vec3 fallback_bitangent(const vec3& n, const vec3& t, float sign) {
    const vec3 b = sign * glm::cross(n, t);
    if (is_unit(b)) return b;
    return Frame::from_z(t).y;
}

// The glTF result of one corner: the reference's sign and bitangent negated (raw glTF uvs have
// v down; docs/normal-mapping.md), undefined or non-finite parts replaced by valid ones. The
// reference leaves (1, 0, 0) on corners no group reached and a zero tangent where the projected
// derivatives cancel; Relief's tangents are always unit and orthogonal to the normal.
CornerTangent to_gltf(const Space& s, const vec3& n) {
    CornerTangent c;
    c.sign = s.orient_preserving ? -1.0f : 1.0f;
    c.tangent = s.os;
    c.bitangent = -s.ot;
    c.mag_s = std::isfinite(s.mag_s) ? s.mag_s : 1.0f;
    c.mag_t = std::isfinite(s.mag_t) ? s.mag_t : 1.0f;
    if (!s.assigned || !is_unit(c.tangent)) {
        // The tangent that the bitangent implies (b = sign * cross(n, t)), else the default.
        const bool from_bitangent = s.assigned && is_unit(c.bitangent);
        c.tangent = fallback_tangent(
            n, from_bitangent ? c.sign * glm::cross(c.bitangent, n) : vec3(1, 0, 0));
    }
    if (!s.assigned || !is_unit(c.bitangent))
        c.bitangent = fallback_bitangent(n, c.tangent, c.sign);
    return c;
}

void check_input(const TangentInput& mesh) {
    const size_t n = mesh.positions.size();
    if (mesh.normals.size() != n || mesh.uvs.size() != n)
        throw std::invalid_argument("mikktspace_tangents: " + std::to_string(n) +
                                    " positions but " + std::to_string(mesh.normals.size()) +
                                    " normals and " + std::to_string(mesh.uvs.size()) + " uvs");
    if (mesh.indices.size() % 3 != 0)
        throw std::invalid_argument("mikktspace_tangents: " + std::to_string(mesh.indices.size()) +
                                    " indices is not a multiple of 3");
    for (size_t c = 0; c < mesh.indices.size(); ++c)
        if (mesh.indices[c] >= n)
            throw std::invalid_argument("mikktspace_tangents: index " + std::to_string(c) + " is " +
                                        std::to_string(mesh.indices[c]) + ", but there are " +
                                        std::to_string(n) + " vertices");
}

}  // namespace

std::vector<CornerTangent> mikktspace_tangents(const TangentInput& mesh,
                                               float angular_threshold_degrees) {
    check_input(mesh);
    const size_t triangle_count = mesh.indices.size() / 3;
    const std::vector<uint32_t> welded = weld_corners(mesh);

    // Degenerate triangles (two equal positions) are set aside; the good ones keep their order.
    std::vector<Triangle> tris(triangle_count);
    std::vector<uint32_t> good, degenerate;
    good.reserve(triangle_count);
    for (uint32_t t = 0; t < triangle_count; ++t) {
        const vec3& p0 = mesh.positions[mesh.indices[3 * t]];
        const vec3& p1 = mesh.positions[mesh.indices[3 * t + 1]];
        const vec3& p2 = mesh.positions[mesh.indices[3 * t + 2]];
        if (p0 == p1 || p0 == p2 || p1 == p2) {
            degenerate.push_back(t);
        } else {
            init_triangle(mesh, t, tris[t]);
            good.push_back(t);
        }
    }

    find_neighbours(welded, good, tris);
    std::vector<uint32_t> members;
    const std::vector<Group> groups = build_groups(welded, good, tris, members);
    const float threshold_cos = float(std::cos(double(angular_threshold_degrees * kPi / 180.0f)));
    std::vector<Space> spaces(mesh.indices.size());
    generate_spaces(mesh, welded, tris, groups, members, threshold_cos, spaces);

    // A degenerate triangle's corner copies the space of the first good corner of its welded
    // vertex, if there is one.
    if (!degenerate.empty()) {
        std::vector<uint32_t> first_good(mesh.indices.size(), kNone);
        for (uint32_t t : good)
            for (uint32_t k = 0; k < 3; ++k)
                if (first_good[welded[3 * t + k]] == kNone)
                    first_good[welded[3 * t + k]] = 3 * t + k;
        for (uint32_t t : degenerate)
            for (uint32_t k = 0; k < 3; ++k)
                if (const uint32_t src = first_good[welded[3 * t + k]]; src != kNone)
                    spaces[3 * t + k] = spaces[src];
    }

    std::vector<CornerTangent> out(mesh.indices.size());
    for (size_t c = 0; c < out.size(); ++c)
        out[c] = to_gltf(spaces[c], mesh.normals[mesh.indices[c]]);
    return out;
}

TangentWelding weld_tangents(std::span<const uint32_t> indices,
                             std::span<const CornerTangent> corners, size_t vertex_count) {
    if (corners.size() != indices.size())
        throw std::invalid_argument("weld_tangents: " + std::to_string(indices.size()) +
                                    " indices but " + std::to_string(corners.size()) +
                                    " corner tangents");
    TangentWelding w;
    w.vertex_of_new.resize(vertex_count);
    w.tangents.assign(vertex_count, vec4(1, 0, 0, 1));
    for (uint32_t v = 0; v < vertex_count; ++v) w.vertex_of_new[v] = v;
    std::vector<bool> used(vertex_count, false);
    // Copies of vertex v are chained: next_copy[k] is the next new vertex of the same original.
    std::vector<uint32_t> next_copy(vertex_count, kNone);
    const auto bit_equal = [](const vec4& a, const vec4& b) {
        return std::memcmp(&a, &b, sizeof a) == 0;
    };
    w.indices.resize(indices.size());
    for (size_t c = 0; c < indices.size(); ++c) {
        const uint32_t v = indices[c];
        if (v >= vertex_count)
            throw std::invalid_argument("weld_tangents: index " + std::to_string(c) + " is " +
                                        std::to_string(v) + ", but there are " +
                                        std::to_string(vertex_count) + " vertices");
        const vec4 t(corners[c].tangent, corners[c].sign);
        if (!used[v]) {
            used[v] = true;
            w.tangents[v] = t;
            w.indices[c] = v;
            continue;
        }
        uint32_t k = v;
        while (!bit_equal(w.tangents[k], t) && next_copy[k] != kNone) k = next_copy[k];
        if (!bit_equal(w.tangents[k], t)) {
            const uint32_t copy = uint32_t(w.vertex_of_new.size());
            w.vertex_of_new.push_back(v);
            w.tangents.push_back(t);
            next_copy.push_back(kNone);
            next_copy[k] = copy;
            k = copy;
        }
        w.indices[c] = k;
    }
    return w;
}

}  // namespace relief
