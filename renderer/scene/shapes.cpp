// renderer/scene/shapes.cpp: built-in shapes with analytic normals, UVs and tangents.
//
// Every parametric patch here is laid out so that, seen from outside, "right" = dP/du and
// "up" = -dP/dv satisfy cross(right, up) = outward normal. The bitangent w * cross(n, t) with
// w = +1 is then cross(n, right) = up = -dP/dv, the glTF convention, and the quad split below
// is counter-clockwise seen from outside.
#include "renderer/scene/shapes.h"

#include <string>

#include "renderer/util/error.h"

namespace relief {

namespace {

void check_args(const char* shape, float extent, const char* extent_name, int resolution,
                int min_resolution) {
    if (!(std::isfinite(extent) && extent > 0.0f))
        throw InputError(std::string(shape) + ": " + extent_name + " must be > 0, got " +
                         std::to_string(extent));
    if (resolution < min_resolution || resolution > kMaxShapeResolution)
        throw InputError(
            std::string(shape) + ": resolution must be in [" + std::to_string(min_resolution) +
            ", " + std::to_string(kMaxShapeResolution) + "], got " + std::to_string(resolution));
}

uint32_t add_vertex(Mesh& mesh, const vec3& p, const vec3& n, const vec3& t, const vec2& uv) {
    const uint32_t index = uint32_t(mesh.positions.size());
    mesh.positions.push_back(p);
    mesh.normals.push_back(n);
    mesh.tangents.push_back(vec4(t, 1.0f));
    mesh.uvs[0].push_back(uv);
    return index;
}

void add_triangle(Mesh& mesh, uint32_t a, uint32_t b, uint32_t c) {
    mesh.indices.insert(mesh.indices.end(), {a, b, c});
}

/// Splits the quad of a (columns + 1) x (rows + 1) vertex grid starting at `first` into two
/// counter-clockwise triangles; column i runs along +u (right), row j along +v (down).
void add_grid_quads(Mesh& mesh, uint32_t first, int columns, int rows) {
    const uint32_t stride = uint32_t(columns) + 1;
    for (int j = 0; j < rows; ++j) {
        for (int i = 0; i < columns; ++i) {
            const uint32_t a = first + uint32_t(j) * stride + uint32_t(i);
            const uint32_t b = a + 1, c = a + stride, d = c + 1;
            add_triangle(mesh, a, c, b);
            add_triangle(mesh, b, c, d);
        }
    }
}

/// Appends a flat square patch of edge `size` centred at `centre`, spanned by unit `right`
/// (u) and `up` (-v), facing cross(right, up).
void add_flat_patch(Mesh& mesh, const vec3& centre, const vec3& right, const vec3& up, float size,
                    int resolution) {
    const vec3 n = glm::normalize(glm::cross(right, up));
    const uint32_t first = uint32_t(mesh.positions.size());
    for (int j = 0; j <= resolution; ++j) {
        for (int i = 0; i <= resolution; ++i) {
            const vec2 uv(float(i) / float(resolution), float(j) / float(resolution));
            const vec3 p = centre + right * ((uv.x - 0.5f) * size) + up * ((0.5f - uv.y) * size);
            add_vertex(mesh, p, n, right, uv);
        }
    }
    add_grid_quads(mesh, first, resolution, resolution);
}

Mesh empty_mesh(const std::string& name) {
    Mesh mesh;
    mesh.name = name;
    mesh.uvs.resize(1);
    return mesh;
}

/// Point on the unit circle in XZ at longitude phi, with phi = 0 at -Z (the seam) and
/// increasing eastwards seen from outside: (-sin phi, 0, -cos phi).
vec3 around(float phi) { return vec3(-std::sin(phi), 0.0f, -std::cos(phi)); }

/// d around(phi) / d phi, the unit direction of increasing u.
vec3 around_tangent(float phi) { return vec3(-std::cos(phi), 0.0f, std::sin(phi)); }

/// Appends a disc cap of the cylinder at height y facing +Y (top) or -Y (bottom).
void add_cap(Mesh& mesh, float radius, float y, bool top, int segments, int rings) {
    const vec3 n(0.0f, top ? 1.0f : -1.0f, 0.0f);
    const vec3 t(1.0f, 0.0f, 0.0f);
    // Top: v along +Z (like the plane); bottom: v along -Z, so both read unmirrored.
    const float v_sign = top ? 1.0f : -1.0f;
    auto uv_of = [&](const vec3& p) {
        return vec2(0.5f + p.x / (2.0f * radius), 0.5f + v_sign * p.z / (2.0f * radius));
    };
    const vec3 centre(0.0f, y, 0.0f);
    const uint32_t c = add_vertex(mesh, centre, n, t, uv_of(centre));
    const uint32_t first_ring = uint32_t(mesh.positions.size());
    for (int k = 1; k <= rings; ++k) {
        const float r = radius * float(k) / float(rings);
        for (int i = 0; i < segments; ++i) {
            const vec3 p = centre + around(2.0f * kPi * float(i) / float(segments)) * r;
            add_vertex(mesh, p, n, t, uv_of(p));
        }
    }
    auto ring_vertex = [&](int k, int i) {
        return first_ring + uint32_t(k - 1) * uint32_t(segments) + uint32_t(i % segments);
    };
    // Seen from +Y, increasing longitude turns counter-clockwise; the bottom cap reverses.
    auto tri = [&](uint32_t a, uint32_t b, uint32_t d) {
        if (top)
            add_triangle(mesh, a, b, d);
        else
            add_triangle(mesh, a, d, b);
    };
    for (int i = 0; i < segments; ++i) tri(c, ring_vertex(1, i), ring_vertex(1, i + 1));
    for (int k = 1; k < rings; ++k) {
        for (int i = 0; i < segments; ++i) {
            const uint32_t q0 = ring_vertex(k, i), q1 = ring_vertex(k, i + 1);
            const uint32_t p0 = ring_vertex(k + 1, i), p1 = ring_vertex(k + 1, i + 1);
            tri(q0, p0, p1);
            tri(q0, p1, q1);
        }
    }
}

}  // namespace

Mesh make_plane(float size, int resolution) {
    check_args("plane", size, "size", resolution, 1);
    Mesh mesh = empty_mesh("plane");
    add_flat_patch(mesh, vec3(0.0f), vec3(1, 0, 0), vec3(0, 0, -1), size, resolution);
    return mesh;
}

Mesh make_cube(float size, int resolution) {
    check_args("cube", size, "size", resolution, 1);
    Mesh mesh = empty_mesh("cube");
    struct Face {
        vec3 right, up;
    };
    // cross(right, up) is the outward normal: +X, -X, +Y, -Y, +Z, -Z.
    const Face faces[6] = {{{0, 0, -1}, {0, 1, 0}}, {{0, 0, 1}, {0, 1, 0}},
                           {{1, 0, 0}, {0, 0, -1}}, {{1, 0, 0}, {0, 0, 1}},
                           {{1, 0, 0}, {0, 1, 0}},  {{-1, 0, 0}, {0, 1, 0}}};
    for (const Face& f : faces) {
        const vec3 n = glm::cross(f.right, f.up);
        add_flat_patch(mesh, n * (0.5f * size), f.right, f.up, size, resolution);
    }
    return mesh;
}

Mesh make_uv_sphere(float radius, int resolution) {
    check_args("sphere", radius, "radius", resolution, 3);
    Mesh mesh = empty_mesh("sphere");
    const int segments = resolution;
    const int rings = std::max(2, resolution / 2);
    auto point = [&](float u, float v, vec3& n) {
        const float theta = kPi * v;
        n = around(2.0f * kPi * u) * std::sin(theta) + vec3(0.0f, std::cos(theta), 0.0f);
        return n * radius;
    };
    // Each pole gets one vertex per segment, at the segment's mid longitude, so that the pole
    // triangles have a well-defined tangent and no degenerate triangle is emitted.
    const uint32_t north = uint32_t(mesh.positions.size());
    for (int i = 0; i < segments; ++i) {
        const float u = (float(i) + 0.5f) / float(segments);
        add_vertex(mesh, vec3(0.0f, radius, 0.0f), vec3(0, 1, 0), around_tangent(2.0f * kPi * u),
                   vec2(u, 0.0f));
    }
    const uint32_t body = uint32_t(mesh.positions.size());
    for (int j = 1; j < rings; ++j) {
        for (int i = 0; i <= segments; ++i) {
            const vec2 uv(float(i) / float(segments), float(j) / float(rings));
            vec3 n;
            const vec3 p = point(uv.x, uv.y, n);
            add_vertex(mesh, p, n, around_tangent(2.0f * kPi * uv.x), uv);
        }
    }
    const uint32_t south = uint32_t(mesh.positions.size());
    for (int i = 0; i < segments; ++i) {
        const float u = (float(i) + 0.5f) / float(segments);
        add_vertex(mesh, vec3(0.0f, -radius, 0.0f), vec3(0, -1, 0), around_tangent(2.0f * kPi * u),
                   vec2(u, 1.0f));
    }
    const uint32_t stride = uint32_t(segments) + 1;
    const uint32_t last_row = body + uint32_t(rings - 2) * stride;
    for (int i = 0; i < segments; ++i) {
        const uint32_t c = body + uint32_t(i);
        add_triangle(mesh, north + uint32_t(i), c, c + 1);
        const uint32_t a = last_row + uint32_t(i);
        add_triangle(mesh, a, south + uint32_t(i), a + 1);
    }
    add_grid_quads(mesh, body, segments, rings - 2);
    return mesh;
}

Mesh make_cylinder(float radius, float height, int resolution) {
    check_args("cylinder", radius, "radius", resolution, 3);
    check_args("cylinder", height, "height", resolution, 3);
    Mesh mesh = empty_mesh("cylinder");
    const int segments = resolution;
    const float segment_length = 2.0f * kPi * radius / float(segments);
    const int rows = std::clamp(int(std::lround(height / segment_length)), 1, kMaxShapeResolution);
    const int rings = std::max(1, int(std::lround(float(segments) / (2.0f * kPi))));
    const uint32_t first = uint32_t(mesh.positions.size());
    for (int j = 0; j <= rows; ++j) {
        for (int i = 0; i <= segments; ++i) {
            const vec2 uv(float(i) / float(segments), float(j) / float(rows));
            const float phi = 2.0f * kPi * uv.x;
            const vec3 n = around(phi);
            const vec3 p = n * radius + vec3(0.0f, height * (0.5f - uv.y), 0.0f);
            add_vertex(mesh, p, n, around_tangent(phi), uv);
        }
    }
    add_grid_quads(mesh, first, segments, rows);
    add_cap(mesh, radius, 0.5f * height, true, segments, rings);
    add_cap(mesh, radius, -0.5f * height, false, segments, rings);
    return mesh;
}

void transform_mesh(Mesh& mesh, const mat4& transform) {
    const mat3 linear(transform);
    const float det = glm::determinant(linear);
    bool finite = std::isfinite(det);
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) finite = finite && std::isfinite(transform[c][r]);
    if (!finite || det == 0.0f)
        throw InputError("transform_mesh: the transform is singular or not finite");
    for (vec3& p : mesh.positions) p = vec3(transform * vec4(p, 1.0f));
    // Normals and tangents stay in object space; the frame matrices compose.
    mesh.object_to_world = linear * mesh.object_to_world;
    mesh.normal_to_world = glm::transpose(glm::inverse(mesh.object_to_world));
    mesh.handedness = glm::determinant(mesh.object_to_world) < 0.0f ? -1.0f : 1.0f;
    if (det < 0.0f)
        for (size_t i = 0; i + 2 < mesh.indices.size(); i += 3)
            std::swap(mesh.indices[i + 1], mesh.indices[i + 2]);
}

}  // namespace relief
