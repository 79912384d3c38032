// renderer/scene/gltf_uri.h: the uris of a glTF asset and the files they may open. A data: URI
// must be base64 of an allowed media type; any other uri must name a regular file inside the
// asset's folder. Each approved file is recorded under the exact path tinygltf 2.7 will ask
// for, and tinygltf's file-system callbacks open nothing else. Not part of the renderer's
// interface.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include "renderer/scene/gltf_private.h"
#include "renderer/util/error.h"

namespace tinygltf {
struct FsCallbacks;
}

namespace relief::gltf {

/// Checks the uris of one glTF document for the document check and approves the files they
/// name; problems are added under ctx.file, approved files go to info.files.
class UriChecker {
  public:
    UriChecker(const DocumentContext& ctx, DocumentInfo& info, ProblemList& problems)
        : m_ctx(ctx), m_info(info), m_problems(problems) {}

    /// Checks a base64 data URI of one of `mimes`; returns its decoded size, or nullopt after
    /// reporting at `path`.
    std::optional<uint64_t> check_data_uri(const std::string& uri, const std::string& path,
                                           std::initializer_list<const char*> mimes) const;

    /// Resolves a relative file uri inside the asset's folder; "" after reporting at `path`.
    /// Refused: a scheme, an absolute path, a NUL byte (plain or percent-encoded), a malformed
    /// percent escape, anything but an existing regular file, and a file whose real path (all
    /// symbolic links followed) lies outside the asset's folder and every asset_roots() folder
    /// (".." above the folder, or a link out of it).
    std::string resolve_uri(const std::string& uri, const std::string& path) const;

    /// Lets tinygltf read `file` when it requests `uri` (buffers: `byte_length` bytes); reports
    /// at `path` when another uri maps to the same request path but a different file.
    void approve(const std::string& uri, const std::string& file, bool is_buffer,
                 uint64_t byte_length, const std::string& path);

  private:
    void error(const std::string& path, const std::string& message) const {
        m_problems.add(m_ctx.file, path, message);
    }

    const DocumentContext& m_ctx;
    DocumentInfo& m_info;
    ProblemList& m_problems;
};

/// Folders besides each asset's own from which its uris may read (`--asset-root`: texture
/// folders that asset libraries share beside their models). Set before anything is loaded.
void set_asset_roots(const std::vector<std::string>& roots);
const std::vector<std::string>& asset_roots();
/// True when the real path of `file` (every symbolic link followed) lies in `base_dir` or an
/// asset root: where an asset's references may read (glTF uris, OBJ's MTL maps).
bool allowed_asset_file(const std::string& file, const std::string& base_dir);

/// How KHR_lights_punctual intensities become Relief's radiometric units (`--gltf-light-units`):
/// photometric (the extension's candela and lux, divided by 683 lm/W, as Blender's importer
/// does by default) or radiometric (read as W/sr and W/m^2, for files written with watts, as
/// Blender's exporter does with its "Raw" lighting mode). Set before anything is loaded.
enum class LightUnits { Photometric, Radiometric };
void set_light_units(LightUnits units);
LightUnits light_units();
/// Watts per lumen of the photometric conversion: 1 / 683 (the luminous efficacy at 555 nm).
inline constexpr double kWattsPerLumen = 1.0 / 683.0;

/// The path tinygltf 2.7 requests for a uri: base_dir joined with its own percent-decoding.
std::string tinygltf_request_path(const std::string& base_dir, const std::string& uri);

/// tinygltf file-system callbacks that read only the files in info.files (images as a one-byte
/// placeholder) and write nothing; `info` must outlive the TinyGLTF object they are given to.
tinygltf::FsCallbacks approved_files_only(DocumentInfo& info);

}  // namespace relief::gltf
