// renderer/shading/texture_param.h: evaluating a texture-or-constant plugin parameter at a hit.
#pragma once

#include "renderer/shading/params.h"
#include "renderer/shading/shading_point.h"
#include "renderer/shading/texture.h"

namespace relief {

/// RGBA value of a ColorTexture parameter: factor * texture(T(uv)), T the parameter's uv
/// transform, or the factor alone when the
/// parameter has no texture (or the shading point has no texture store). The lookup uses the
/// parameter's uv set and that set's ray-differential footprint. (The loaders refuse a set the
/// mesh lacks: a scene file's materials in load_scene, a glTF file's in its validator. Set 0
/// here only keeps a mesh made otherwise from reading past its sets.)
inline vec4 eval_texture(const TextureParam& param, const ShadingPoint& sp) {
    if (!param.has_texture() || sp.textures == nullptr) return param.factor;
    const int set = param.uv_set < sp.uv_count ? param.uv_set : 0;
    const UvTransform& t = param.transform;
    return param.factor * sp.textures->sample(param.texture, t.apply(sp.uv[set]),
                                              t.apply_vector(sp.duv_dx[set]),
                                              t.apply_vector(sp.duv_dy[set]));
}

/// Scalar value of a FloatTexture parameter: factor.x * texture(uv)[channel], or factor.x
/// alone when there is no texture (glTF: roughness in G = channel 1, metallic in B = 2).
inline float eval_float_texture(const TextureParam& param, const ShadingPoint& sp) {
    if (!param.has_texture() || sp.textures == nullptr) return param.factor.x;
    const int set = param.uv_set < sp.uv_count ? param.uv_set : 0;
    const UvTransform& t = param.transform;
    const vec4 texel =
        sp.textures->sample(param.texture, t.apply(sp.uv[set]), t.apply_vector(sp.duv_dx[set]),
                            t.apply_vector(sp.duv_dy[set]));
    return param.factor.x * texel[std::clamp(param.channel, 0, 3)];
}

}  // namespace relief
