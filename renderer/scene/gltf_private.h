// renderer/scene/gltf_private.h: internals shared by the glTF loader (gltf_loader.cpp), its
// document check (gltf_validate.cpp) and its uri checks (gltf_uri.cpp). Not part of the
// renderer's interface.
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "renderer/util/error.h"

namespace relief::gltf {

/// Deepest JSON nesting accepted; tinygltf 2.7 recurses on `extras` and overflows its stack.
inline constexpr int kMaxJsonDepth = 256;

/// Most elements an accessor without a bufferView may declare (it allocates zeros).
inline constexpr uint64_t kMaxImplicitElements = uint64_t(1) << 27;

/// glTF accessor component types.
inline constexpr int kByte = 5120;
inline constexpr int kUnsignedByte = 5121;
inline constexpr int kShort = 5122;
inline constexpr int kUnsignedShort = 5123;
inline constexpr int kUnsignedInt = 5125;
inline constexpr int kFloat = 5126;

/// Extensions whose data Relief reads (may be listed in extensionsRequired).
inline const std::vector<std::string> kSupportedExtensions = {
    "KHR_lights_punctual", "KHR_materials_emissive_strength", "KHR_mesh_quantization",
    "KHR_texture_transform"};

/// A file the document check approved, as tinygltf will request it through its FsCallbacks.
struct ApprovedFile {
    std::string path;  ///< the file on disk
    bool is_buffer =
        false;  ///< buffers are read; images get a one-byte placeholder (OIIO reads the file)
    uint64_t byte_length = 0;  ///< buffers: how many bytes to hand over
};

/// Inputs of the document check.
struct DocumentContext {
    std::string file;      ///< the glTF file, for messages
    std::string base_dir;  ///< the asset's folder, absolute; uris must stay inside it
    bool glb = false;
    bool has_bin_chunk = false;
    uint64_t bin_chunk_size = 0;  ///< GLB BIN chunk payload size
    /// A primitive may lack a uv set its material reads (relief lint reports it as a finding
    /// instead of refusing the file).
    bool allow_missing_uv_sets = false;
};

/// What the document check learnt on the way, for the loader.
struct DocumentInfo {
    std::map<std::string, ApprovedFile> files;    ///< keyed by the path tinygltf asks for
    std::vector<std::string> image_files;         ///< per image: resolved file, "" if embedded
    std::vector<std::string> ignored_extensions;  ///< used by the file, not supported
};

/// Checks a parsed glTF document before tinygltf sees it: JSON types and required members,
/// index ranges, enums, camera and light ranges, asset.version, extensionsRequired, uris
/// (resolved inside the asset folder), buffer/bufferView/accessor bounds with overflow-safe
/// arithmetic, strides, attribute types and counts, texCoord sets used by materials, and the
/// node hierarchy (cycles, nodes with two parents). Every problem goes to `problems`.
void check_document(const nlohmann::json& doc, const DocumentContext& ctx, DocumentInfo& info,
                    ProblemList& problems);

/// Bytes per component of a glTF component type (0 when unknown).
int component_size(int component_type);

/// Components per element of an accessor type ("VEC3" -> 3; 0 when unknown).
int component_count(const std::string& type);

/// Bytes of one element, including the column padding glTF requires for small matrices.
uint64_t element_size(const std::string& type, int component_type);

/// A JSON value as written, cut to 48 characters, for messages: "abc", 3.5, [1,2], null.
/// (json_reader's describe_json words values for scene files: string "abc", an array of 2.)
std::string describe(const nlohmann::json& value);

/// One accessor component of `type` (a glTF componentType) at p, dequantised when normalized
/// (spec 3.11: max(c / 127, -1) etc.).
double decode_component(const uint8_t* p, int type, bool normalized);

}  // namespace relief::gltf
