// renderer/shading/shading_point.h: everything known about a ray-surface hit, in world space.
#pragma once

#include "renderer/math/math.h"
#include "renderer/scene/scene.h"

namespace relief {

class TextureStore;
class DetailPlugin;

/// Solves the 2x2 least-squares system dp = dpdu * du + dpdv * dv for (du, dv): the uv step of a
/// position step dp along the surface (zero when dp/du and dp/dv are degenerate).
inline vec2 solve_uv_differential(const vec3& dpdu, const vec3& dpdv, const vec3& dp) {
    const float a00 = glm::dot(dpdu, dpdu), a01 = glm::dot(dpdu, dpdv), a11 = glm::dot(dpdv, dpdv);
    const float det = a00 * a11 - a01 * a01;
    if (!(std::abs(det) > 1e-20f)) return vec2(0.0f);
    const float b0 = glm::dot(dpdu, dp), b1 = glm::dot(dpdv, dp);
    const vec2 r((a11 * b0 - a01 * b1) / det, (a00 * b1 - a01 * b0) / det);
    return glm::clamp(r, vec2(-1e8f), vec2(1e8f));
}

/// The relief shell of a parallax-family hit (materials/detail/parallax.cpp): the base hit as
/// it was before the technique moved it, so that rays leaving the visible point can march the
/// same height field (self-shadowing, inter-reflection) and then leave the shell cleanly.
/// Shell coordinates q = (du, dv, offset) place a point at p + du dP/du + dv dP/dv + offset n.
struct ReliefShell {
    const DetailPlugin* technique = nullptr;  ///< null: no shell, rays leave from sp.p
    vec3 p{0.0f};                             ///< the base hit on the triangle
    vec3 n{0.0f};                             ///< unit shell normal (smooth normal before detail)
    vec3 n_triangle{0.0f};     ///< the triangle's geometric normal on the viewer's side
    vec2 uv[kMaxUvSets] = {};  ///< uvs of the base hit
    vec3 q{0.0f};              ///< the visible point, in shell coordinates
};

/// The hit being shaded. Built by the integrator from the Embree hit (interpolated vertex
/// attributes, uv derivatives from ray differentials), then changed by the detail stack
/// (parallax/POM move uv and p; normal/bump maps change n_shading), then read by the BSDF.
struct ShadingPoint {
    vec3 p{0.0f};                 ///< world position
    vec3 wo{0.0f};                ///< unit direction towards the viewer
    vec3 n_geometric{0.0f};       ///< unit true normal, on the side of wo for double-sided hits
    vec3 n_smooth{0.0f};          ///< interpolated vertex normal, unnormalised (MikkTSpace rule),
                                  ///< flipped like n_geometric; equals n_geometric when flat
    vec4 tangent{0.0f};           ///< world tangent: object_to_world * t_object, w including
                                  ///< the transform's handedness; w == 0 without tangents
    vec3 n_object{0.0f};          ///< interpolated object-space vertex normal, unnormalised,
                                  ///< never flipped (the geometric one on flat meshes)
    vec4 t_object{0.0f};          ///< interpolated object-space tangent xyz, unnormalised, and
                                  ///< the triangle's w from the file; w == 0 without tangents
    vec3 dpdu{0.0f}, dpdv{0.0f};  ///< of uv set 0
    vec3 dpdx{0.0f}, dpdy{0.0f};  ///< position differentials per footprint step
    float pixel_width = 0.0f;     ///< a whole pixel's width at the hit, across the ray (the
                                  ///< camera ray's spread times its length); 0 without
                                  ///< differentials
    vec2 uv[kMaxUvSets] = {};
    vec2 duv_dx[kMaxUvSets] = {};  ///< zero = point-sampled lookups
    vec2 duv_dy[kMaxUvSets] = {};
    int uv_count = 0;
    vec4 vertex_color{1.0f};       ///< the mesh's interpolated vertex colour (glTF COLOR_0)
    vec3 n_shading{0.0f};          ///< unit shading normal after detail and the normal policy
    vec3 n_detail{0.0f};           ///< the same before the policy: the `normal` layer
    float normal_variance = 0.0f;  ///< normal-map filtering: slope variance per axis of the
                                   ///< mapped normals inside the lookup's footprint; BSDFs
                                   ///< with a GGX layer widen alpha^2 by twice it
    vec3 facet_normal{0, 0, 1};    ///< NormalPolicy::Microfacet: the mapped normal in `frame`,
                                   ///< whose z is then the unperturbed normal; else +z
    Frame frame;                   ///< orthonormal BSDF frame around n_shading (built after detail)
    bool back_face = false;        ///< the ray hit the back of the triangle
    bool flipped = false;          ///< back face of a double-sided material: normals reversed
    float depth_offset = 0.0f;     ///< parallax/POM: distance along the ray from the base hit to
                                   ///< the visible point (negative when it lies in front)
    bool discarded = false;        ///< parallax `uv_border: discard`: no surface here, the ray
                                   ///< continues past the triangle
    ReliefShell shell;
    const Mesh* mesh = nullptr;
    const Material* material = nullptr;
    uint32_t prim = 0;
    vec2 barycentric{0.0f};
    const TextureStore* textures = nullptr;

    /// World-space unit normal of an object-space direction (e.g. a normal-mapped normal
    /// built in the object-space tangent frame), reversed on flipped (back-face) hits.
    vec3 object_normal_to_world(const vec3& n) const {
        const vec3 w = mesh->normal_to_world * n;
        const float len = glm::length(w);  // the same normalisation as make_shading_point
        return flipped ? -(w / len) : w / len;
    }

    /// Texture coordinate of the given set (set 0 when the set is missing).
    vec2 uv_of(int set) const { return uv[set < uv_count ? set : 0]; }

    /// Rebuilds `frame` from n_shading, with x along the tangent when there is one.
    void build_frame() {
        const vec3 t = tangent.w != 0.0f ? vec3(tangent) : dpdu;
        frame = Frame::from_zx(n_shading, t);
    }
};

}  // namespace relief
