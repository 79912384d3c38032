// materials/detail/parallax.cpp: the parallax family (Kaneko's offset, Welsh's offset limiting,
// McGuire's steep parallax, Tatarchuk's parallax occlusion mapping, Policarpo's relief mapping)
// as a height field in the relief shell of the hit triangle, for every ray of the path tracer.
//
// The shell (docs/parallax.md). At the base hit P the triangle's dP/du, dP/dv (uv set 0) and the
// unit smooth normal N span affine shell coordinates q = (du, dv, offset): the point
// P + du dP/du + dv dP/dv + offset N. The relief surface is offset(uv) = (h(uv) - m) D, the same
// surface displacement builds (docs/height-maps.md: P + (h - m) D N), so the shell lies between -m
// D and (1 - m) D. A world direction d becomes w = (dP/du, dP/dv, N)^-1 d, a 3x3 solve that is
// exact for skewed and non-orthogonal uvs, and a ray is q(t) = q0 + t w with t a world distance
// along d.
//
// The camera (or any incoming) ray enters the shell top at t = (1 - m) D / w.z <= 0 (before the
// triangle when m < 1) and reaches its bottom at t = -m D / w.z. The march methods step n times
// uniformly in t between the two (equal layers in depth; n from min_steps at normal incidence to
// max_steps at grazing, Tatarchuk's lerp), stop at the first sample on or below the surface and
// refine between it and the sample before: `steep` takes that sample, `pom` intersects the
// height segment between the two (false position; refine_steps 1 is Tatarchuk's single secant),
// `relief` bisects refine_steps times. `offset` moves uv by w.xy s / w.z with s the offset at
// the base uv (Kaneko: the point of the ray at that height), `offset_limited` drops the 1/cos
// (Welsh). The visible point P* is the relief surface at the found uv (on the ray up to the
// refinement's tolerance for the march methods); every uv set moves with it (the same barycentric
// shift), the shading normal becomes the height field's normal there, the hit's geometric normal
// too (it is the surface the rays see), and depth_offset is the distance along the ray from P to
// P*, which the integrator adds to `depth` and writes to `pom_depth`.
//
// Secondary rays (see DetailPlugin::shell_transmission / shell_bounce). A shadow ray first
// marches the height field from P* towards the light (self_shadow hard: blocked by any sample
// below the surface; soft: Tatarchuk-style penumbra estimate), then the scene from the point
// where it leaves the shell top, offset off the base triangle, so it never meets its own
// triangle. A BSDF ray marches from P* too: when it meets the height field again (inside a
// mortar joint), that is the next hit of the path (inter-reflection in the relief); otherwise it
// continues from the shell top. A ray arriving from elsewhere runs the same march as a camera
// ray, so all rays see one surface. Offset methods have no march of their own; their secondary
// rays march like `pom`. The frame is the one at P for the whole march (a locally planar base):
// the technique's known limit on curved meshes, beside the base mesh's unchanged silhouette.
#include <algorithm>
#include <cmath>

#include "materials/detail/height_detail.h"

namespace relief {

namespace {

enum class Method { Offset, OffsetLimited, Steep, Pom, Relief };
enum class UvBorder { Clamp, Repeat, Discard };
enum class SelfShadow { None, Hard, Soft };

const std::vector<std::string>& method_names() {
    static const std::vector<std::string> kNames = {"offset", "offset_limited", "steep", "pom",
                                                    "relief"};
    return kNames;
}

Method method_from_name(const std::string& name) {
    const auto& names = method_names();
    const auto it = std::find(names.begin(), names.end(), name);
    return it == names.end() ? Method::Pom : Method(it - names.begin());
}

bool is_offset(Method m) { return m == Method::Offset || m == Method::OffsetLimited; }

bool inside_unit_square(const vec2& uv) {
    return uv.x >= 0.0f && uv.x <= 1.0f && uv.y >= 0.0f && uv.y <= 1.0f;
}

/// The shell's affine frame at the base hit: world = p + dpdu q.x + dpdv q.y + n q.z.
struct ShellFrame {
    vec3 p{0.0f}, dpdu{0.0f}, dpdv{0.0f}, n{0.0f};
    mat3 to_shell{1.0f};

    bool init(const vec3& p_, const vec3& du, const vec3& dv, const vec3& n_) {
        p = p_;
        dpdu = du;
        dpdv = dv;
        n = n_;
        const mat3 m(du, dv, n);
        const float det = glm::determinant(m);
        const float size = glm::length(du) * glm::length(dv);
        // N nearly in the uv plane (or no uvs at all): no shell to march.
        if (!(std::abs(det) > 1e-6f * size) || !std::isfinite(det)) return false;
        to_shell = glm::inverse(m);
        return true;
    }
    vec3 direction(const vec3& d) const { return to_shell * d; }
    vec3 world(const vec3& q) const { return p + dpdu * q.x + dpdv * q.y + n * q.z; }
};

}  // namespace

struct ParallaxSettings {
    Method method = Method::Pom;
    int min_steps = 8;
    int max_steps = 32;
    int refine_steps = 6;
    UvBorder border = UvBorder::Repeat;
    SelfShadow self_shadow = SelfShadow::Hard;
    float softness = 0.1f;
    bool height_normal = true;
};

class Parallax final : public DetailPlugin {
  public:
    static PluginInfo info();
    explicit Parallax(const Params& params);
    Parallax(std::shared_ptr<const HeightSource> height, const ParallaxSettings& settings);

    void apply(ShadingPoint& sp) const override;
    const char* mode() const override { return is_offset(m_settings.method) ? "parallax" : "pom"; }
    /// Tangents for `--detail normal`, which turns this height into a tangent-space normal map.
    int tangent_uv_set() const override { return m_height->uv_set(); }
    bool moves_point() const override { return true; }
    std::shared_ptr<const DetailPlugin> as_mode(const std::string& mode) const override;
    float shell_transmission(const ShadingPoint& sp, const vec3& wi, vec3& exit) const override;
    bool shell_bounce(ShadingPoint& sp, const vec3& wi, vec3& exit) const override;

  private:
    /// The relief's offset along N at uv (world units); -infinity where `discard` leaves no
    /// surface (outside the uv square).
    float surface(vec2 uv) const;
    /// The uv the height is read at under the `uv_border` rule (clamped, or as it is); false
    /// where `discard` leaves no surface.
    bool border_uv(vec2& uv) const;
    /// An upper bound on surface(uv) that costs one load (HeightSource::height_bounds): a
    /// march sample above it is above the surface without a lookup.
    float surface_bound(vec2 uv) const;
    /// March steps for a ray at this cosine to N (Tatarchuk: more at grazing angles) across
    /// the whole shell depth.
    int steps(float cos_theta) const;
    /// The steps for a ray that crosses only `span` of the shell's depth (a secondary ray from
    /// the relief surface to the shell's top or bottom): the same layer thickness in depth as
    /// steps(), so a ray leaving a brick top near the shell top takes a step or two, not 32.
    int steps(float cos_theta, float span) const;
    /// The first t in [t0, t1] where q0 + t w lies on or below the surface after `n` uniform
    /// steps and the refinement of `method`. `test_start`: the sample at t0 counts too (a ray
    /// entering at the shell top); otherwise the ray starts on the surface and leaves it.
    bool march(vec2 uv0, const vec3& q0, const vec3& w, float t0, float t1, int n, bool test_start,
               Method method, float& t_hit) const;
    /// Moves sp to the relief surface at base uv + duv (uvs, position, normals, shell.q).
    void move_to(ShadingPoint& sp, const ShellFrame& frame, vec2 duv) const;
    /// The march used by secondary rays (offset methods have none of their own).
    Method secondary_method() const {
        return is_offset(m_settings.method) ? Method::Pom : m_settings.method;
    }

    std::shared_ptr<const HeightSource> m_height;
    ParallaxSettings m_settings;
    float m_top = 0.0f, m_bottom = 0.0f;  ///< shell offsets (1 - m) D and -m D
};

PluginInfo Parallax::info() {
    PluginInfo info;
    info.name = "parallax";
    info.kind = PluginKind::Detail;
    info.summary =
        "The parallax family (offset, offset limiting, steep parallax, POM, relief mapping): "
        "uv, position and depth from marching the height field in the triangle's relief shell, "
        "with self-shadowing, for every ray";
    info.detail_mode = "parallax pom";
    info.identity_param = "scale";
    info.needs.height = true;
    HeightSource::declare(info);
    declare_param(info, "method", ParamType::Enum, "pom", 0, 0,
                  "`offset` (Kaneko 2001: uv + h V.xy / V.z), `offset_limited` (Welsh 2004: "
                  "without the 1/V.z), `steep` (McGuire 2005: linear march, the first sample "
                  "below), `pom` (Tatarchuk 2006: linear march, then false position between the "
                  "last two samples), `relief` (Policarpo 2005: linear march, then bisection). "
                  "The offset methods are the `parallax` detail mode, the others `pom`.",
                  method_names());
    declare_param(info, "min_steps", ParamType::Int, 8, 1, 1024,
                  "Linear-march samples at normal incidence.");
    declare_param(info, "max_steps", ParamType::Int, 32, 1, 4096,
                  "Linear-march samples at grazing incidence (the count is interpolated by the "
                  "cosine to the normal); at least `min_steps`.");
    declare_param(info, "refine_steps", ParamType::Int, 6, 0, 64,
                  "Refinement after the linear march: false-position steps for `pom` (1 = "
                  "Tatarchuk's single secant; fewer once the point lies within 1e-3 of the "
                  "shell's depth of the surface), bisections for `relief`; unused by the others.");
    declare_param(info, "uv_border", ParamType::Enum, "repeat", 0, 0,
                  "Where the march leaves the uv square [0,1]^2: `repeat` (the height's own wrap, "
                  "for tiling maps), `clamp` (uv clamped to the square: edge texels stretch), "
                  "`discard` (no surface outside: the ray misses this triangle and continues, "
                  "which cuts the silhouette out at the uv border).",
                  {"repeat", "clamp", "discard"});
    declare_param(info, "self_shadow", ParamType::Enum, "hard", 0, 0,
                  "Shadow rays march the height field towards the light first: `hard` (any sample "
                  "below the surface blocks; light sampling gives area lights their penumbra), "
                  "`soft` (Tatarchuk-style estimate: visibility min over samples of 0.5 + "
                  "clearance / (2 distance shadow_softness)), `none` (the height field casts no "
                  "shadows; bounces still meet it).",
                  {"hard", "soft", "none"});
    declare_param(info, "shadow_softness", ParamType::Float, 0.1, 0.001, 10.0,
                  "`soft` self-shadows: the tangent of the penumbra's half-angle.");
    declare_param(info, "shading_normal", ParamType::Enum, "height", 0, 0,
                  "The shading normal at the visible point: `height` (the height field's normal "
                  "there) or `base` (the smooth normal: parallax without its shading). A "
                  "normal_map after this plugin replaces it, read at the moved uv.",
                  {"height", "base"});
    return info;
}

Parallax::Parallax(const Params& params) : m_height(std::make_shared<HeightSource>(params)) {
    ParallaxSettings& s = m_settings;
    s.method = method_from_name(params.get_string("method"));
    s.min_steps = params.get_int("min_steps");
    s.max_steps = params.get_int("max_steps");
    s.refine_steps = params.get_int("refine_steps");
    const std::string border = params.get_string("uv_border");
    s.border = border == "clamp"     ? UvBorder::Clamp
               : border == "discard" ? UvBorder::Discard
                                     : UvBorder::Repeat;
    const std::string shadow = params.get_string("self_shadow");
    s.self_shadow = shadow == "none"   ? SelfShadow::None
                    : shadow == "soft" ? SelfShadow::Soft
                                       : SelfShadow::Hard;
    s.softness = params.get_float("shadow_softness");
    s.height_normal = params.get_string("shading_normal") == "height";
    if (s.max_steps < s.min_steps)
        throw ParamError("max_steps", "must be at least min_steps (" + std::to_string(s.min_steps) +
                                          "), got " + std::to_string(s.max_steps));
    if (m_height->uv_set() != 0)
        throw ParamError("height", "parallax reads uv set 0 only (dP/du is that set's)");
    m_top = (1.0f - m_height->midlevel()) * m_height->scale();
    m_bottom = -m_height->midlevel() * m_height->scale();
}

Parallax::Parallax(std::shared_ptr<const HeightSource> height, const ParallaxSettings& settings)
    : m_height(std::move(height)), m_settings(settings) {
    m_top = (1.0f - m_height->midlevel()) * m_height->scale();
    m_bottom = -m_height->midlevel() * m_height->scale();
}

std::shared_ptr<const DetailPlugin> Parallax::as_mode(const std::string& mode) const {
    if (mode == "parallax" || mode == "pom") {
        // The other parallax mode keeps this plugin's steps, border and shadows.
        ParallaxSettings s = m_settings;
        s.method = mode == "parallax" ? Method::OffsetLimited : Method::Pom;
        return std::make_shared<Parallax>(m_height, s);
    }
    return height_as_mode(m_height, mode);
}

bool Parallax::border_uv(vec2& uv) const {
    if (m_settings.border == UvBorder::Clamp) {
        uv = glm::clamp(uv, vec2(0.0f), vec2(1.0f));
    } else if (m_settings.border == UvBorder::Discard && !inside_unit_square(uv)) {
        return false;
    }
    return true;
}

float Parallax::surface(vec2 uv) const {
    if (!border_uv(uv)) return -kInfinity;
    return (m_height->height(uv) - m_height->midlevel()) * m_height->scale();
}

float Parallax::surface_bound(vec2 uv) const {
    if (!border_uv(uv)) return -kInfinity;
    float lo, hi;
    m_height->height_bounds(uv, lo, hi);
    const float D = m_height->scale();
    return ((D >= 0.0f ? hi : lo) - m_height->midlevel()) * D;
}

int Parallax::steps(float cos_theta) const {
    const float c = std::clamp(std::abs(cos_theta), 0.0f, 1.0f);
    const float n = float(m_settings.max_steps) +
                    (float(m_settings.min_steps) - float(m_settings.max_steps)) * c;
    return std::clamp(int(std::lround(n)), m_settings.min_steps, m_settings.max_steps);
}

int Parallax::steps(float cos_theta, float span) const {
    const int n = steps(cos_theta);
    const float depth = m_top - m_bottom;
    if (!(depth > 0.0f)) return n;
    const float fraction = std::clamp(std::abs(span) / depth, 0.0f, 1.0f);
    return std::clamp(int(std::ceil(float(n) * fraction)), 1, n);
}

bool Parallax::march(vec2 uv0, const vec3& q0, const vec3& w, float t0, float t1, int n,
                     bool test_start, Method method, float& t_hit) const {
    // f > 0 above the surface, f <= 0 on or below it (+infinity where there is no surface).
    const auto f = [&](float t) {
        const vec3 q = q0 + t * w;
        return q.z - surface(uv0 + vec2(q));
    };
    // Whether the sample at t is above the surface's bound there: then f(t) > 0, and the
    // sample needs no lookup (its f is taken only if it ends up bracketing the hit).
    const auto clear = [&](float t) {
        const vec3 q = q0 + t * w;
        return q.z > surface_bound(uv0 + vec2(q));
    };
    float ta = t0, fa = kInfinity;
    bool fa_known = true;
    if (test_start) {
        if (clear(t0)) {
            fa_known = false;
        } else {
            fa = f(t0);
            if (fa <= 0.0f) {
                t_hit = t0;
                return true;
            }
        }
    }
    for (int k = 1; k <= n; ++k) {
        float tb = t0 + (t1 - t0) * (float(k) / float(n));
        if (clear(tb)) {
            ta = tb;
            fa_known = false;
            continue;
        }
        float fb = f(tb);
        if (!(fb <= 0.0f)) {
            ta = tb;
            fa = fb;
            fa_known = true;
            continue;
        }
        if (!fa_known) fa = f(ta);
        // Bracketed: ta above, tb on or below.
        const int refine = m_settings.refine_steps;
        if (method == Method::Relief) {
            for (int i = 0; i < refine; ++i) {
                const float tm = 0.5f * (ta + tb);
                if (f(tm) <= 0.0f)
                    tb = tm;
                else
                    ta = tm;
            }
            t_hit = refine > 0 ? 0.5f * (ta + tb) : tb;
        } else if (method == Method::Pom) {
            float t = tb;
            for (int i = 0; i < refine; ++i) {
                // The crossing of the straight segment between the two samples; bisection when
                // the upper one has no surface below it (a discarded border).
                t = std::isfinite(fa) && fa > fb ? ta + (tb - ta) * (fa / (fa - fb))
                                                 : 0.5f * (ta + tb);
                if (i + 1 == refine) break;
                const float ft = f(t);
                // On the surface to within a thousandth of the shell's depth (for D = 5 cm,
                // 50 micrometres: a hundredth of a pixel on the bench's brick plane; the
                // parallax tests' position errors do not move): converged.
                if (std::abs(ft) <= 1e-3f * (m_top - m_bottom)) break;
                if (ft <= 0.0f) {
                    tb = t;
                    fb = ft;
                } else {
                    ta = t;
                    fa = ft;
                }
            }
            t_hit = t;
        } else {
            t_hit = tb;  // steep: the first layer below the surface
        }
        return true;
    }
    return false;
}

void Parallax::move_to(ShadingPoint& sp, const ShellFrame& frame, vec2 duv) const {
    const vec2 uv0 = sp.shell.uv[0];
    vec2 uv = uv0 + duv;
    if (m_settings.border == UvBorder::Clamp) {
        uv = glm::clamp(uv, vec2(0.0f), vec2(1.0f));
        duv = uv - uv0;
    }
    const HeightSample hs = m_height->eval(uv);
    const float D = m_height->scale();
    const vec3 q(duv, (hs.h - m_height->midlevel()) * D);
    sp.shell.q = q;
    sp.p = frame.world(q);

    // Every uv set moves with the same barycentric shift as set 0.
    sp.uv[0] = uv;
    if (sp.uv_count > 1) {
        const Mesh& mesh = *sp.mesh;
        const glm::uvec3 tri = mesh.triangle(sp.prim);
        const uint32_t i0 = tri.x, i1 = tri.y, i2 = tri.z;
        const auto& t0 = mesh.uvs[0];
        const vec2 e1 = t0[i1] - t0[i0], e2 = t0[i2] - t0[i0];
        const float det = e1.x * e2.y - e1.y * e2.x;
        if (std::abs(det) > 1e-20f) {
            const float b1 = (duv.x * e2.y - duv.y * e2.x) / det;
            const float b2 = (e1.x * duv.y - e1.y * duv.x) / det;
            for (int s = 1; s < sp.uv_count; ++s) {
                const auto& ts = mesh.uvs[size_t(s)];
                sp.uv[s] = sp.shell.uv[s] + b1 * (ts[i1] - ts[i0]) + b2 * (ts[i2] - ts[i0]);
            }
        }
    }

    const vec3 nh = relief_normal(frame.dpdu, frame.dpdv, frame.n, D, hs);
    sp.n_geometric = nh;
    sp.n_smooth = nh;
    sp.n_shading = m_settings.height_normal ? nh : frame.n;
}

void Parallax::apply(ShadingPoint& sp) const {
    if (m_height->is_constant()) return;  // scale 0 or a flat height: exactly no parallax
    const vec3 n = sp.n_shading;
    ShellFrame frame;
    if (!frame.init(sp.p, sp.dpdu, sp.dpdv, n)) return;
    const vec3 d = -sp.wo;
    const vec3 w = frame.direction(d);
    if (!(w.z < 0.0f)) return;  // the ray does not go down into the shell

    sp.shell.technique = this;
    sp.shell.p = sp.p;
    sp.shell.n = n;
    sp.shell.n_triangle = sp.n_geometric;
    for (int s = 0; s < kMaxUvSets; ++s) sp.shell.uv[s] = sp.uv[s];

    const vec2 uv0 = sp.uv[0];
    const float cos_theta = std::min(1.0f, -glm::dot(d, n));
    vec2 duv(0.0f);
    if (is_offset(m_settings.method)) {
        const float s = surface(uv0);
        if (!std::isfinite(s)) {
            sp.discarded = true;
            return;
        }
        duv = vec2(w) * (s / w.z);  // the ray's point at the height of the base uv
        if (m_settings.method == Method::OffsetLimited) duv *= cos_theta;
    } else {
        const float t0 = m_top / w.z, t1 = m_bottom / w.z;  // shell top (t0 <= 0), bottom
        float t = t1;
        if (!march(uv0, vec3(0.0f), w, t0, t1, steps(cos_theta), true, m_settings.method, t)) {
            // The shell's bottom lies on or below the relief wherever there is one, so only a
            // discarded border lets a ray through the whole shell; otherwise rounding left the
            // last sample a hair above relief that sits on the bottom (h = 0), and that is the hit.
            if (m_settings.border == UvBorder::Discard && !inside_unit_square(uv0 + vec2(w) * t1)) {
                sp.discarded = true;
                return;
            }
            t = t1;
        }
        duv = vec2(w) * t;
    }
    if (m_settings.border == UvBorder::Discard && !inside_unit_square(uv0 + duv)) {
        sp.discarded = true;
        return;
    }
    move_to(sp, frame, duv);
    sp.depth_offset = glm::dot(sp.p - sp.shell.p, d);
}

float Parallax::shell_transmission(const ShadingPoint& sp, const vec3& wi, vec3& exit) const {
    exit = sp.p;
    ShellFrame frame;
    if (!frame.init(sp.shell.p, sp.dpdu, sp.dpdv, sp.shell.n)) return 1.0f;
    const vec3 w = frame.direction(wi);
    // Towards the inside of the relief (below the base surface's plane): the relief is in the way.
    if (!(w.z > 0.0f)) return 0.0f;
    const vec3& q0 = sp.shell.q;
    const float t_exit = std::max(0.0f, (m_top - q0.z) / w.z);
    exit = frame.world(q0 + t_exit * w);
    if (!std::isfinite(exit.x + exit.y + exit.z)) {
        exit = sp.p;
        return 0.0f;
    }
    if (m_settings.self_shadow == SelfShadow::None || !(t_exit > 0.0f)) return 1.0f;
    const int n = steps(glm::dot(wi, frame.n), t_exit * w.z);
    const vec2 uv0 = sp.shell.uv[0];
    float visible = 1.0f;
    for (int k = 1; k <= n; ++k) {
        const float t = t_exit * (float(k) / float(n));
        const vec3 q = q0 + t * w;
        // Above the surface's bound the sample is clear (hard), or far enough above it that
        // its penumbra term is 1 (soft): no lookup.
        const float above_bound = q.z - surface_bound(uv0 + vec2(q));
        if (m_settings.self_shadow == SelfShadow::Hard ? above_bound > 0.0f
                                                       : above_bound >= t * m_settings.softness)
            continue;
        const float clearance = q.z - surface(uv0 + vec2(q));
        if (m_settings.self_shadow == SelfShadow::Hard) {
            if (clearance < 0.0f) return 0.0f;
        } else {
            const float v =
                std::clamp(0.5f + clearance / (2.0f * t * m_settings.softness), 0.0f, 1.0f);
            visible = std::min(visible, v);
            if (visible == 0.0f) return 0.0f;
        }
    }
    return visible;
}

bool Parallax::shell_bounce(ShadingPoint& sp, const vec3& wi, vec3& exit) const {
    exit = sp.p;
    ShellFrame frame;
    if (!frame.init(sp.shell.p, sp.dpdu, sp.dpdv, sp.shell.n)) return false;
    const vec3 w = frame.direction(wi);
    const vec3 q0 = sp.shell.q;
    float t_end;
    if (w.z > 0.0f)
        t_end = (m_top - q0.z) / w.z;
    else if (w.z < 0.0f)
        t_end = (m_bottom - q0.z) / w.z;
    else
        return false;
    t_end = std::max(t_end, 0.0f);
    if (!std::isfinite(t_end)) return false;
    float t = t_end;
    bool hit = t_end > 0.0f &&
               march(sp.shell.uv[0], q0, w, 0.0f, t_end, steps(glm::dot(wi, frame.n), t_end * w.z),
                     false, secondary_method(), t);
    // Downwards the shell's bottom is on or below the relief (see apply), unless discarded there.
    if (!hit && w.z < 0.0f && t_end > 0.0f)
        hit = m_settings.border != UvBorder::Discard ||
              inside_unit_square(sp.shell.uv[0] + vec2(q0 + t_end * w));
    if (hit) {
        move_to(sp, frame, vec2(q0 + t * w));
        sp.wo = -wi;
        return true;
    }
    exit = frame.world(q0 + t_end * w);
    return false;
}

RELIEF_REGISTER_PLUGIN(Parallax);

std::shared_ptr<const DetailPlugin> make_parallax_detail(std::shared_ptr<const HeightSource> height,
                                                         const std::string& method) {
    ParallaxSettings s;
    s.method = method_from_name(method);
    return std::make_shared<Parallax>(std::move(height), s);
}

}  // namespace relief
