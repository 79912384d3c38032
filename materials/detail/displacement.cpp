// materials/detail/displacement.cpp: true displacement, the ground truth of every comparison.
//
// The plugin only declares what to build: renderer/scene/displace.cpp tessellates every base
// triangle of the meshes that use the material (uniform `level`, or adaptive from the render
// camera and the height's texels), moves each vertex by (h - midlevel) D along the smooth normal
// (the surface bump_map and parallax assume) and gives it the height field's normal, before the
// BVH is built. `tessellate` hands Embree triangles, `embree_grid` the same micro-triangles as
// Embree grid primitives (no index buffer, compact leaves).
#include "materials/detail/height_detail.h"

namespace relief {

namespace {

class Displacement final : public DetailPlugin {
  public:
    static PluginInfo info();
    explicit Displacement(const Params& params);
    Displacement(std::shared_ptr<const HeightSource> height, const DisplacementSpec& spec)
        : m_height(std::move(height)), m_spec(spec) {
        m_spec.height = m_height;
    }

    void apply(ShadingPoint& sp) const override;
    const char* mode() const override { return "displacement"; }
    /// Tangents for `--detail normal`, which turns this height into a tangent-space normal map.
    int tangent_uv_set() const override { return m_height->uv_set(); }
    const DisplacementSpec* displacement() const override { return &m_spec; }
    std::shared_ptr<const DetailPlugin> as_mode(const std::string& mode) const override {
        return mode == "displacement" ? nullptr : height_as_mode(m_height, mode);
    }

  private:
    std::shared_ptr<const HeightSource> m_height;
    DisplacementSpec m_spec;
};

PluginInfo Displacement::info() {
    PluginInfo info;
    info.name = "displacement";
    info.kind = PluginKind::Detail;
    info.summary =
        "True displacement: the meshes are tessellated and their vertices moved by the height "
        "field before rendering (crack-free across shared edges and uv seams)";
    info.detail_mode = "displacement";
    info.identity_param = "scale";
    info.needs.height = true;
    info.needs.geometry = true;
    HeightSource::declare(info);
    declare_param(info, "method", ParamType::Enum, "tessellate", 0, 0,
                  "`tessellate` (Relief's tessellation as Embree triangles), `embree_grid` (the "
                  "same micro-triangles as Embree grid primitives: the memory-compact form) or "
                  "`embree_subdiv` (Embree subdivision geometry, pinned to the base triangles, "
                  "with the same edge levels and a displacement callback that gives base edges "
                  "and corners one height shared by every side of a uv seam).",
                  {"tessellate", "embree_grid", "embree_subdiv"});
    declare_param(info, "tessellation", ParamType::Enum, "adaptive", 0, 0,
                  "`adaptive` (each base edge gets micro-edges of about `edge_length` pixels in "
                  "the render camera, no finer than the height's texels, at most `max_level`) or "
                  "`uniform` (`level` micro-edges along every base edge).",
                  {"adaptive", "uniform"});
    declare_param(info, "level", ParamType::Int, 64, 2, 16384,
                  "Uniform tessellation: micro-edges along every base edge (rounded up to even).");
    declare_param(info, "edge_length", ParamType::Float, 1.0, 0.05, 1000.0,
                  "Adaptive tessellation: the target micro-edge length in pixels.");
    declare_param(info, "max_level", ParamType::Int, 2048, 2, 16384,
                  "Adaptive tessellation: at most this many micro-edges along a base edge.");
    return info;
}

Displacement::Displacement(const Params& params)
    : m_height(std::make_shared<HeightSource>(params)) {
    m_spec.height = m_height;
    const std::string method = params.get_string("method");
    m_spec.method = method == "embree_grid"     ? DisplacementSpec::Method::EmbreeGrid
                    : method == "embree_subdiv" ? DisplacementSpec::Method::EmbreeSubdiv
                                                : DisplacementSpec::Method::Tessellate;
    m_spec.adaptive = params.get_string("tessellation") == "adaptive";
    m_spec.level = params.get_int("level");
    m_spec.edge_pixels = params.get_float("edge_length");
    m_spec.max_level = params.get_int("max_level");
}

void Displacement::apply(ShadingPoint& sp) const {
    // Relief's tessellations carry the height field's normals in their vertices; on Embree's
    // subdivision surface the hit has the base's smooth normal, so take the same normal here:
    // cross(dP/du + D h_u N, dP/dv + D h_v N) with the base triangle's dP/du, dP/dv.
    if (!sp.mesh->subdiv) return;
    sp.n_shading =
        relief_normal(sp.dpdu, sp.dpdv, sp.n_shading, m_height->scale(), m_height->eval(sp.uv[0]));
}

}  // namespace

RELIEF_REGISTER_PLUGIN(Displacement);

std::shared_ptr<const DetailPlugin> make_displacement_detail(
    std::shared_ptr<const HeightSource> height) {
    return std::make_shared<Displacement>(std::move(height), DisplacementSpec{});
}

}  // namespace relief
