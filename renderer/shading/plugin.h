// renderer/shading/plugin.h: the two plugin interfaces (BSDFs and detail techniques) and the
// registry through which each plugin file registers itself (RELIEF_REGISTER_PLUGIN). Plugins
// outside Relief's tree include renderer/shading/plugin_sdk.h instead (docs/extending.md).
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "renderer/shading/params.h"
#include "renderer/shading/shading_point.h"
#include "renderer/shading/terminator.h"

namespace relief {

/// A sampled direction. `f` is the BSDF value (not divided by pdf, no cosine).
struct BsdfSample {
    vec3 wi{0.0f};  ///< local shading frame, unit
    Color f{0.0f};
    float pdf = 0.0f;
    bool delta = false;
};

/// Per-hit BSDF state: the plugin resolves its textures once into this buffer (no allocation),
/// and eval/sample/pdf then work on it in the local shading frame (z = n_shading).
struct BsdfInstance {
    static constexpr int kMaxFloats = 32;
    float data[kMaxFloats];  ///< uninitialised: setup() writes what it uses (one per hit)
    Color albedo{0.0f};      ///< for the albedo AOV and the raster integrator
    float opacity = 1.0f;    ///< coverage in [0,1] (glTF alpha)
};

class Plugin {
  public:
    virtual ~Plugin() = default;
};

/// A BSDF. Directions are unit vectors in the local shading frame pointing away from the
/// surface; the cosine factor is applied by the integrator, not here.
class BsdfPlugin : public Plugin {
  public:
    /// Reads textures at the shading point and fills `out`.
    virtual void setup(const ShadingPoint& sp, BsdfInstance& out) const = 0;
    virtual Color eval(const BsdfInstance& b, const vec3& wo, const vec3& wi) const = 0;
    virtual float pdf(const BsdfInstance& b, const vec3& wo, const vec3& wi) const = 0;
    /// `u_lobe` picks a lobe, `u` warps to a direction. Returns pdf == 0 on failure.
    virtual BsdfSample sample(const BsdfInstance& b, const vec3& wo, float u_lobe,
                              const vec2& u) const = 0;
    /// sample() for the n <= kLanes lanes of a packet whose vertices have this BSDF: out[i] is
    /// sample(*b[i], wo[i], u_lobe[i], u[i]), bit for bit. One by one unless a plugin runs its
    /// own per-lane function in a loop of fixed width that the compiler vectorizes.
    static constexpr int kLanes = 16;
    /// eval() and, with `pdfs`, pdf() for n <= kLanes lanes with this BSDF: f[i] and pdfs[i]
    /// are eval(*b[i], wo[i], wi[i]) and pdf(...), bit for bit. One by one unless a plugin
    /// shares the work of the two or runs its own per-lane function in a vector loop.
    virtual void eval_lanes(const BsdfInstance* const* b, const vec3* wo, const vec3* wi, int n,
                            Color* f, float* pdfs) const {
        for (int i = 0; i < n; ++i) {
            f[i] = eval(*b[i], wo[i], wi[i]);
            if (pdfs) pdfs[i] = pdf(*b[i], wo[i], wi[i]);
        }
    }
    virtual void sample_lanes(const BsdfInstance* const* b, const vec3* wo, const float* u_lobe,
                              const vec2* u, int n, BsdfSample* out) const {
        for (int i = 0; i < n; ++i) out[i] = sample(*b[i], wo[i], u_lobe[i], u[i]);
    }
    /// Baked ambient occlusion in [0, 1] at the shading point (glTF occlusionTexture): the
    /// raster integrator dims its ambient term by it, as a game engine does. The path tracer
    /// traces occlusion itself and never asks, so the lookup is not part of setup(). 1 unless
    /// the plugin has one.
    virtual float ambient_occlusion(const ShadingPoint&) const { return 1.0f; }
    /// Radiance the surface emits towards wo (local frame); black unless the plugin emits.
    virtual Color emitted(const BsdfInstance&, const vec3&) const { return Color(0.0f); }
    /// Whether setup() reads a texture: camera hits then need uv differentials for filtered
    /// lookups (make_shading_point skips them otherwise). True unless a plugin knows better.
    virtual bool reads_textures() const { return true; }
    /// A copy of this BSDF with its `terminator` parameter set to `t` (renderer/shading/
    /// terminator.h), for detail variants such as `--detail normal+chiang`; nullptr when the
    /// plugin has no such parameter.
    virtual std::shared_ptr<const BsdfPlugin> with_terminator(Terminator) const { return nullptr; }
    /// Whether shadow rays leave from the point lifted to the vertex normals' surface
    /// (`terminator_offset`, lift_to_vertex_normals) instead of the flat triangle's.
    virtual bool offsets_shadow_origin() const { return false; }
};

class HeightSource;

/// How true displacement builds its geometry (DetailPlugin::displacement; the tessellation
/// itself is renderer/scene/displace.cpp's).
struct DisplacementSpec {
    enum class Method { Tessellate, EmbreeGrid, EmbreeSubdiv };
    std::shared_ptr<const HeightSource> height;
    Method method = Method::Tessellate;
    bool adaptive = true;      ///< levels from the camera (and the height's texels), else `level`
    int level = 64;            ///< uniform: micro-edges along every base edge
    float edge_pixels = 1.0f;  ///< adaptive: target micro-edge length on screen
    int max_level = 2048;      ///< adaptive: cap per base edge
};

/// A detail technique: changes the shading point (uv, position, shading frame) before the BSDF.
/// Normal-map filtering under minification (normal_map `filtering`): how the spread of a map's
/// normals inside a lookup's footprint becomes roughness.
enum class NormalFiltering { None, Toksvig, Lean };

/// The names of NormalFiltering, in order: "none", "toksvig", "lean".
inline const std::vector<std::string>& normal_filtering_names() {
    static const std::vector<std::string> kNames = {"none", "toksvig", "lean"};
    return kNames;
}

class DetailPlugin : public Plugin {
  public:
    virtual void apply(ShadingPoint& sp) const = 0;
    /// The detail mode this plugin implements (docs/user-guide.md, "Detail modes"): "normal",
    /// "bump", ...
    virtual const char* mode() const = 0;
    /// The uv set whose MikkTSpace tangents the plugin reads, or -1 when it needs none.
    virtual int tangent_uv_set() const { return -1; }
    /// The same relief data turned into another detail mode's technique (e.g. a height used
    /// as a normal map for `--detail normal`), or nullptr when the plugin cannot.
    virtual std::shared_ptr<const DetailPlugin> as_mode(const std::string&) const {
        return nullptr;
    }
    /// The displacement to build into the geometry before rendering, or nullptr (all but
    /// `displacement`). Such a technique's apply() leaves the hit alone: the geometry carries
    /// the relief and its shading normals.
    virtual const DisplacementSpec* displacement() const { return nullptr; }
    /// True for techniques that move the shading point (parallax, POM): they run first in a
    /// detail stack, so that the maps after them are read at the moved uv.
    virtual bool moves_point() const { return false; }
    /// A copy that filters its normal map with `filtering` (`--detail normal+lean`), building
    /// what the filter reads in `textures`; nullptr for techniques without a normal texture.
    virtual std::shared_ptr<const DetailPlugin> with_filtering(NormalFiltering filtering,
                                                               TextureStore& textures) const {
        (void)filtering;
        (void)textures;
        return nullptr;
    }

    /// For techniques that set sp.shell (a height field under the surface). The fraction of
    /// light arriving along world direction `wi` (unit) that the height field lets through to
    /// the visible point (self-shadowing: 0 or 1 when hard, in between when soft), and in
    /// `exit` the point where that ray leaves the shell, from which scene rays start.
    virtual float shell_transmission(const ShadingPoint& sp, const vec3& wi, vec3& exit) const {
        exit = sp.p;
        (void)wi;
        return 1.0f;
    }
    /// A ray leaving the visible point along `wi` (unit): true when it meets the height field
    /// again, and then sp is moved to that hit (uv, p, normals, wo = -wi; the detail plugins
    /// after this one still have to run). Otherwise `exit` is where it leaves the shell.
    virtual bool shell_bounce(ShadingPoint& sp, const vec3& wi, vec3& exit) const {
        exit = sp.p;
        (void)wi;
        return false;
    }
};

/// A registered plugin: its declaration, its factory and where it came from.
struct PluginEntry {
    PluginInfo (*info)() = nullptr;
    std::function<std::shared_ptr<Plugin>(const Params&)> create;
    std::string origin;  ///< the plugin library's file, or "" for a plugin built into Relief
};

/// The registry of every plugin linked into the program or loaded from a plugin library
/// (renderer/shading/plugin_library.h), sorted by name.
class PluginRegistry {
  public:
    static PluginRegistry& instance();
    /// A built-in plugin (RELIEF_REGISTER_PLUGIN, at static initialisation).
    void add(PluginEntry entry);
    /// The plugins of one library, all or none: throws InputError naming `origin` when a
    /// name is already taken (by a built-in plugin or another library's), or is empty.
    void add_library(const std::string& origin, std::vector<PluginEntry> entries);
    /// nullptr when unknown.
    const PluginEntry* find(const std::string& name) const;
    std::vector<PluginInfo> list() const;
    std::vector<std::string> names(PluginKind kind) const;
    /// Where each plugin came from, by name: "" (built in) or its library's file.
    std::string origin(const std::string& name) const;

  private:
    std::map<std::string, PluginEntry> m_entries;
};

/// Creates a plugin instance of the given kind from JSON parameters. Problems (unknown plugin,
/// wrong kind, bad parameters, a ParamError thrown by the constructor) go to `problems` with
/// the location; returns nullptr then. With `uv_reads`, appends the uv set of every texture
/// parameter given a texture, so that the loader can check it against the meshes.
std::shared_ptr<Plugin> create_plugin(const std::string& name, PluginKind kind,
                                      const nlohmann::json& params, const std::string& file,
                                      const std::string& path, const std::string& base_dir,
                                      TextureStore& textures, ProblemList& problems,
                                      std::vector<UvRead>* uv_reads = nullptr);

namespace detail {
struct PluginRegistrar {
    explicit PluginRegistrar(PluginEntry entry) {
        PluginRegistry::instance().add(std::move(entry));
    }
};
}  // namespace detail

}  // namespace relief

/// Registers class T, which provides `static PluginInfo info()` and a constructor from Params.
/// (In a plugin library, plugin_sdk.h redefines it to register when the library is loaded.)
#define RELIEF_REGISTER_PLUGIN(T)                                                              \
    static const ::relief::detail::PluginRegistrar relief_registrar_##T(::relief::PluginEntry{ \
        &T::info,                                                                              \
        [](const ::relief::Params& p) {                                                        \
            return std::shared_ptr<::relief::Plugin>(std::make_shared<T>(p));                  \
        },                                                                                     \
        ""})
