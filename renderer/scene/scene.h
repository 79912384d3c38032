// renderer/scene/scene.h: the Scene, plain data produced by the loaders and consumed by the
// accelerator and the integrators. World space: right-handed, +Y up, metres (as glTF).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "renderer/math/math.h"
#include "renderer/shading/texture.h"

namespace relief {

class BsdfPlugin;
class DetailPlugin;

/// A triangle mesh. Positions are in world space; triangles whose node transform had a
/// negative determinant have been re-wound, so cross(p1 - p0, p2 - p0) is always the front side.
/// Normals and tangents stay in the object space of the file (the space the normal map was
/// baked in): the tangent frame is built there per hit and only the final normal goes to world
/// space through `normal_to_world` (docs/normal-mapping.md), which keeps mirrored and non-uniformly
/// scaled instances exact.
class HeightSource;

/// A mesh that Embree itself displaces (`embree_subdiv`): subdivision geometry over the base
/// triangles, pinned (PIN_ALL: the base stays a triangle mesh), with the displacement callback
/// moving Embree's tessellation by the height at the face-varying uv along the interpolated
/// welded normals (renderer/accel/accel.cpp). Built by renderer/scene/displace.cpp.
///
/// Embree calls back once per patch, so a point on a uv seam would get each side's own height
/// and the surface would open there. height_at() closes it as `tessellate` does: a point on a
/// base edge takes the mean of the height over every triangle sharing that edge, at the same
/// place along it, and a corner the mean over every triangle sharing the corner.
struct SubdivDisplacement {
    std::shared_ptr<const HeightSource> height;
    std::vector<uint32_t> welded;      ///< per index: the vertex of the same position (topology 0)
    std::vector<vec3> welded_normals;  ///< per vertex, at welded ids: unit world smooth normal
    std::vector<float> edge_levels;    ///< per face edge (3 per triangle), equal on shared edges
    std::vector<vec2> uvs;             ///< the height's uv set, per vertex (topology 1: indices)

    /// One triangle's uvs at the ends of a shared base edge, its welded ends a < b.
    struct EdgeSide {
        vec2 uv_a, uv_b;
    };
    std::vector<vec3> corners;  ///< per triangle: its three corner positions
    std::vector<float>
        on_edge_tolerance;              ///< per triangle: barycentric under which P is on an edge
    std::vector<uint32_t> edge_first;   ///< per face edge: its welded edge's first entry in `sides`
    std::vector<uint32_t> edge_count;   ///< per face edge: how many triangles share it
    std::vector<EdgeSide> sides;        ///< per welded edge, in triangle order
    std::vector<float> corner_heights;  ///< per welded vertex: mean height over its triangles

    /// The height h at point p of base triangle `tri` (Embree's undisplaced, pinned position)
    /// whose face-varying uv is `uv`: h(uv) inside, the shared means on edges and corners.
    float height_at(uint32_t tri, const vec3& p, vec2 uv) const;
};

struct Mesh {
    std::string name;                    ///< "mesh name / primitive k" for messages
    std::vector<vec3> positions;         ///< world space
    std::vector<vec3> normals;           ///< object space, unit; empty = flat shading
    std::vector<vec4> tangents;          ///< object space xyz (as supplied or generated) + w = +-1,
                                         ///< the file's handedness (glTF TANGENT); may be empty
    std::vector<std::vector<vec2>> uvs;  ///< uvs[set][vertex], glTF convention (v down)
    std::vector<vec4> colors;            ///< linear RGBA per vertex (glTF COLOR_0); empty = white
    std::vector<uint32_t> indices;       ///< 3 per triangle
    int material = 0;                    ///< index into Scene::materials
    mat3 object_to_world{1.0f};          ///< linear part of the node transform (tangents)
    mat3 normal_to_world{1.0f};          ///< its inverse transpose (normals)
    float handedness = 1.0f;             ///< sign of the transform's determinant
    /// A displaced mesh built as Embree grids (renderer/scene/displace.cpp, `embree_grid`): one
    /// grid of width x height vertices per entry, rows of `width` consecutive vertices from
    /// first_vertex, and no index buffer: triangle(prim) numbers its cells' triangles as Embree
    /// intersects them, ((i,j), (i+1,j), (i,j+1)) and ((i+1,j+1), (i,j+1), (i+1,j)), from
    /// first_triangle on, row by row. Empty = a plain triangle mesh.
    struct Grid {
        uint32_t first_vertex = 0;
        uint32_t width = 0, height = 0;
        uint32_t first_triangle = 0;
    };
    std::vector<Grid> grids;
    bool displaced = false;  ///< built by displacement, or a high-poly ground truth (bake,
                             ///< compare's mesh reference): must be traced watertight
    bool padded = false;     ///< the last vertex only pads the arrays (Embree shares `positions`)
    std::shared_ptr<const SubdivDisplacement> subdiv;  ///< displaced by Embree, or null
    bool tangents_generated = false;  ///< by MikkTSpace at load (glTF: TANGENT missing)
    int tangent_uv_set = 0;           ///< the uv set the tangents follow

    size_t triangle_count() const {
        if (grids.empty()) return indices.size() / 3;
        const Grid& g = grids.back();
        return g.first_triangle + 2 * size_t(g.width - 1) * size_t(g.height - 1);
    }
    /// The vertex indices of triangle `prim` (from `indices`, or from the grids).
    glm::uvec3 triangle(size_t prim) const {
        if (grids.empty())
            return glm::uvec3(indices[3 * prim], indices[3 * prim + 1], indices[3 * prim + 2]);
        return grid_triangle(prim);
    }
    glm::uvec3 grid_triangle(size_t prim) const;
    /// World-space unit normal of vertex i (requires normals).
    vec3 world_normal(size_t i) const { return glm::normalize(normal_to_world * normals[i]); }
    /// World-space unit tangent of vertex i with w including the transform's handedness, so
    /// that w * cross(world_normal, xyz) is the world bitangent.
    vec4 world_tangent(size_t i) const {
        return vec4(glm::normalize(object_to_world * vec3(tangents[i])),
                    tangents[i].w * handedness);
    }
};

enum class AlphaMode { Opaque, Mask, Blend };

/// A material: one BSDF plugin instance plus its detail stack (applied in order).
struct Material {
    std::string name;
    std::shared_ptr<const BsdfPlugin> bsdf;
    std::vector<std::shared_ptr<const DetailPlugin>> detail;
    bool double_sided = false;
    AlphaMode alpha_mode = AlphaMode::Opaque;
    float alpha_cutoff = 0.5f;
    /// The uv sets its plugins' textures read, with the parameters' JSON paths (scene-file
    /// materials; a glTF file's own are checked by its validator): a mesh given the material
    /// must have each of them.
    std::vector<UvRead> uv_reads;
};

/// Pinhole perspective camera; looks down its local -Z with +Y up (glTF camera convention).
struct Camera {
    std::string name;
    mat4 camera_to_world{1.0f};
    float yfov = 0.8f;          ///< vertical field of view, radians
    float aspect_ratio = 0.0f;  ///< 0 = use the image's
    float znear = 1e-3f;
    /// Distance along the view axis to what the camera looks at (a scene file's look_at);
    /// 0 = unknown. `relief compare` orbits that point.
    float focus_distance = 0.0f;
    /// Made by make_framing_camera for a scene without cameras: select_camera makes it again
    /// for the image's final aspect ratio (--width and --height come after loading).
    bool framing = false;
};

enum class LightType { Directional, Point, Spot, Rect, Environment };

/// A light source. Units follow KHR_lights_punctual: directional in lux (W/m^2 here),
/// point and spot in candela (W/sr). Rect area lights give radiance; environments radiance.
struct Light {
    LightType type = LightType::Point;
    std::string name;
    Color color{1.0f};
    float intensity = 1.0f;
    vec3 position{0.0f};                    ///< point, spot, rect centre
    vec3 direction{0.0f, -1.0f, 0.0f};      ///< direction light travels (directional, spot axis)
    float angular_diameter = 0.0f;          ///< directional (sun): radians; 0 = delta
    float inner_cone = 0.0f;                ///< spot: radians
    float outer_cone = kPi / 4.0f;          ///< spot: radians
    float range = 0.0f;                     ///< KHR range; 0 = infinite
    vec3 edge_u{1, 0, 0}, edge_v{0, 0, 1};  ///< rect: full edge vectors; emits along cross(u,v)
    bool two_sided = false;                 ///< rect
    TextureId env_map = kNoTexture;         ///< environment: lat-long map, else constant
    mat3 env_rotation{1.0f};                ///< environment: world -> map frame
};

enum class IntegratorKind { Path, Raster, Aov };
enum class FilterKind { Box, Gaussian };

/// What happens at a hit whose shading normal (interpolated or perturbed by detail) faces away
/// from the viewer, or reflects it below the surface, while the geometry faces it
/// (docs/normal-mapping.md, "Geometric-normal consistency"):
///  - Leave: keep it; the BSDF is then zero for wo and the path ends (black fringes);
///  - Flip: mirror the perturbed normal about the unperturbed one (Mitsuba 3's
///    flip_invalid_normals), falling back to the geometric normal if that is invalid too;
///  - Bend: Cycles' fix (Blender 3.4, ensure_valid_reflection): rotate the normal towards the
///    geometric one, in the plane of the two, just enough that the mirror reflection of wo rises
///    min(0.9 cos(wo, Ng), 0.01) above the geometric surface;
///  - Microfacet: no shading normal at all: the mapped normal becomes a facet of a microsurface
///    around the unperturbed normal (Schüssler et al. 2017, renderer/shading/microfacet_normal.h),
///    energy conserving and reciprocal.
enum class NormalPolicy { Leave, Flip, Bend, Microfacet };
const char* normal_policy_name(NormalPolicy policy);
/// Every policy's name, in the order of the enum.
const std::vector<std::string>& normal_policy_names();
/// "leave", "flip", "bend" or "microfacet"; false for anything else.
bool parse_normal_policy(const std::string& name, NormalPolicy& policy);

/// How texture lookups are filtered (docs/normal-mapping.md, "Texture footprints"):
///  - Footprint: over the ray-differential footprint of each camera sample, which is
///    footprint_scale(spp) of a pixel (so that the converged image is not blurred by a whole
///    pixel's footprint on top of the pixel filter), MIP-mapped, bilinear within a level;
///  - Point: at the point itself, bilinear on the finest level (no MIP; Cycles' "Linear"), and
///    bump's finite differences at their smallest step.
enum class TextureFilter { Footprint, Point };
/// "footprint" or "point".
const char* texture_filter_name(TextureFilter filter);
/// Every filter's name, in the order of the enum.
const std::vector<std::string>& texture_filter_names();
/// False for anything but a name of texture_filter_names().
bool parse_texture_filter(const std::string& name, TextureFilter& filter);
/// What camera rays that miss the scene show, and the beauty layer's alpha:
///  - Env: the environment (A is the coverage of geometry: the sky is light without coverage,
///    which premultiplied RGBA composites additively, as EXR defines it);
///  - Black: nothing (RGB 0 where nothing is hit; A = 1, an opaque image on black);
///  - Transparent: nothing (RGB 0, A the coverage: premultiplied RGBA for compositing).
/// The environment lights the scene in all three.
enum class Background { Env, Black, Transparent };
/// "env", "black" or "transparent".
const char* background_name(Background background);
const std::vector<std::string>& background_names();
/// False for anything but a name of background_names().
bool parse_background(const std::string& name, Background& background);
/// The width of a camera sample's texture footprint, in pixels: max(1/8, 1/sqrt(spp)) for
/// Footprint (pbrt-v4's rule: spp samples share a pixel's area, 1/spp each, so each sample
/// prefilters 1/sqrt(spp) of its width; the floor keeps MIP filtering of what one pixel sees
/// at the eighth of a pixel, below the pixel filter's own reach), 0 for Point.
float footprint_scale(TextureFilter filter, int spp);

/// Render settings, from the scene file and overridden by the command line.
struct RenderSettings {
    int width = 640;
    int height = 480;
    int spp = 16;
    uint32_t seed = 0;
    int max_depth = 8;  ///< path vertices after the camera
    int rr_depth = 3;   ///< Russian roulette starts after this many bounces
    IntegratorKind integrator = IntegratorKind::Path;
    FilterKind filter = FilterKind::Gaussian;
    float filter_radius = 1.5f;  ///< pixels; Gaussian sigma = radius / 3
    bool sobol = true;           ///< low-discrepancy sampler; false = independent
    float exposure = 0.0f;       ///< stops, PNG preview only
    bool half_float = true;      ///< EXR pixel type
    std::string detail = "";     ///< --detail override ("" = as authored)
    std::string camera = "";     ///< camera name or index ("" = first)
    NormalPolicy normal_policy = NormalPolicy::Bend;  ///< chosen by measurement, see docs
    TextureFilter texture_filter = TextureFilter::Footprint;
    Background background = Background::Env;
};

/// The geometry that stands for some of a scene's meshes in `relief compare`'s reference
/// render: the high-poly mesh their maps were baked from (an object's `reference`, or
/// `--reference-mesh`). Its meshes are in world space and use a copy of the replaced meshes'
/// material without its detail (renderer/scene/mesh_reference.h).
struct MeshReference {
    std::string source;              ///< the file, for messages and reports
    std::vector<uint32_t> replaces;  ///< indices into Scene::meshes
    std::vector<Mesh> meshes;
};

/// Everything a render needs, as plain data.
struct Scene {
    std::string source;  ///< the file it came from
    std::vector<Mesh> meshes;
    std::vector<Material> materials;
    std::vector<Camera> cameras;
    std::vector<Light> lights;
    std::shared_ptr<TextureStore> textures;
    RenderSettings settings;
    std::vector<MeshReference> mesh_references;  ///< for compare's reference only
    /// Every file the scene was read from: scene files, glTF files, their buffers and images,
    /// texture images. Outputs are checked against them (an output never replaces an input).
    std::vector<std::string> inputs;

    /// Axis-aligned bounds of all mesh positions.
    void bounds(vec3& lo, vec3& hi) const;
    size_t triangle_count() const;
};

/// A camera that frames the whole scene from the front-above (used when a file has none).
Camera make_framing_camera(const Scene& scene, float aspect_ratio);

}  // namespace relief
