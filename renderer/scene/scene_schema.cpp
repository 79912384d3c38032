// renderer/scene/scene_schema.cpp: see scene_schema.h. The keys, types, enums and ranges are the
// scene-file loader's (scene_file.cpp); a test validates every shipped scene against the result
// and checks that it refuses what the loader refuses (tests/unit/scene_schema_test.cpp).
#include "renderer/scene/scene_schema.h"

#include "renderer/scene/scene.h"
#include "renderer/shading/plugin.h"

namespace relief {

namespace {

using nlohmann::json;

constexpr int kMaxImageSize = 16384;  // the scene-file loader's bound on width and height

json number(double min, double max, const std::string& doc = "") {
    json j{{"type", "number"}, {"minimum", min}, {"maximum", max}};
    if (!doc.empty()) j["description"] = doc;
    return j;
}
json integer(double min, double max, const std::string& doc = "") {
    json j{{"type", "integer"}, {"minimum", min}, {"maximum", max}};
    if (!doc.empty()) j["description"] = doc;
    return j;
}
json string_of(const std::vector<std::string>& values, const std::string& doc = "") {
    json j{{"enum", values}};
    if (!doc.empty()) j["description"] = doc;
    return j;
}
json text(const std::string& doc = "") {
    json j{{"type", "string"}};
    if (!doc.empty()) j["description"] = doc;
    return j;
}
json boolean(const std::string& doc = "") {
    json j{{"type", "boolean"}};
    if (!doc.empty()) j["description"] = doc;
    return j;
}
json triple(const std::string& doc = "") {
    json j{{"type", "array"}, {"items", {{"type", "number"}}}, {"minItems", 3}, {"maxItems", 3}};
    if (!doc.empty()) j["description"] = doc;
    return j;
}
json colour(double min = 0.0, double max = 1e300) {
    return {{"type", "array"},
            {"items", {{"type", "number"}, {"minimum", min}, {"maximum", max}}},
            {"minItems", 3},
            {"maxItems", 3}};
}
/// An object with exactly these keys (plus "comment", which every object of the file takes).
json object(json properties, std::vector<std::string> required = {}, const std::string& doc = "",
            bool comment = true) {
    if (comment) properties["comment"] = text("Ignored: a note for people.");
    json j{
        {"type", "object"}, {"properties", std::move(properties)}, {"additionalProperties", false}};
    if (!required.empty()) j["required"] = required;
    if (!doc.empty()) j["description"] = doc;
    return j;
}

/// A texture object, or a bare file name (docs/scene-format.md, "Texture parameters").
json texture_value() {
    const std::vector<std::string> wraps = {"repeat", "mirror", "clamp", "black"};
    json o = object(
        {
            {"texture", text("Image file, relative to the scene file.")},
            {"factor",
             {{"anyOf", json::array({{{"type", "number"}},
                                     {{"type", "array"},
                                      {"items", {{"type", "number"}}},
                                      {"minItems", 3},
                                      {"maxItems", 4}}})}}},
            {"uv", integer(0, 3, "Which uv set (TEXCOORD_n).")},
            {"wrap", string_of(wraps)},
            {"wrap_s", string_of(wraps)},
            {"wrap_t", string_of(wraps)},
            {"channel", integer(0, 3, "Float parameters: which channel to read.")},
            {"colorspace", string_of({"srgb", "linear"})},
            {"transform",
             object({{"offset",
                      {{"type", "array"},
                       {"items", {{"type", "number"}}},
                       {"minItems", 2},
                       {"maxItems", 2}}},
                     {"rotation", {{"type", "number"}, {"description", "Degrees."}}},
                     {"scale",
                      {{"anyOf", json::array({{{"type", "number"}},
                                              {{"type", "array"},
                                               {"items", {{"type", "number"}}},
                                               {"minItems", 2},
                                               {"maxItems", 2}}})}}}},
                    {}, "uv' = offset + R(rotation) S(scale) uv (KHR_texture_transform).", false)},
        },
        {"texture"}, "", false);
    return {{"anyOf", json::array({o, text("An image file: short for {\"texture\": file}.")})}};
}

json param_schema(const ParamSpec& p) {
    json j;
    switch (p.type) {
        case ParamType::Bool:
            j = boolean();
            break;
        case ParamType::Int:
            j = integer(p.min, p.max);
            break;
        case ParamType::Float:
            j = number(p.min, p.max);
            break;
        case ParamType::String:
            j = text();
            break;
        case ParamType::Enum:
            j = string_of(p.enum_values);
            break;
        case ParamType::Rgb:
            j = colour(p.min, p.max);
            break;
        case ParamType::Vec3:
            j = {{"type", "array"},
                 {"items", {{"type", "number"}, {"minimum", p.min}, {"maximum", p.max}}},
                 {"minItems", 3},
                 {"maxItems", 3}};
            break;
        case ParamType::FloatTexture:
            j = {{"anyOf", json::array({number(p.min, p.max), texture_value()})}};
            break;
        case ParamType::ColorTexture:
            j = {{"anyOf",
                  json::array(
                      {number(p.min, p.max),
                       {{"type", "array"},
                        {"items", {{"type", "number"}, {"minimum", p.min}, {"maximum", p.max}}},
                        {"minItems", 3},
                        {"maxItems", 4}},
                       texture_value()})}};
            break;
    }
    j["description"] = p.doc;
    if (!p.default_value.is_null()) j["default"] = p.default_value;
    return j;
}

/// {"type": name, ...its parameters} for every plugin of a kind, one alternative each.
json plugin_objects(PluginKind kind, json& defs) {
    json alternatives = json::array();
    for (const PluginInfo& info : PluginRegistry::instance().list()) {
        if (info.kind != kind) continue;
        json props{{"type", {{"const", info.name}, {"description", info.summary}}}};
        std::vector<std::string> required = {"type"};
        for (const ParamSpec& p : info.params) {
            props[p.name] = param_schema(p);
            if (p.default_value.is_null()) required.push_back(p.name);
        }
        const std::string key =
            std::string(kind == PluginKind::Bsdf ? "bsdf_" : "detail_") + info.name;
        defs[key] = object(props, required, info.summary);
        alternatives.push_back({{"$ref", "#/$defs/" + key}});
    }
    // Picked by "type" (an editor then completes that plugin's parameters).
    return {{"type", "object"}, {"required", {"type"}}, {"oneOf", alternatives}};
}

json placement_properties() {
    return {
        {"transform",
         object(
             {{"translate", triple()},
              {"rotate",
               {{"anyOf", json::array({triple("Euler angles in degrees, X then Y then Z "
                                              "about the world axes."),
                                       object({{"axis", triple()}, {"angle", {{"type", "number"}}}},
                                              {"axis", "angle"}, "", false)})}}},
              {"scale", {{"anyOf", json::array({{{"type", "number"}}, triple()})}}}},
             {}, "Scale, then rotate, then translate (M = T R S).")},
        {"matrix",
         {{"type", "array"},
          {"items", {{"type", "number"}}},
          {"minItems", 16},
          {"maxItems", 16},
          {"description", "A column-major 4x4 affine matrix, as glTF's node.matrix."}}},
        {"reference",
         text("A .gltf, .glb, .obj or .ply high-poly mesh that stands for the object in relief "
              "compare's reference render.")},
    };
}

}  // namespace

json scene_json_schema() {
    json defs = json::object();
    defs["bsdf"] = plugin_objects(PluginKind::Bsdf, defs);
    defs["detail"] = plugin_objects(PluginKind::Detail, defs);

    const json render = object({
        {"width", integer(1, kMaxImageSize, "Image width in pixels.")},
        {"height", integer(1, kMaxImageSize, "Image height in pixels.")},
        {"spp", integer(1, 1 << 20, "Samples per pixel.")},
        {"seed", integer(0, 4294967295.0, "Random seed.")},
        {"max_depth", integer(0, 1024, "Scattering events per path.")},
        {"rr_depth", integer(0, 1024, "Russian roulette starts after this many bounces.")},
        {"integrator", string_of({"path", "raster", "aov"})},
        {"filter", string_of({"box", "gaussian"})},
        {"filter_radius", {{"type", "number"}, {"exclusiveMinimum", 0}, {"maximum", 16}}},
        {"sampler", string_of({"sobol", "independent"})},
        {"exposure", number(-64, 64, "Stops, for the PNG preview.")},
        {"half", boolean("Half-float EXR channels.")},
        {"detail", text("A --detail mode, optionally with fixes: \"normal+chiang\".")},
        {"normal_policy", string_of(normal_policy_names())},
        {"texture_filter", string_of(texture_filter_names())},
        {"background", string_of(background_names())},
        {"camera",
         {{"type", json::array({"string", "integer"})},
          {"description", "The camera to render, by name or index, or \"framing\"."}}},
    });
    const json camera = {
        {"anyOf",
         json::array(
             {object({{"name", text()},
                      {"position", triple()},
                      {"look_at", triple()},
                      {"up", triple()},
                      {"fov",
                       {{"type", "number"}, {"exclusiveMinimum", 0}, {"exclusiveMaximum", 180}}}},
                     {"position", "look_at"}),
              object(
                  {{"gltf_camera", text("A camera of an imported glTF file.")}, {"name", text()}},
                  {"gltf_camera"})})}};
    const json light_common = {{"name", text()}, {"color", colour()}};
    const auto light = [&](const std::string& type, json props, std::vector<std::string> required) {
        props["type"] = {{"const", type}};
        for (const auto& [k, v] : light_common.items()) props[k] = v;
        required.insert(required.begin(), "type");
        return object(props, required);
    };
    const json lights = json::array({
        light(
            "sun",
            {{"direction", triple("The direction the light travels.")},
             {"irradiance", number(0, 1e300, "W/m^2 facing the sun.")},
             {"angular_diameter", {{"type", "number"}, {"minimum", 0}, {"exclusiveMaximum", 90}}}},
            {"direction"}),
        light("point", {{"position", triple()}, {"intensity", number(0, 1e300, "W/sr.")}},
              {"position"}),
        light("spot",
              {{"position", triple()},
               {"direction", triple()},
               {"intensity", number(0, 1e300)},
               {"inner_cone", {{"type", "number"}, {"minimum", 0}, {"exclusiveMaximum", 90}}},
               {"outer_cone", {{"type", "number"}, {"exclusiveMinimum", 0}, {"maximum", 90}}}},
              {"position", "direction"}),
        light("rect",
              {{"position", triple()},
               {"u", triple()},
               {"v", triple()},
               {"radiance", number(0, 1e300)},
               {"two_sided", boolean()}},
              {"position"}),
        light("environment",
              {{"radiance", number(0, 1e300)},
               {"file", text("A lat-long .exr or .hdr radiance map.")},
               {"intensity", number(0, 1e300)},
               {"rotation", {{"type", "number"}}},
               {"sky", object({{"zenith", colour()}, {"horizon", colour()}, {"ground", colour()}},
                              {}, "A procedural sky over a ground with a sharp horizon.")}},
              {}),
    });
    const json material =
        object({{"bsdf", {{"$ref", "#/$defs/bsdf"}}},
                {"detail", {{"type", "array"}, {"items", {{"$ref", "#/$defs/detail"}}}}},
                {"double_sided", boolean()},
                {"alpha_mode", string_of({"opaque", "mask", "blend"})},
                {"alpha_cutoff", number(0, 1)}},
               {"bsdf"});
    json shape_props = placement_properties();
    shape_props.update({{"shape", string_of({"plane", "cube", "sphere", "cylinder"})},
                        {"material", text("A material of `materials`.")},
                        {"name", text()},
                        {"resolution", integer(1, 1024)},
                        {"size", {{"type", "number"}, {"exclusiveMinimum", 0}}},
                        {"radius", {{"type", "number"}, {"exclusiveMinimum", 0}}},
                        {"height", {{"type", "number"}, {"exclusiveMinimum", 0}}},
                        {"uv_scale",
                         {{"anyOf", json::array({{{"type", "number"}},
                                                 {{"type", "array"},
                                                  {"items", {{"type", "number"}}},
                                                  {"minItems", 2},
                                                  {"maxItems", 2}}})}}}});
    json gltf_props = placement_properties();
    gltf_props.update({{"gltf", text("A .gltf or .glb file, relative to the scene file.")},
                       {"materials",
                        {{"type", "object"},
                         {"additionalProperties", {{"type", "string"}}},
                         {"description", "{\"glTF material name\": \"scene material\"}."}}},
                       {"material", text("One scene material for every primitive of the file.")}});
    // "mesh": the same object for any mesh file (glTF, OBJ with its MTL, PLY).
    json mesh_props = gltf_props;
    mesh_props.erase("gltf");
    mesh_props["mesh"] = text("A .gltf, .glb, .obj or .ply file, relative to the scene file.");
    mesh_props["materials"]["description"] =
        "{\"material name in the file (glTF, MTL)\": \"scene material\"}.";
    const json objects = {
        {"type", "array"},
        {"items",
         {{"oneOf", json::array({object(shape_props, {"shape", "material"}),
                                 object(gltf_props, {"gltf"}), object(mesh_props, {"mesh"})})}}}};

    json schema = object(
        {
            {"$schema", text("This schema (relief-scene.schema.json), for editors.")},
            {"version", {{"const", 1}}},
            {"plugins",
             {{"type", "array"},
              {"items", {{"type", "string"}}},
              {"description", "Plugin libraries to load, relative to the scene file."}}},
            {"render", render},
            {"cameras", {{"type", "array"}, {"items", camera}}},
            {"lights", {{"type", "array"}, {"items", {{"oneOf", lights}}}}},
            {"materials", {{"type", "object"}, {"additionalProperties", material}}},
            {"objects", objects},
        },
        {}, "A Relief scene file (docs/scene-format.md).");
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema";
    schema["title"] = "Relief scene";
    schema["$defs"] = defs;
    return schema;
}

}  // namespace relief
