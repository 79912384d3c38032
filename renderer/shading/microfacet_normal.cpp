// renderer/shading/microfacet_normal.cpp
#include "renderer/shading/microfacet_normal.h"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <array>
#include <vector>

#include "renderer/math/sampling.h"

namespace relief {

namespace {

/// The microsurface of one tilt: the facet normal wp (tilted towards +x here, or any
/// direction), the wall's normal wt and the two facets' visibility.
struct Facets {
    vec3 wp, wt;
    float sin_p;

    float lambda_p(const vec3& w) const {
        const float ap = std::max(0.0f, glm::dot(w, wp));
        const float at = std::max(0.0f, glm::dot(w, wt)) * sin_p;
        const float sum = ap + at;  // both over wp.z, which cancels
        return sum > 0.0f ? ap / sum : 0.0f;
    }
    /// min(1, w.z / a_p(w)): the part of the wp facet that w sees over the walls.
    float g1(const vec3& w) const {
        const float cp = glm::dot(w, wp);
        if (!(w.z > 0.0f && cp > 0.0f)) return 0.0f;
        return std::min(1.0f, w.z * wp.z / cp);
    }
    vec3 mirror(const vec3& w) const { return w - 2.0f * glm::dot(w, wt) * wt; }

    /// f1 of the header, for a facet BSDF `f(wo, wi)` given in the local frame (+z up).
    template <class FacetBsdf>
    auto single(const vec3& wo, const vec3& wi, const FacetBsdf& f) const {
        const float lo = lambda_p(wo), li = lambda_p(wi);
        auto sum = f(wo, wi) * (lo * li);
        if (lo < 1.0f) sum += f(mirror(wo), wi) * ((1.0f - lo) * li);
        if (li < 1.0f) sum += f(wo, mirror(wi)) * (lo * (1.0f - li));
        return sum * wp.z;
    }
};

Facets facets_of_tilt(float tilt) {
    return {vec3(std::sin(tilt), 0.0f, std::cos(tilt)), vec3(-1.0f, 0.0f, 0.0f), std::sin(tilt)};
}

/// A(w) of f1 for a white Lambertian facet, over the tilt (0 to kMaxTiltDegrees), cos(w) and
/// the azimuth of w from the tilt's direction (0 to pi; the model is mirror-symmetric about
/// the plane of the tilt); and the cosine-weighted mean per tilt.
struct AlbedoTable {
    static constexpr int kTilts = 18, kCos = 25, kAzimuths = 25;
    std::vector<float> albedo;  // [tilt][cos][azimuth]
    std::array<float, kTilts> mean{};

    static float tilt_of(int i) {
        return glm::radians(MicrofacetNormalMapping::kMaxTiltDegrees) * float(i) /
               float(kTilts - 1);
    }
    static float cos_of(int j) { return std::max(1e-3f, float(j) / float(kCos - 1)); }
    static float azimuth_of(int k) { return kPi * float(k) / float(kAzimuths - 1); }
    float at(int i, int j, int k) const { return albedo[(size_t(i) * kCos + j) * kAzimuths + k]; }

    AlbedoTable() : albedo(size_t(kTilts) * kCos * kAzimuths) {
        constexpr int kQuadCos = 32, kQuadAzimuth = 64;
        // Built on first use, often from inside a render's parallel loop: isolated, so that
        // this thread cannot pick up an outer task (a tile) that would wait on this very
        // initialisation.
        tbb::this_task_arena::isolate([&] { fill(kQuadCos, kQuadAzimuth); });
        fill_means();
    }

    void fill(int kQuadCos, int kQuadAzimuth) {
        tbb::parallel_for(0, kTilts * kCos, [&](int ij) {
            const int i = ij / kCos, j = ij % kCos;
            const Facets facets = facets_of_tilt(tilt_of(i));
            const auto white = [&](const vec3& a, const vec3& b) {
                return glm::dot(a, facets.wp) > 0.0f && glm::dot(b, facets.wp) > 0.0f ? kInvPi
                                                                                      : 0.0f;
            };
            const float mu = cos_of(j), s = std::sqrt(std::max(0.0f, 1.0f - mu * mu));
            for (int k = 0; k < kAzimuths; ++k) {
                const float phi = azimuth_of(k);
                const vec3 wo(s * std::cos(phi), s * std::sin(phi), mu);
                double sum = 0.0;
                for (int a = 0; a < kQuadCos; ++a) {
                    const float mu_i = (float(a) + 0.5f) / kQuadCos;
                    const float s_i = std::sqrt(1.0f - mu_i * mu_i);
                    for (int c = 0; c < kQuadAzimuth; ++c) {
                        const float phi_i = 2.0f * kPi * (float(c) + 0.5f) / kQuadAzimuth;
                        const vec3 wi(s_i * std::cos(phi_i), s_i * std::sin(phi_i), mu_i);
                        sum += double(facets.single(wo, wi, white)) * mu_i;
                    }
                }
                albedo[(size_t(i) * kCos + j) * kAzimuths + k] =
                    float(sum * (2.0 * kPi / kQuadAzimuth) / kQuadCos);
            }
        });
    }

    void fill_means() {
        // (1 / pi) integral of A cos over the hemisphere, by the trapezoid rule on the grid (the
        // same piecewise-linear A that lookups interpolate), both halves of the azimuth.
        for (int i = 0; i < kTilts; ++i) {
            double sum = 0.0;
            for (int j = 0; j < kCos; ++j)
                for (int k = 0; k < kAzimuths; ++k) {
                    const double wj = (j == 0 || j == kCos - 1) ? 0.5 : 1.0;
                    const double wk = (k == 0 || k == kAzimuths - 1) ? 0.5 : 1.0;
                    sum += wj * wk * at(i, j, k) * (float(j) / float(kCos - 1));
                }
            const double d_mu = 1.0 / (kCos - 1), d_phi = kPi / (kAzimuths - 1);
            mean[size_t(i)] = float(2.0 * sum * d_mu * d_phi / kPi);
        }
    }
};

const AlbedoTable& albedo_table() {
    static const AlbedoTable table;
    return table;
}

}  // namespace

void MicrofacetNormalMapping::reset(const BsdfPlugin* inner, const vec3& wp) {
    m_inner = inner;
    vec3 p = glm::normalize(wp);
    const float min_cos = std::cos(glm::radians(kMaxTiltDegrees));
    const vec2 along(p.x, p.y);
    const float along_len = glm::length(along);
    m_flat = !(along_len > 1e-4f);
    if (m_flat) {
        m_wp = vec3(0, 0, 1);
        m_sin = 0.0f;
        m_frame = Frame();
        m_tilt_index = 0.0f;
        m_albedo_mean = 1.0f;
        return;
    }
    if (p.z < min_cos) {
        const vec2 dir = along / along_len;
        p = vec3(std::sqrt(1.0f - min_cos * min_cos) * dir, min_cos);
    }
    m_wp = p;
    m_sin = std::sqrt(std::max(0.0f, 1.0f - p.z * p.z));
    m_wt = vec3(-along / along_len, 0.0f);
    m_frame = Frame::from_z(m_wp);
    const float tilt = std::acos(std::clamp(p.z, -1.0f, 1.0f));
    m_tilt_index = std::clamp(tilt / glm::radians(kMaxTiltDegrees), 0.0f, 1.0f) *
                   float(AlbedoTable::kTilts - 1);
    const auto& table = albedo_table();
    const int i0 = std::min(int(m_tilt_index), AlbedoTable::kTilts - 2);
    const float t = m_tilt_index - float(i0);
    m_albedo_mean = (1.0f - t) * table.mean[size_t(i0)] + t * table.mean[size_t(i0 + 1)];
}

float MicrofacetNormalMapping::lambda_p(const vec3& w) const {
    return Facets{m_wp, m_wt, m_sin}.lambda_p(w);
}

float MicrofacetNormalMapping::g1(const vec3& w) const { return Facets{m_wp, m_wt, m_sin}.g1(w); }

float MicrofacetNormalMapping::white_albedo(const vec3& w) const {
    if (m_flat) return 1.0f;
    const auto& table = albedo_table();
    // The azimuth from the tilt's direction (-wt), folded onto [0, pi].
    const vec3 x = -m_wt, y(-x.y, x.x, 0.0f);
    const float phi = std::atan2(std::abs(glm::dot(w, y)), glm::dot(w, x));
    const float fi = m_tilt_index;
    const float fj = std::clamp(w.z, 0.0f, 1.0f) * float(AlbedoTable::kCos - 1);
    const float fk = std::clamp(phi / kPi, 0.0f, 1.0f) * float(AlbedoTable::kAzimuths - 1);
    const int i = std::min(int(fi), AlbedoTable::kTilts - 2);
    const int j = std::min(int(fj), AlbedoTable::kCos - 2);
    const int k = std::min(int(fk), AlbedoTable::kAzimuths - 2);
    const float ti = fi - float(i), tj = fj - float(j), tk = fk - float(k);
    float a = 0.0f;
    for (int di = 0; di < 2; ++di)
        for (int dj = 0; dj < 2; ++dj)
            for (int dk = 0; dk < 2; ++dk)
                a += (di ? ti : 1.0f - ti) * (dj ? tj : 1.0f - tj) * (dk ? tk : 1.0f - tk) *
                     table.at(i + di, j + dj, k + dk);
    return std::clamp(a, 0.0f, 1.0f);
}

Color MicrofacetNormalMapping::eval(const BsdfInstance& b, const vec3& wo, const vec3& wi) const {
    if (m_flat) return m_inner->eval(b, wo, wi);
    if (!(wo.z > 0.0f && wi.z > 0.0f)) return Color(0.0f);
    const Facets facets{m_wp, m_wt, m_sin};
    Color f = facets.single(wo, wi, [&](const vec3& o, const vec3& i) { return f_facet(b, o, i); });
    const float lost = 1.0f - m_albedo_mean;
    if (lost > 1e-6f)
        f += b.albedo * ((1.0f - white_albedo(wo)) * (1.0f - white_albedo(wi)) * kInvPi / lost);
    return f;
}

float MicrofacetNormalMapping::walk_pdf(const BsdfInstance& b, const vec3& wo,
                                        const vec3& wi) const {
    const float lo = lambda_p(wo);
    const vec3 ri = mirror(wi);
    // wo meets wp: d = wi leaves over the walls, or d = r(wi) meets the wall and is mirrored.
    float p = lo * (pdf_facet(b, wo, wi) * g1(wi) +
                    (glm::dot(wi, m_wt) > 0.0f ? pdf_facet(b, wo, ri) * (1.0f - g1(ri)) : 0.0f));
    // wo meets the wall first, then wp from r(wo); d = wi must leave over the walls.
    if (lo < 1.0f) p += (1.0f - lo) * pdf_facet(b, mirror(wo), wi) * g1(wi);
    return p;
}

float MicrofacetNormalMapping::pdf(const BsdfInstance& b, const vec3& wo, const vec3& wi) const {
    if (m_flat) return m_inner->pdf(b, wo, wi);
    if (!(wo.z > 0.0f && wi.z > 0.0f)) return 0.0f;
    const float p_ms = 1.0f - white_albedo(wo);
    return (1.0f - p_ms) * walk_pdf(b, wo, wi) + p_ms * cosine_hemisphere_pdf(wi.z);
}

BsdfSample MicrofacetNormalMapping::sample(const BsdfInstance& b, const vec3& wo, float u_lobe,
                                           const vec2& u) const {
    if (m_flat) return m_inner->sample(b, wo, u_lobe, u);
    BsdfSample s;
    if (!(wo.z > 0.0f)) return s;
    // One uniform number makes every discrete choice, each taking the part of [0, 1) left by
    // the one before (stretched back to [0, 1)); the escape test takes the low bits of what
    // the facet's lobe choice read.
    const float p_ms = 1.0f - white_albedo(wo);
    vec3 wi;
    if (u_lobe < p_ms) {
        wi = sample_cosine_hemisphere(u);
    } else {
        float v = p_ms < 1.0f ? (u_lobe - p_ms) / (1.0f - p_ms) : 0.0f;
        const float lo = lambda_p(wo);
        const bool via_wall = v >= lo;
        v = via_wall ? (lo < 1.0f ? (v - lo) / (1.0f - lo) : 0.0f) : (lo > 0.0f ? v / lo : 0.0f);
        v = std::min(v, 0x1.fffffep-1f);
        const float u_escape = v * 4096.0f - std::floor(v * 4096.0f);
        const vec3 from = via_wall ? mirror(wo) : wo;
        const BsdfSample fs = m_inner->sample(b, m_frame.to_local(from), v, u);
        if (!(fs.pdf > 0.0f)) return s;
        const vec3 d = m_frame.to_world(fs.wi);
        if (!(d.z > 0.0f)) return s;  // below the surface: it meets wp again, not modelled
        if (u_escape < g1(d))
            wi = d;
        else if (!via_wall)
            wi = mirror(d);
        else
            return s;  // mirrored once already: it meets the walls or wp again
    }
    if (!(wi.z > 0.0f)) return s;
    s.wi = glm::normalize(wi);
    s.pdf = pdf(b, wo, s.wi);
    if (!(s.pdf > 0.0f)) {
        s.pdf = 0.0f;
        return s;
    }
    s.f = eval(b, wo, s.wi);
    return s;
}

}  // namespace relief
