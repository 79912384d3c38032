// renderer/scene/normal_lint.h: normal-mapping problems of a glTF asset - DirectX-convention
// normal textures (measured from the map), normal textures tagged sRGB or shared with base
// colour, texels pointing below the surface, normal maps without uvs or tangents, mixed
// tangent handedness per triangle. The engine of `relief lint` (docs/tangents-and-lint.md).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "renderer/scene/gltf_loader.h"

namespace relief {

/// One problem: where (file + JSON path), a short code and an explanation.
struct LintFinding {
    std::string severity;  ///< "error" (renders wrong) or "warning" (likely wrong, or risky)
    std::string code;      ///< "directx-normal-map", "srgb-normal-map", ...
    std::string file;
    std::string path;  ///< "materials[0].normalTexture", "meshes[0].primitives[1]"
    std::string message;
};

/// The integrability of a tangent-space normal map read in both green conventions. With u to
/// the right and v down the image, the map gives slopes p = dh/du = -x/z and dh/dv = +y/z when
/// +Y is up (OpenGL, glTF: the bitangent points to -v) or -y/z when +Y is down (DirectX). The
/// slopes of a height are curl-free: dp/dv - d(dh/dv)/du = 0. E_gl and E_dx are the mean
/// squared curls under each reading, E_div the mean squared divergence (the height's
/// Laplacian: the content the map has either way).
struct GreenConventionStats {
    size_t quads = 0;         ///< 2x2 texel quads measured (all four with z > kMinZ)
    double curl_gl = 0.0;     ///< E_gl
    double curl_dx = 0.0;     ///< E_dx
    double divergence = 0.0;  ///< E_div
    /// (E_gl - E_dx) / (E_gl + E_dx): -1 integrable only as OpenGL, +1 only as DirectX, 0 either.
    double score = 0.0;
    bool decisive = false;  ///< the curls differ enough from each other and from zero to judge
    bool directx = false;   ///< decisive and score > kDirectXScore
};

/// A quad is measured only when all four texels have z above this (slopes stay bounded).
inline constexpr double kMinZ = 0.1;
/// score above which a map is judged DirectX (E_dx at most a third of E_gl).
inline constexpr double kDirectXScore = 0.5;
/// The curls must differ by at least this fraction of E_div to be decisive (a height with no
/// mixed derivative, h = f(u) + g(v), is curl-free in both readings).
inline constexpr double kDecisiveFraction = 0.02;

/// Measures a normal map given as raw channel values in [0, 1] (x = 2r - 1 along +u, y = 2g - 1,
/// z = 2b - 1), `channels` >= 3 per texel, rows top to bottom.
GreenConventionStats green_convention_stats(const float* texels, int width, int height,
                                            int channels);

/// Reads an image file with OpenImageIO (raw values, no colour conversion) and measures it.
GreenConventionStats green_convention_stats(const std::string& image_file);

/// What the file says about the colour encoding of an image: "" when nothing says sRGB, else
/// the evidence ("PNG sRGB chunk", "PNG gAMA 0.45455", "PNG iCCP profile", "oiio:ColorSpace
/// sRGB"). OpenImageIO 2.4 labels every 8-bit PNG and JPEG sRGB whether tagged or not, so for
/// those only the file's own chunks count.
std::string srgb_evidence(const std::string& image_file);

/// The measurements behind the texture findings, per material normalTexture.
struct NormalTextureStats {
    std::string path;  ///< "materials[0].normalTexture"
    std::string image_file;
    size_t texels = 0;
    size_t low_blue_texels = 0;  ///< blue <= 0.5
    GreenConventionStats green;
};

/// Everything lint found in a validated document.
struct LintResult {
    std::vector<LintFinding> findings;  ///< stable order: materials, then primitives
    std::vector<NormalTextureStats> textures;
};
LintResult lint_document(const GltfDocument& doc);

/// {"model": file, "clean": bool, "findings": [{severity, code, file, path, message}...],
/// "normal_textures": [{path, image, texels, low_blue_texels, curl_gl, curl_dx, divergence,
/// score, decisive, directx}...]}.
nlohmann::json lint_json(const std::string& model, const LintResult& result);

}  // namespace relief
