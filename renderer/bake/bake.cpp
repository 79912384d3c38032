// renderer/bake/bake.cpp
#include "renderer/bake/bake.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>

#include "renderer/accel/accel.h"
#include "renderer/scene/displace.h"
#include "renderer/util/error.h"

namespace relief {

namespace {

/// One LOW triangle as the rasteriser sees it: uv corners in texel units and what the samples
/// interpolate.
struct LowTriangle {
    const Mesh* mesh = nullptr;
    const Mesh* cage = nullptr;  ///< the cage's mesh of the same topology, or null
    uint32_t v[3] = {0, 0, 0};
    vec2 uv[3];          ///< texel coordinates (x right, y down)
    vec3 ray_normal[3];  ///< unit world ray normals at the corners
    float y_min = 0, y_max = 0;
};

/// The sample's place in a triangle: barycentrics when it lies inside (ties on an edge go to
/// the triangle for which that edge is a top or left edge, so that shared edges are claimed
/// once).
bool barycentric_of(const LowTriangle& t, vec2 p, vec3& b) {
    const auto edge = [](vec2 a, vec2 c, vec2 q) {
        return (c.x - a.x) * (q.y - a.y) - (c.y - a.y) * (q.x - a.x);
    };
    const float area = edge(t.uv[0], t.uv[1], t.uv[2]);
    if (area == 0.0f) return false;
    const float sign = area > 0.0f ? 1.0f : -1.0f;
    float w[3];
    for (int k = 0; k < 3; ++k) {
        const vec2 a = t.uv[(k + 1) % 3], c = t.uv[(k + 2) % 3];
        w[k] = sign * edge(a, c, p);
        if (w[k] < 0.0f) return false;
        if (w[k] == 0.0f) {
            // Top-left rule in the triangle's own winding.
            const vec2 d = sign * (c - a);
            const bool top_left = (d.y == 0.0f && d.x < 0.0f) || d.y > 0.0f;
            if (!top_left) return false;
        }
    }
    const float total = w[0] + w[1] + w[2];
    b = vec3(w[0], w[1], w[2]) / total;
    return true;
}

/// The per-vertex ray normals of a LOW mesh (which bake_maps requires to have normals) in
/// world space: its unit smooth normals, or (averaged) the normalised sum of them over each
/// welded position.
std::vector<vec3> ray_normals(const Mesh& mesh, bool averaged) {
    std::vector<vec3> n(mesh.positions.size());
    for (size_t i = 0; i < n.size(); ++i) n[i] = mesh.world_normal(i);
    if (!averaged) return n;
    const std::vector<uint32_t> weld = weld_positions(mesh);
    std::vector<vec3> sum(n.size(), vec3(0.0f));
    for (size_t i = 0; i < n.size(); ++i) sum[weld[i]] += n[i];
    for (size_t i = 0; i < n.size(); ++i) {
        const float len = glm::length(sum[weld[i]]);
        n[i] = len > 0.0f ? sum[weld[i]] / len : vec3(0.0f);
    }
    return n;
}

/// HIGH's unit world normal at a hit: its interpolated smooth normal, else the face's.
vec3 high_normal(const Scene& high, const Hit& hit) {
    const Mesh& m = high.meshes[hit.mesh];
    if (!m.normals.empty()) {
        const glm::uvec3 c = m.triangle(hit.prim);
        const float b1 = hit.barycentric.x, b2 = hit.barycentric.y;
        const vec3 n =
            (1.0f - b1 - b2) * m.normals[c[0]] + b1 * m.normals[c[1]] + b2 * m.normals[c[2]];
        const vec3 w = m.normal_to_world * n;
        const float len = glm::length(w);
        if (len > 0.0f) return w / len;
    }
    return glm::normalize(hit.n_geometric);
}

/// Fills texels without coverage from their covered 8-neighbours, `padding` rings deep.
void dilate(int size, int padding, std::vector<float>& coverage, std::vector<float>* images[],
            const int channels[], int image_count) {
    std::vector<uint8_t> filled(coverage.size());
    for (size_t i = 0; i < coverage.size(); ++i) filled[i] = coverage[i] > 0.0f;
    for (int ring = 0; ring < padding; ++ring) {
        std::vector<uint8_t> next = filled;
        std::atomic<bool> any{false};  // set by every row that fills a texel
        tbb::parallel_for(0, size, [&](int y) {
            for (int x = 0; x < size; ++x) {
                const size_t i = size_t(y) * size_t(size) + size_t(x);
                if (filled[i]) continue;
                int count = 0;
                float sum[8] = {0, 0, 0, 0, 0, 0, 0, 0};
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        const int nx = x + dx, ny = y + dy;
                        if (nx < 0 || ny < 0 || nx >= size || ny >= size) continue;
                        const size_t j = size_t(ny) * size_t(size) + size_t(nx);
                        if (!filled[j]) continue;
                        ++count;
                        int slot = 0;
                        for (int k = 0; k < image_count; ++k)
                            for (int c = 0; c < channels[k]; ++c)
                                sum[slot++] += (*images[k])[j * size_t(channels[k]) + size_t(c)];
                    }
                if (count == 0) continue;
                int slot = 0;
                for (int k = 0; k < image_count; ++k)
                    for (int c = 0; c < channels[k]; ++c)
                        (*images[k])[i * size_t(channels[k]) + size_t(c)] =
                            sum[slot++] / float(count);
                next[i] = 1;
                any.store(true, std::memory_order_relaxed);
            }
        });
        filled.swap(next);
        if (!any) break;
    }
}

}  // namespace

BakeResult bake_maps(const Scene& high, const Scene& low, const BakeOptions& o,
                     const std::string& low_name, const std::function<void(double)>& progress) {
    const int size = o.size, s = o.samples;
    BakeResult r;
    r.size = size;

    // LOW's triangles in texel space, and its extent for the default search distance.
    std::vector<LowTriangle> tris;
    std::vector<std::vector<vec3>> normals(low.meshes.size());
    vec3 lo(kInfinity), hi(-kInfinity);
    double uv_area = 0.0, world_area = 0.0;
    if (o.cage && o.cage->meshes.size() != low.meshes.size())
        throw InputError(low_name + ": the cage has " + std::to_string(o.cage->meshes.size()) +
                         " meshes, LOW " + std::to_string(low.meshes.size()) +
                         "; a cage must have LOW's topology");
    for (size_t mi = 0; mi < low.meshes.size(); ++mi) {
        const Mesh& m = low.meshes[mi];
        const Mesh* cage = o.cage ? &o.cage->meshes[mi] : nullptr;
        if (cage && (cage->positions.size() != m.positions.size() ||
                     cage->triangle_count() != m.triangle_count()))
            throw InputError(low_name + ": the cage's mesh \"" + cage->name + "\" has " +
                             std::to_string(cage->positions.size()) + " vertices and " +
                             std::to_string(cage->triangle_count()) + " triangles, LOW's \"" +
                             m.name + "\" " + std::to_string(m.positions.size()) + " and " +
                             std::to_string(m.triangle_count()) +
                             "; a cage must have LOW's topology");
        if (cage)
            for (size_t t = 0; t < m.triangle_count(); ++t)
                if (cage->triangle(t) != m.triangle(t))
                    throw InputError(low_name + ": the cage's triangle " + std::to_string(t) +
                                     " joins other vertices than LOW's; a cage must have LOW's "
                                     "topology");
        if (int(m.uvs.size()) <= o.uv_set)
            throw InputError(low_name + ": mesh \"" + m.name + "\" has no uv set " +
                             std::to_string(o.uv_set) + " (TEXCOORD_" + std::to_string(o.uv_set) +
                             "); a bake needs the uv layout the maps follow");
        if (m.tangents.empty() || m.normals.empty())
            throw InputError(low_name + ": mesh \"" + m.name +
                             "\" has no normals or tangents to bake a tangent-space map in");
        normals[mi] = ray_normals(m, o.averaged_normals);
        for (const vec3& p : m.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
        const auto& uvs = m.uvs[size_t(o.uv_set)];
        for (size_t t = 0; t < m.triangle_count(); ++t) {
            const glm::uvec3 c = m.triangle(t);
            LowTriangle lt;
            lt.mesh = &m;
            lt.cage = cage;
            for (int k = 0; k < 3; ++k) {
                lt.v[k] = c[k];
                lt.uv[k] = uvs[c[k]] * float(size);
                lt.ray_normal[k] = normals[mi][c[k]];
            }
            world_area +=
                0.5 * double(glm::length(glm::cross(m.positions[c[1]] - m.positions[c[0]],
                                                    m.positions[c[2]] - m.positions[c[0]])));
            const vec2 e1 = lt.uv[1] - lt.uv[0], e2 = lt.uv[2] - lt.uv[0];
            const float a = 0.5f * std::abs(e1.x * e2.y - e1.y * e2.x);
            if (!(a > 0.0f) || !std::isfinite(a)) continue;  // no texels to bake
            uv_area += double(a);
            lt.y_min = std::min({lt.uv[0].y, lt.uv[1].y, lt.uv[2].y});
            lt.y_max = std::max({lt.uv[0].y, lt.uv[1].y, lt.uv[2].y});
            tris.push_back(lt);
        }
    }
    if (!(world_area > 0.0))
        throw InputError(low_name + ": the low-poly mesh has no area; nothing to bake onto");
    if (tris.empty())
        throw InputError(low_name + ": every triangle has zero area in uv set " +
                         std::to_string(o.uv_set) + "; nothing to bake");
    // The default reach: 2 % of LOW's size, or more where HIGH's bounds stick out of LOW's (a
    // relief that rises above a flat LOW); 5 % to spare.
    vec3 high_lo, high_hi;
    high.bounds(high_lo, high_hi);
    const vec3 outside = glm::max(glm::max(lo - high_lo, high_hi - hi), vec3(0.0f));
    const float reach =
        std::max(0.02f * glm::length(hi - lo), 1.05f * std::max({outside.x, outside.y, outside.z}));
    r.front = o.front >= 0.0f ? o.front : reach;
    r.back = o.back >= 0.0f ? o.back : r.front;

    // Bin the triangles by texel row, so that rows can be baked in parallel without races.
    std::vector<std::vector<uint32_t>> rows(static_cast<size_t>(size));
    for (uint32_t t = 0; t < tris.size(); ++t) {
        const int y0 = std::clamp(int(std::floor(tris[t].y_min)), 0, size - 1);
        const int y1 = std::clamp(int(std::floor(tris[t].y_max)), 0, size - 1);
        if (tris[t].y_max < 0.0f || tris[t].y_min >= float(size)) continue;
        for (int y = y0; y <= y1; ++y) rows[size_t(y)].push_back(t);
    }

    Accel accel(high);
    r.build_seconds = accel.build_seconds();
    const auto start = std::chrono::steady_clock::now();
    allocate_maps(r, size);
    std::atomic<size_t> rays{0}, misses{0}, overlaps{0}, samples_on_low{0}, rows_done{0};
    std::mutex range_mutex;
    float d_min = kInfinity, d_max = -kInfinity;
    const int per_texel = s * s;
    const float flip_y = o.dx ? -1.0f : 1.0f;

    const int row_begin = std::clamp(o.row_begin, 0, size);
    const int row_end = o.row_end < 0 ? size : std::clamp(o.row_end, row_begin, size);
    tbb::parallel_for(
        tbb::blocked_range<int>(row_begin, row_end, 1), [&](const tbb::blocked_range<int>& br) {
            std::vector<int32_t> owner(size_t(size) * size_t(per_texel));
            std::vector<vec3> bary(owner.size());
            float local_min = kInfinity, local_max = -kInfinity;
            size_t local_rays = 0, local_misses = 0, local_overlaps = 0, local_on = 0;
            Ray packet[Accel::kPacketSize];
            uint32_t keys[Accel::kPacketSize] = {};
            Hit hits[Accel::kPacketSize];
            bool found[Accel::kPacketSize];
            for (int y = br.begin(); y != br.end(); ++y) {
                std::fill(owner.begin(), owner.end(), -1);
                // Which triangle claims each sample of the row (the first one; later ones overlap).
                for (uint32_t t : rows[size_t(y)]) {
                    const LowTriangle& lt = tris[t];
                    const float x_min = std::min({lt.uv[0].x, lt.uv[1].x, lt.uv[2].x});
                    const float x_max = std::max({lt.uv[0].x, lt.uv[1].x, lt.uv[2].x});
                    const int x0 = std::clamp(int(std::floor(x_min)), 0, size - 1);
                    const int x1 = std::clamp(int(std::floor(x_max)), 0, size - 1);
                    for (int x = x0; x <= x1; ++x)
                        for (int j = 0; j < s; ++j)
                            for (int i = 0; i < s; ++i) {
                                const vec2 p(float(x) + (float(i) + 0.5f) / float(s),
                                             float(y) + (float(j) + 0.5f) / float(s));
                                vec3 b;
                                if (!barycentric_of(lt, p, b)) continue;
                                const size_t k = size_t(x) * size_t(per_texel) + size_t(j * s + i);
                                if (owner[k] >= 0) {
                                    ++local_overlaps;
                                    continue;
                                }
                                owner[k] = int32_t(t);
                                bary[k] = b;
                            }
                }
                for (int x = 0; x < size; ++x) {
                    const size_t texel = size_t(y) * size_t(size) + size_t(x);
                    int count = 0;
                    vec3 frame_n[Accel::kPacketSize], frame_t[Accel::kPacketSize];
                    vec3 origin[Accel::kPacketSize], direction[Accel::kPacketSize];
                    vec3 point[Accel::kPacketSize], ray_n[Accel::kPacketSize];
                    float frame_w[Accel::kPacketSize];
                    const Mesh* meshes[Accel::kPacketSize];
                    for (int k = 0; k < per_texel; ++k) {
                        const size_t key = size_t(x) * size_t(per_texel) + size_t(k);
                        if (owner[key] < 0) continue;
                        const LowTriangle& lt = tris[size_t(owner[key])];
                        const Mesh& m = *lt.mesh;
                        const vec3 b = bary[key];
                        const vec3 p = b.x * m.positions[lt.v[0]] + b.y * m.positions[lt.v[1]] +
                                       b.z * m.positions[lt.v[2]];
                        vec3 n = b.x * lt.ray_normal[0] + b.y * lt.ray_normal[1] +
                                 b.z * lt.ray_normal[2];
                        const float len = glm::length(n);
                        if (!(len > 0.0f)) continue;
                        n /= len;
                        // The cage: from front above P inwards (or from the cage mesh's point
                        // through P), as far as back below P.
                        Ray& ray = packet[count];
                        ray.origin = p + r.front * n;
                        ray.dir = -n;
                        ray.tmin = 0.0f;
                        ray.tmax = r.front + r.back;
                        if (lt.cage) {
                            const Mesh& c = *lt.cage;
                            const vec3 q = b.x * c.positions[lt.v[0]] + b.y * c.positions[lt.v[1]] +
                                           b.z * c.positions[lt.v[2]];
                            const float to_low = glm::length(p - q);
                            if (to_low > 0.0f) {
                                ray.origin = q;
                                ray.dir = (p - q) / to_low;
                                ray.tmax = to_low + r.back;
                            }
                        }
                        origin[count] = ray.origin;
                        direction[count] = ray.dir;
                        point[count] = p;
                        ray_n[count] = n;
                        frame_n[count] = b.x * m.normals[lt.v[0]] + b.y * m.normals[lt.v[1]] +
                                         b.z * m.normals[lt.v[2]];
                        const vec4 t4 = b.x * m.tangents[lt.v[0]] + b.y * m.tangents[lt.v[1]] +
                                        b.z * m.tangents[lt.v[2]];
                        frame_t[count] = vec3(t4);
                        frame_w[count] = m.tangents[lt.v[0]].w;
                        meshes[count] = &m;
                        ++count;
                    }
                    if (count == 0) continue;
                    local_on += size_t(count);
                    accel.intersect_coherent(packet, keys, count, hits, found);
                    local_rays += size_t(count);
                    vec3 sum_t(0.0f), sum_o(0.0f);
                    double sum_d = 0.0;
                    int hit_count = 0;
                    for (int k = 0; k < count; ++k) {
                        if (!found[k]) {
                            ++local_misses;
                            continue;
                        }
                        const vec3 n_high = high_normal(high, hits[k]);
                        // Into LOW's object space: the inverse of normal_to_world (the inverse
                        // transpose of object_to_world) is object_to_world's transpose.
                        const Mesh& m = *meshes[k];
                        vec3 v = glm::transpose(m.object_to_world) * n_high;
                        v = glm::normalize(v);
                        // Solve [t b n] c = v in the unnormalised frame normal_map decodes with.
                        const vec3 nn = frame_n[k], tt = frame_t[k];
                        const vec3 bb = frame_w[k] * glm::cross(nn, tt);
                        const mat3 frame(tt, bb, nn);
                        vec3 c = glm::inverse(frame) * v;
                        const float c_len = glm::length(c);
                        if (!(c_len > 0.0f) || !std::isfinite(c_len))
                            c = vec3(0, 0, 1);
                        else
                            c /= c_len;
                        c.y *= flip_y;
                        sum_t += c;
                        sum_o += v;
                        // The hit's offset from P along n, outwards positive.
                        const vec3 h = origin[k] + hits[k].t * direction[k];
                        const float d = glm::dot(h - point[k], ray_n[k]);
                        sum_d += double(d);
                        local_min = std::min(local_min, d);
                        local_max = std::max(local_max, d);
                        ++hit_count;
                    }
                    r.coverage[texel] = float(count) / float(per_texel);
                    r.hit[texel] = float(hit_count) / float(count);
                    if (hit_count == 0) continue;
                    const vec3 nt = glm::normalize(sum_t), no = glm::normalize(sum_o);
                    for (int c = 0; c < 3; ++c) {
                        r.normal_tangent[texel * 3 + size_t(c)] = nt[c];
                        r.normal_object[texel * 3 + size_t(c)] = no[c];
                    }
                    r.distance[texel] = float(sum_d / double(hit_count));
                }
                if (progress)
                    progress(double(++rows_done) / double(std::max(1, row_end - row_begin)));
            }
            rays += local_rays;
            misses += local_misses;
            overlaps += local_overlaps;
            samples_on_low += local_on;
            std::lock_guard<std::mutex> lock(range_mutex);
            d_min = std::min(d_min, local_min);
            d_max = std::max(d_max, local_max);
        });
    r.rays = rays;
    r.misses = misses;
    r.samples_on_low = samples_on_low;
    r.overlaps = overlaps;
    r.distance_min = d_min <= d_max ? d_min : 0.0f;
    r.distance_max = d_min <= d_max ? d_max : 0.0f;
    if (o.finish) finish_bake(r, o);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return r;
}

void allocate_maps(BakeResult& r, int size) {
    r.size = size;
    const size_t texels = size_t(size) * size_t(size);
    r.normal_tangent.assign(texels * 3, 0.0f);
    r.normal_object.assign(texels * 3, 0.0f);
    r.distance.assign(texels, 0.0f);
    r.coverage.assign(texels, 0.0f);
    r.hit.assign(texels, 0.0f);
}

void finish_bake(BakeResult& r, const BakeOptions& o) {
    const size_t texels = size_t(r.size) * size_t(r.size);
    r.overlap_fraction = r.samples_on_low + r.overlaps > 0
                             ? double(r.overlaps) / double(r.samples_on_low + r.overlaps)
                             : 0.0;
    r.texels_covered = 0;
    for (float c : r.coverage) r.texels_covered += c > 0.0f;
    // Texels whose every sample missed take their neighbours' values like uncovered ones, but
    // stay marked in `hit`; the flat normal stands where nothing is near.
    std::vector<float> known(texels);
    for (size_t i = 0; i < texels; ++i) known[i] = r.coverage[i] > 0.0f && r.hit[i] > 0.0f;
    std::vector<float>* images[3] = {&r.normal_tangent, &r.normal_object, &r.distance};
    const int channels[3] = {3, 3, 1};
    dilate(r.size, o.padding, known, images, channels, 3);
    for (size_t i = 0; i < texels; ++i) {
        float* t = &r.normal_tangent[i * 3];
        const float len = std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
        if (len > 0.0f) {
            for (int c = 0; c < 3; ++c) t[c] /= len;
        } else {
            t[0] = t[1] = 0.0f, t[2] = 1.0f;
        }
        float* ob = &r.normal_object[i * 3];
        const float ol = std::sqrt(ob[0] * ob[0] + ob[1] * ob[1] + ob[2] * ob[2]);
        if (ol > 0.0f)
            for (int c = 0; c < 3; ++c) ob[c] /= ol;
    }
}

void height_scale(const BakeResult& result, float& scale, float& midlevel) {
    scale = std::max(result.distance_max - result.distance_min, 1e-6f);
    midlevel = std::clamp(-result.distance_min / scale, 0.0f, 1.0f);
}

}  // namespace relief
