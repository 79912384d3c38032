// renderer/scene/normal_lint.cpp: the checks of `relief lint` (see normal_lint.h and
// docs/tangents-and-lint.md for each statistic and threshold).
#include "renderer/scene/normal_lint.h"

#include <OpenImageIO/imageio.h>
#include <tiny_gltf.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "renderer/film/image_diff.h"
#include "renderer/scene/tangent_report.h"
#include "renderer/util/error.h"

namespace relief {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string lower(std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

std::string format(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", v);
    return buf;
}

/// PNG chunks before the image data that say how the values are encoded.
std::string png_srgb_evidence(const std::string& file) {
    std::ifstream in(file, std::ios::binary);
    char signature[8];
    if (!in.read(signature, 8) || std::memcmp(signature, "\x89PNG\r\n\x1a\n", 8) != 0) return "";
    for (int chunk = 0; chunk < 10000; ++chunk) {
        unsigned char header[8];
        if (!in.read(reinterpret_cast<char*>(header), 8)) return "";
        const uint32_t length = uint32_t(header[0]) << 24 | uint32_t(header[1]) << 16 |
                                uint32_t(header[2]) << 8 | header[3];
        const std::string type(reinterpret_cast<char*>(header + 4), 4);
        if (type == "IDAT" || type == "IEND") return "";
        if (type == "sRGB") return "PNG sRGB chunk";
        if (type == "iCCP") return "PNG iCCP colour profile";
        if (type == "gAMA" && length == 4) {
            unsigned char g[4];
            if (!in.read(reinterpret_cast<char*>(g), 4)) return "";
            const uint32_t gamma =
                uint32_t(g[0]) << 24 | uint32_t(g[1]) << 16 | uint32_t(g[2]) << 8 | g[3];
            // gAMA stores 100000 / display gamma; 100000 is linear.
            if (gamma != 100000) return "PNG gAMA " + format(gamma / 100000.0);
            in.seekg(4, std::ios::cur);  // CRC
            continue;
        }
        in.seekg(std::streamoff(length) + 4, std::ios::cur);
    }
    return "";
}

/// Texels whose stored blue is at most 0.5: z <= 0, a normal at or below the surface.
size_t count_low_blue(const ImageData& img, int blue) {
    const size_t nc = img.channels.size();
    size_t n = 0;
    for (size_t p = 0; p < size_t(img.width) * size_t(img.height); ++p)
        if (img.pixels[p * nc + size_t(blue)] <= 0.5f) ++n;
    return n;
}

class Linter {
  public:
    explicit Linter(const GltfDocument& doc) : m_doc(doc), m_model(*doc.model) {}

    LintResult run() {
        check_materials();
        check_primitives();
        return std::move(m_result);
    }

  private:
    void add(const char* severity, const char* code, const std::string& path,
             const std::string& message) {
        m_result.findings.push_back({severity, code, m_doc.file, path, message});
    }

    void check_materials() {
        std::map<int, std::string> base_color_of_image;  // image -> first material path using it
        for (size_t i = 0; i < m_model.materials.size(); ++i) {
            const int t = m_model.materials[i].pbrMetallicRoughness.baseColorTexture.index;
            if (t >= 0 && m_model.textures[size_t(t)].source >= 0)
                base_color_of_image.emplace(
                    m_model.textures[size_t(t)].source,
                    join_path(join_path("materials", i), "pbrMetallicRoughness.baseColorTexture"));
        }
        for (size_t i = 0; i < m_model.materials.size(); ++i) {
            const tinygltf::NormalTextureInfo& nt = m_model.materials[i].normalTexture;
            if (nt.index < 0) continue;
            const int image = m_model.textures[size_t(nt.index)].source;
            if (image < 0) continue;  // an extension's image source: not read by Relief
            const std::string path = join_path(join_path("materials", i), "normalTexture");
            const std::string image_path = join_path("images", size_t(image));
            if (const auto it = base_color_of_image.find(image); it != base_color_of_image.end())
                add("warning", "normal-map-is-base-color", path,
                    image_path + " is also the base colour texture of " + it->second +
                        ": base colour is sRGB-decoded, normal maps are read raw, so one of "
                        "the two is decoded wrongly (or the wrong image was assigned)");
            check_image(size_t(image), path, image_path);
        }
    }

    void check_image(size_t image, const std::string& path, const std::string& image_path) {
        const std::string& file = m_doc.image_files[image];
        if (file.empty()) return;
        if (const std::string e = srgb_evidence(file); !e.empty())
            add("warning", "srgb-normal-map", path,
                image_path + " (" + fs::path(file).filename().string() + ") is tagged sRGB (" + e +
                    "); glTF normal textures hold linear values. Relief reads them raw, but "
                    "tools that honour the tag will decode it and bend every normal");
        ImageData img;
        try {
            img = read_image(file);
        } catch (const InputError& e) {  // bad input, not a finding: name the glTF's place
            throw InputError(Location{m_doc.file, image_path}, e.what());
        }
        const int nc = int(img.channels.size());
        if (nc < 3) {
            add("error", "normal-map-channels", path,
                image_path + " has " + std::to_string(nc) +
                    " channels; a tangent-space normal map needs RGB");
            return;
        }
        const size_t texels = size_t(img.width) * size_t(img.height);
        const size_t low = count_low_blue(img, 2);
        if (low > 0)
            add("warning", "normal-below-surface", path,
                image_path + ": " + std::to_string(low) + " of " + std::to_string(texels) +
                    " texels (" + format(100.0 * double(low) / double(texels)) +
                    "%) have blue <= 0.5, a normal at or below the surface (z <= 0); a "
                    "tangent-space map should have z > 0 everywhere (an object-space map, or "
                    "a map with a channel missing or swapped?)");
        const GreenConventionStats s =
            green_convention_stats(img.pixels.data(), img.width, img.height, nc);
        m_result.textures.push_back({path, file, texels, low, s});
        if (s.directx)
            add("error", "directx-normal-map", path,
                image_path + " reads as a DirectX (+Y down) normal map: its slopes are " +
                    format(s.curl_gl / std::max(s.curl_dx, 1e-30)) +
                    "x less integrable as glTF's +Y up than with green flipped (mean squared "
                    "curl " +
                    format(s.curl_gl) + " vs " + format(s.curl_dx) + ", divergence " +
                    format(s.divergence) + ", score " + format(s.score) +
                    "); glTF needs +Y up: invert the green channel");
    }

    void check_primitives() {
        const std::vector<PrimitiveTangentReport> report = tangent_report(m_doc);
        for (const PrimitiveTangentReport& r : report) {
            if (!r.triangles || !r.normal_texture) {
                if (r.triangles && r.mixed_w_triangles > 0) mixed_w(r);
                continue;
            }
            const std::string set = "TEXCOORD_" + std::to_string(r.uv_set);
            const std::string material = join_path("materials", size_t(r.material));
            if (!r.has_uv_set && r.source == TangentSource::Supplied)
                add("error", "normal-map-without-uvs", r.path,
                    "the material " + material + " has a normalTexture reading " + set +
                        ", which the primitive lacks: the normal map cannot be sampled");
            else if (!r.has_uv_set)
                add("error", "normal-map-without-uvs-or-tangents", r.path,
                    "the material " + material + " has a normalTexture reading " + set +
                        ", which the primitive lacks, and it has no TANGENT: the map cannot be "
                        "sampled and no tangents can be generated");
            if (r.mixed_w_triangles > 0) mixed_w(r);
        }
    }

    void mixed_w(const PrimitiveTangentReport& r) {
        add("warning", "mixed-tangent-w", join_path(r.path, "attributes.TANGENT"),
            std::to_string(r.mixed_w_triangles) + " of " + std::to_string(r.triangle_count) +
                " triangles have corners that disagree on TANGENT.w (handedness): the "
                "bitangent flips inside those triangles and the normal map shades them with a "
                "seam; MikkTSpace never does this (split the vertices on mirrored uv seams)");
    }

    const GltfDocument& m_doc;
    const tinygltf::Model& m_model;
    LintResult m_result;
};

}  // namespace

GreenConventionStats green_convention_stats(const float* texels, int width, int height,
                                            int channels) {
    GreenConventionStats s;
    if (width < 2 || height < 2 || channels < 3) return s;
    // Slopes per texel, u to the right and v down the image: p = dh/du = -x/z and, reading +Y
    // up (the bitangent points to -v), q = dh/dv = +y/z. Reading +Y down, dh/dv = -q.
    const size_t n = size_t(width) * size_t(height);
    std::vector<double> p(n), q(n);
    std::vector<char> valid(n);
    for (size_t i = 0; i < n; ++i) {
        const float* t = texels + i * size_t(channels);
        const double x = 2.0 * t[0] - 1.0, y = 2.0 * t[1] - 1.0, z = 2.0 * t[2] - 1.0;
        valid[i] = z > kMinZ;
        p[i] = valid[i] ? -x / z : 0.0;
        q[i] = valid[i] ? y / z : 0.0;
    }
    // On each 2x2 quad, derivatives by averaged differences. The curl dp/dv - d(dh/dv)/du is
    // dp/dv - dq/du when +Y is up and dp/dv + dq/du when +Y is down.
    double gl = 0.0, dx = 0.0, div = 0.0;
    for (int j = 0; j + 1 < height; ++j) {
        for (int i = 0; i + 1 < width; ++i) {
            const size_t a = size_t(j) * size_t(width) + size_t(i), b = a + 1,
                         c = a + size_t(width), d = c + 1;
            if (!valid[a] || !valid[b] || !valid[c] || !valid[d]) continue;
            const double dp_dv = 0.5 * (p[c] + p[d] - p[a] - p[b]);
            const double dp_du = 0.5 * (p[b] + p[d] - p[a] - p[c]);
            const double dq_du = 0.5 * (q[b] + q[d] - q[a] - q[c]);
            const double dq_dv = 0.5 * (q[c] + q[d] - q[a] - q[b]);
            gl += (dp_dv - dq_du) * (dp_dv - dq_du);
            dx += (dp_dv + dq_du) * (dp_dv + dq_du);
            // The divergence (the height's Laplacian) differs between the readings by the sign
            // of dq/dv; the larger square is the map's content under either.
            div += std::max((dp_du + dq_dv) * (dp_du + dq_dv), (dp_du - dq_dv) * (dp_du - dq_dv));
            ++s.quads;
        }
    }
    if (s.quads == 0) return s;
    s.curl_gl = gl / double(s.quads);
    s.curl_dx = dx / double(s.quads);
    s.divergence = div / double(s.quads);
    const double sum = s.curl_gl + s.curl_dx;
    s.score = sum > 0.0 ? (s.curl_gl - s.curl_dx) / sum : 0.0;
    s.decisive = std::abs(s.curl_gl - s.curl_dx) > kDecisiveFraction * s.divergence && sum > 0.0;
    s.directx = s.decisive && s.score > kDirectXScore;
    return s;
}

GreenConventionStats green_convention_stats(const std::string& image_file) {
    const ImageData img = read_image(image_file);
    return green_convention_stats(img.pixels.data(), img.width, img.height,
                                  int(img.channels.size()));
}

std::string srgb_evidence(const std::string& image_file) {
    const std::string ext = lower(fs::path(image_file).extension().string());
    if (ext == ".png") return png_srgb_evidence(image_file);
    if (ext == ".jpg" || ext == ".jpeg") return "";
    auto input = OIIO::ImageInput::open(image_file);
    if (!input) return "";
    const std::string space = input->spec().get_string_attribute("oiio:ColorSpace");
    input->close();
    return lower(space) == "srgb" ? "oiio:ColorSpace sRGB" : "";
}

LintResult lint_document(const GltfDocument& doc) { return Linter(doc).run(); }

json lint_json(const std::string& model, const LintResult& result) {
    json list = json::array(), textures = json::array();
    for (const LintFinding& f : result.findings)
        list.push_back({{"severity", f.severity},
                        {"code", f.code},
                        {"file", f.file},
                        {"path", f.path},
                        {"message", f.message}});
    for (const NormalTextureStats& t : result.textures)
        textures.push_back({{"path", t.path},
                            {"image", t.image_file},
                            {"texels", t.texels},
                            {"low_blue_texels", t.low_blue_texels},
                            {"curl_gl", t.green.curl_gl},
                            {"curl_dx", t.green.curl_dx},
                            {"divergence", t.green.divergence},
                            {"score", t.green.score},
                            {"decisive", t.green.decisive},
                            {"directx", t.green.directx}});
    return {{"model", model},
            {"clean", result.findings.empty()},
            {"findings", std::move(list)},
            {"normal_textures", std::move(textures)}};
}

}  // namespace relief
