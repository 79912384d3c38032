// renderer/shading/params.h: plugin parameter schemas and validated parameter values.
//
// The schema is the single source of truth for parsing, defaults, ranges, `relief plugins`
// and docs/plugins.md. Params validates a JSON object against a schema, reporting every
// problem with its JSON path, and then answers typed queries.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "renderer/math/math.h"
#include "renderer/shading/texture.h"
#include "renderer/util/error.h"

namespace relief {

enum class ParamType {
    Bool,
    Int,
    Float,
    String,
    Enum,          ///< a string from ParamSpec::enum_values
    Rgb,           ///< [r, g, b], linear colour
    Vec3,          ///< [x, y, z]
    FloatTexture,  ///< number, or {"texture": file, ...} (see docs/scene-format.md)
    ColorTexture,  ///< [r, g, b] (or [r, g, b, a]), or {"texture": file, "factor": [...], ...}
};
const char* param_type_name(ParamType type);

/// One declared parameter.
struct ParamSpec {
    std::string name;
    ParamType type = ParamType::Float;
    nlohmann::json default_value;  ///< null = required
    double min = -1e300;           ///< inclusive range for Int/Float (and texture factors)
    double max = 1e300;
    std::vector<std::string> enum_values;
    std::string doc;
    bool srgb = false;  ///< textures of this parameter default to "colorspace": "srgb"
};

enum class PluginKind { Bsdf, Detail };

/// What a detail plugin needs from geometry preparation.
struct DetailNeeds {
    bool tangents = false;
    bool height = false;
    bool geometry = false;  ///< displacement: the mesh must be tessellated and displaced
};

/// Name, summary and schema of a plugin.
struct PluginInfo {
    std::string name;
    PluginKind kind = PluginKind::Bsdf;
    std::string summary;
    std::vector<ParamSpec> params;
    DetailNeeds needs;
    std::string detail_mode;  ///< detail plugins: the `--detail` modes they implement, separated
                              ///< by spaces ("parallax pom": by their `method`)
    /// Detail plugins: a Float parameter at whose value 0 the technique leaves every shading
    /// point as it is (a strength, a depth), for `relief plugins --check`; "" when none does.
    std::string identity_param;
};

/// Appends a parameter to a plugin's schema (the common case: no sRGB default).
inline void declare_param(PluginInfo& info, std::string name, ParamType type,
                          nlohmann::json default_value, double min, double max, std::string doc,
                          std::vector<std::string> enum_values = {}) {
    ParamSpec p;
    p.name = std::move(name);
    p.type = type;
    p.default_value = std::move(default_value);
    p.min = min;
    p.max = max;
    p.doc = std::move(doc);
    p.enum_values = std::move(enum_values);
    info.params.push_back(std::move(p));
}

/// An affine map of texture coordinates, uv' = linear uv + offset (KHR_texture_transform's
/// offset, rotation and scale; a texture object's "transform").
struct UvTransform {
    mat2 linear{1.0f};
    vec2 offset{0.0f};
    bool identity = true;
    vec2 apply(vec2 uv) const { return identity ? uv : linear * uv + offset; }
    /// A uv difference (a ray-differential footprint) mapped by the linear part.
    vec2 apply_vector(vec2 d) const { return identity ? d : linear * d; }
    /// glTF's T * R * S: scale, then rotate by `radians` (counter-clockwise in uv, that is
    /// u' = cos u + sin v, v' = -sin u + cos v with v pointing down the image, as the
    /// extension's example maps the unit square onto the image's lower-left quadrant), then
    /// offset.
    static UvTransform from_offset_rotation_scale(vec2 offset, float radians, vec2 scale);
};

/// A texture-or-constant parameter: value = factor * texture(uv) (texture optional).
struct TextureParam {
    vec4 factor{1.0f};
    TextureId texture = kNoTexture;
    int uv_set = 0;
    int channel = 0;    ///< FloatTexture: which channel of the image (glTF: roughness G, metal B)
    bool srgb = false;  ///< the texture is sRGB-decoded
    UvTransform transform;  ///< applied to the uv set before the lookup
    bool has_texture() const { return texture != kNoTexture; }
};

/// Validated parameters of one plugin instance.
class Params {
  public:
    /// Validates `values` against `info`: unknown keys, wrong types, out-of-range values and
    /// missing required ones are added to `problems` (with `file` and `path`). Textures are
    /// registered in `textures`, relative paths resolved against `base_dir`.
    Params(const PluginInfo& info, const nlohmann::json& values, const std::string& file,
           const std::string& path, const std::string& base_dir, TextureStore& textures,
           ProblemList& problems);

    bool get_bool(const std::string& name) const;
    int get_int(const std::string& name) const;
    float get_float(const std::string& name) const;
    std::string get_string(const std::string& name) const;
    Color get_color(const std::string& name) const;
    vec3 get_vec3(const std::string& name) const;
    TextureParam get_texture(const std::string& name) const;
    /// True when the user gave the parameter (not the default).
    bool has(const std::string& name) const;

    const PluginInfo& info() const { return m_info; }
    /// The store textures are registered in (plugins that compute images add them here).
    TextureStore& textures() const { return *m_textures_store; }

  private:
    const ParamSpec& spec(const std::string& name) const;
    const nlohmann::json& value(const std::string& name) const;

    PluginInfo m_info;
    nlohmann::json m_values;  ///< user values merged over defaults
    nlohmann::json m_given;
    std::vector<std::pair<std::string, TextureParam>> m_textures;
    TextureStore* m_textures_store = nullptr;
};

}  // namespace relief
