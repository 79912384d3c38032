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

/// A triangle mesh already transformed to world space. Triangles whose node transform had a
/// negative determinant have been re-wound, so cross(p1 - p0, p2 - p0) is always the front side.
struct Mesh {
    std::string name;                    ///< "mesh name / primitive k" for messages
    std::vector<vec3> positions;         ///< world space
    std::vector<vec3> normals;           ///< world space, unit; empty = flat shading
    std::vector<vec4> tangents;          ///< world xyz + handedness w (w already includes
                                         ///< sign(det) of the node transform); may be empty
    std::vector<std::vector<vec2>> uvs;  ///< uvs[set][vertex], glTF convention (v down)
    std::vector<uint32_t> indices;       ///< 3 per triangle
    int material = 0;                    ///< index into Scene::materials
    size_t triangle_count() const { return indices.size() / 3; }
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
};

/// Pinhole perspective camera; looks down its local -Z with +Y up (glTF camera convention).
struct Camera {
    std::string name;
    mat4 camera_to_world{1.0f};
    float yfov = 0.8f;          ///< vertical field of view, radians
    float aspect_ratio = 0.0f;  ///< 0 = use the image's
    float znear = 1e-3f;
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

    /// Axis-aligned bounds of all mesh positions.
    void bounds(vec3& lo, vec3& hi) const;
    size_t triangle_count() const;
};

/// A camera that frames the whole scene from the front-above (used when a file has none).
Camera make_framing_camera(const Scene& scene, float aspect_ratio);

}  // namespace relief
