// renderer/shading/params.cpp: validation of plugin parameters against their schema.
#include "renderer/shading/params.h"

#include <filesystem>

#include "renderer/util/data_path.h"

namespace relief {

using nlohmann::json;

const char* param_type_name(ParamType type) {
    switch (type) {
        case ParamType::Bool:
            return "bool";
        case ParamType::Int:
            return "int";
        case ParamType::Float:
            return "float";
        case ParamType::String:
            return "string";
        case ParamType::Enum:
            return "enum";
        case ParamType::Rgb:
            return "color";
        case ParamType::Vec3:
            return "vec3";
        case ParamType::FloatTexture:
            return "float or texture";
        case ParamType::ColorTexture:
            return "color or texture";
    }
    return "?";
}

namespace {

std::string describe(const json& v) {
    std::string s = v.dump();
    if (s.size() > 60) s = s.substr(0, 57) + "...";
    return s;
}

std::string format_number(double x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", x);
    return buf;
}

/// Checks a finite number inside the spec's range; returns false after adding a problem.
bool check_number(const ParamSpec& spec, const json& v, const std::string& file,
                  const std::string& path, ProblemList& problems) {
    if (!v.is_number()) {
        problems.add(file, path, "expected a number, got " + describe(v));
        return false;
    }
    const double x = v.get<double>();
    if (!std::isfinite(x)) {
        problems.add(file, path, "must be finite, got " + describe(v));
        return false;
    }
    if (x < spec.min || x > spec.max) {
        problems.add(file, path,
                     "must be in [" + format_number(spec.min) + ", " + format_number(spec.max) +
                         "], got " + format_number(x));
        return false;
    }
    return true;
}

/// A colour: [r,g,b] (or [r,g,b,a] when allow_alpha), or a single number meaning grey.
bool check_color(const ParamSpec& spec, const json& v, bool allow_alpha, const std::string& file,
                 const std::string& path, ProblemList& problems) {
    if (v.is_number()) return check_number(spec, v, file, path, problems);
    const size_t max_size = allow_alpha ? 4 : 3;
    if (!v.is_array() || v.size() < 3 || v.size() > max_size) {
        problems.add(file, path,
                     std::string("expected ") +
                         (allow_alpha ? "[r, g, b] or [r, g, b, a]" : "[r, g, b]") + ", got " +
                         describe(v));
        return false;
    }
    bool ok = true;
    for (size_t i = 0; i < v.size(); ++i)
        ok = check_number(spec, v[i], file, join_path(path, i), problems) && ok;
    return ok;
}

vec4 to_vec4(const json& v) {
    if (v.is_number()) return vec4(vec3(v.get<float>()), 1.0f);
    vec4 out(1.0f);
    for (size_t i = 0; i < v.size() && i < 4; ++i) out[int(i)] = v[i].get<float>();
    return out;
}

Wrap parse_wrap(const std::string& s) {
    if (s == "mirror") return Wrap::Mirror;
    if (s == "clamp") return Wrap::Clamp;
    if (s == "black") return Wrap::Black;
    return Wrap::Repeat;
}

const std::vector<std::string> kWrapNames = {"repeat", "mirror", "clamp", "black"};
const std::vector<std::string> kTextureKeys = {
    "texture", "factor", "uv", "wrap", "wrap_s", "wrap_t", "channel", "colorspace", "transform"};

/// A texture object's "transform": {"offset": [u, v], "rotation": degrees, "scale": [u, v] or
/// a number}, each optional. False after reporting a problem.
bool parse_uv_transform(const json& v, const std::string& file, const std::string& path,
                        UvTransform& out, ProblemList& problems) {
    if (!v.is_object()) {
        problems.add(
            file, path,
            "expected {\"offset\": [u, v], \"rotation\": degrees, \"scale\": [u, v]}, got " +
                describe(v));
        return false;
    }
    bool ok = true;
    const auto pair = [&](const char* key, vec2 def) {
        if (!v.contains(key)) return def;
        const json& x = v[key];
        const bool number = x.is_number() && std::isfinite(x.get<double>());
        if (std::string(key) == "scale" && number) return vec2(x.get<float>());
        if (x.is_array() && x.size() == 2 && x[0].is_number() && x[1].is_number() &&
            std::isfinite(x[0].get<double>()) && std::isfinite(x[1].get<double>()))
            return vec2(x[0].get<float>(), x[1].get<float>());
        problems.add(file, join_path(path, key),
                     "expected [u, v] (two finite numbers), got " + describe(x));
        ok = false;
        return def;
    };
    const vec2 offset = pair("offset", vec2(0.0f));
    const vec2 scale = pair("scale", vec2(1.0f));
    float degrees = 0.0f;
    if (v.contains("rotation")) {
        const json& x = v["rotation"];
        if (x.is_number() && std::isfinite(x.get<double>()))
            degrees = x.get<float>();
        else {
            problems.add(file, join_path(path, "rotation"),
                         "expected an angle in degrees, got " + describe(x));
            ok = false;
        }
    }
    for (const auto& [key, value] : v.items())
        if (key != "offset" && key != "scale" && key != "rotation") {
            problems.add(file, join_path(path, key),
                         "unknown key; a texture transform takes offset, rotation, scale");
            ok = false;
        }
    if (ok && (scale.x == 0.0f || scale.y == 0.0f)) {
        problems.add(file, join_path(path, "scale"), "must not be 0 (it would collapse the uvs)");
        ok = false;
    }
    if (ok) out = UvTransform::from_offset_rotation_scale(offset, glm::radians(degrees), scale);
    return ok;
}

bool check_enum(const json& v, const std::vector<std::string>& values, const std::string& file,
                const std::string& path, ProblemList& problems) {
    if (!v.is_string()) {
        problems.add(file, path, "expected a string, got " + describe(v));
        return false;
    }
    for (const std::string& e : values)
        if (v.get<std::string>() == e) return true;
    problems.add(
        file, path,
        "unknown value \"" + v.get<std::string>() + "\"; expected one of " + join_names(values));
    return false;
}

/// Validates a texture object and registers its image; fills `out`.
bool parse_texture(const ParamSpec& spec, const json& v, const std::string& file,
                   const std::string& path, const std::string& base_dir, TextureStore& textures,
                   TextureParam& out, ProblemList& problems) {
    const bool is_color = spec.type == ParamType::ColorTexture;
    bool ok = true;
    for (const auto& [key, value] : v.items()) {
        if (std::find(kTextureKeys.begin(), kTextureKeys.end(), key) == kTextureKeys.end()) {
            problems.add(file, join_path(path, key),
                         "unknown key; a texture takes texture, factor, uv, wrap, wrap_s, wrap_t, "
                         "channel, colorspace, transform");
            ok = false;
        }
    }
    if (!v.contains("texture") || !v["texture"].is_string() ||
        v["texture"].get<std::string>().empty()) {
        problems.add(file, join_path(path, "texture"), "expected the image file name (a string)");
        return false;
    }
    if (v.contains("factor")) {
        if (is_color
                ? check_color(spec, v["factor"], true, file, join_path(path, "factor"), problems)
                : check_number(spec, v["factor"], file, join_path(path, "factor"), problems))
            out.factor = is_color ? to_vec4(v["factor"]) : vec4(v["factor"].get<float>());
        else
            ok = false;
    } else {
        out.factor = vec4(1.0f);
    }
    auto get_int = [&](const char* key, int lo, int hi, int def) {
        if (!v.contains(key)) return def;
        const json& x = v[key];
        if (!x.is_number_integer() || x.get<long long>() < lo || x.get<long long>() > hi) {
            problems.add(file, join_path(path, key),
                         "expected an integer in [" + std::to_string(lo) + ", " +
                             std::to_string(hi) + "], got " + describe(x));
            ok = false;
            return def;
        }
        return x.get<int>();
    };
    out.uv_set = get_int("uv", 0, kMaxUvSets - 1, 0);
    out.channel = get_int("channel", 0, 3, 0);
    if (v.contains("transform") &&
        !parse_uv_transform(v["transform"], file, join_path(path, "transform"), out.transform,
                            problems))
        ok = false;
    TextureDesc desc;
    for (const char* key : {"wrap", "wrap_s", "wrap_t"}) {
        if (!v.contains(key)) continue;
        if (!check_enum(v[key], kWrapNames, file, join_path(path, key), problems)) {
            ok = false;
            continue;
        }
        const Wrap w = parse_wrap(v[key].get<std::string>());
        if (std::string(key) != "wrap_t") desc.wrap_s = w;
        if (std::string(key) != "wrap_s") desc.wrap_t = w;
    }
    desc.srgb = spec.srgb;
    if (v.contains("colorspace")) {
        if (check_enum(v["colorspace"], {"srgb", "linear"}, file, join_path(path, "colorspace"),
                       problems))
            desc.srgb = v["colorspace"].get<std::string>() == "srgb";
        else
            ok = false;
    }
    if (!ok) return false;
    std::filesystem::path p;
    try {
        p = expand_data_path(v["texture"].get<std::string>());
    } catch (const InputError& e) {
        problems.add(file, join_path(path, "texture"), e.what());
        return false;
    }
    if (p.is_relative() && !base_dir.empty()) p = std::filesystem::path(base_dir) / p;
    desc.path = p.lexically_normal().string();
    try {
        out.texture = textures.add(desc);
        out.srgb = desc.srgb;
    } catch (const InputError& e) {
        problems.add(file, join_path(path, "texture"), e.what());
        return false;
    }
    return true;
}

/// True when a bare string texture parameter names an existing file (relative to base_dir).
bool bare_texture_exists(const json& v, const std::string& base_dir) {
    std::filesystem::path p;
    try {
        p = expand_data_path(v.get<std::string>());
    } catch (const InputError&) {
        return false;
    }
    if (p.empty()) return false;
    if (p.is_relative() && !base_dir.empty()) p = std::filesystem::path(base_dir) / p;
    std::error_code ec;
    return std::filesystem::is_regular_file(p, ec);
}

}  // namespace

Params::Params(const PluginInfo& info, const json& values, const std::string& file,
               const std::string& path, const std::string& base_dir, TextureStore& textures,
               ProblemList& problems)
    : m_info(info), m_values(json::object()), m_given(json::object()), m_textures_store(&textures) {
    if (!values.is_object() && !values.is_null()) {
        problems.add(file, path, "expected an object of parameters, got " + describe(values));
        return;
    }
    for (const ParamSpec& spec : info.params) m_values[spec.name] = spec.default_value;
    if (values.is_object()) {
        for (const auto& [key, v] : values.items()) {
            if (key == "type") continue;
            const std::string p = join_path(path, key);
            const std::string& name = key;  // clang 14 cannot capture a structured binding
            const auto it = std::find_if(info.params.begin(), info.params.end(),
                                         [&](const ParamSpec& s) { return s.name == name; });
            if (it == info.params.end()) {
                std::vector<std::string> names;
                for (const ParamSpec& s : info.params) names.push_back(s.name);
                problems.add(file, p,
                             "unknown parameter of " + info.name + "; it takes " +
                                 (names.empty() ? "no parameters" : join_names(names)));
                continue;
            }
            const ParamSpec& spec = *it;
            bool ok = false;
            switch (spec.type) {
                case ParamType::Bool:
                    ok = v.is_boolean();
                    if (!ok) problems.add(file, p, "expected true or false, got " + describe(v));
                    break;
                case ParamType::Int:
                    ok = v.is_number_integer();
                    if (!ok) problems.add(file, p, "expected an integer, got " + describe(v));
                    ok = ok && check_number(spec, v, file, p, problems);
                    break;
                case ParamType::Float:
                    ok = check_number(spec, v, file, p, problems);
                    break;
                case ParamType::String:
                    ok = v.is_string();
                    if (!ok) problems.add(file, p, "expected a string, got " + describe(v));
                    break;
                case ParamType::Enum:
                    ok = check_enum(v, spec.enum_values, file, p, problems);
                    break;
                case ParamType::Rgb:
                    ok = check_color(spec, v, false, file, p, problems);
                    break;
                case ParamType::Vec3:
                    ok = v.is_array() && v.size() == 3;
                    if (!ok) problems.add(file, p, "expected [x, y, z], got " + describe(v));
                    for (size_t i = 0; ok && i < 3; ++i)
                        ok = check_number(spec, v[i], file, join_path(p, i), problems);
                    break;
                case ParamType::FloatTexture:
                case ParamType::ColorTexture: {
                    if (v.is_string() && !bare_texture_exists(v, base_dir)) {
                        // Most likely a mistyped value rather than a missing image.
                        problems.add(
                            file, p,
                            std::string("expected ") +
                                (spec.type == ParamType::FloatTexture ? "a number" : "a colour") +
                                " or a texture, got " + describe(v) +
                                ", which names no image file");
                        ok = false;
                    } else if (v.is_object() || v.is_string()) {
                        // A bare file name is short for {"texture": name}.
                        const json object = v.is_string() ? json{{"texture", v}} : v;
                        TextureParam tp;
                        ok = parse_texture(spec, object, file, p, base_dir, textures, tp, problems);
                        if (ok) m_textures.emplace_back(spec.name, tp);
                        ok = false;  // stored in m_textures, not in m_values
                    } else if (spec.type == ParamType::FloatTexture) {
                        ok = check_number(spec, v, file, p, problems);
                    } else {
                        ok = check_color(spec, v, true, file, p, problems);
                    }
                    m_given[spec.name] = true;
                    break;
                }
            }
            if (ok) {
                m_values[spec.name] = v;
                m_given[spec.name] = true;
            }
        }
    }
    for (const ParamSpec& spec : info.params) {
        if (m_values[spec.name].is_null() && !has(spec.name))
            problems.add(file, join_path(path, spec.name), "required parameter is missing");
    }
}

const ParamSpec& Params::spec(const std::string& name) const {
    for (const ParamSpec& s : m_info.params)
        if (s.name == name) return s;
    throw std::logic_error("plugin " + m_info.name + " reads undeclared parameter " + name);
}

const json& Params::value(const std::string& name) const {
    spec(name);
    return m_values.at(name);
}

bool Params::has(const std::string& name) const { return m_given.contains(name); }
bool Params::get_bool(const std::string& name) const { return value(name).get<bool>(); }
int Params::get_int(const std::string& name) const { return value(name).get<int>(); }
float Params::get_float(const std::string& name) const { return value(name).get<float>(); }
std::string Params::get_string(const std::string& name) const {
    return value(name).get<std::string>();
}
Color Params::get_color(const std::string& name) const { return vec3(to_vec4(value(name))); }
vec3 Params::get_vec3(const std::string& name) const {
    const json& v = value(name);
    return vec3(v[0].get<float>(), v[1].get<float>(), v[2].get<float>());
}

UvTransform UvTransform::from_offset_rotation_scale(vec2 offset, float radians, vec2 scale) {
    UvTransform t;
    const float c = std::cos(radians), s = std::sin(radians);
    // glm is column-major: linear[column][row]. R = [[c, s], [-s, c]] (rows), times diag(scale).
    t.linear = mat2(vec2(c * scale.x, -s * scale.x), vec2(s * scale.y, c * scale.y));
    t.offset = offset;
    t.identity = offset == vec2(0.0f) && radians == 0.0f && scale == vec2(1.0f);
    return t;
}

TextureParam Params::get_texture(const std::string& name) const {
    const ParamSpec& s = spec(name);
    for (const auto& [n, tp] : m_textures)
        if (n == name) return tp;
    TextureParam tp;
    const json& v = m_values.at(name);
    tp.factor = s.type == ParamType::ColorTexture ? to_vec4(v) : vec4(v.get<float>());
    return tp;
}

}  // namespace relief
