// tests/render/gltf_conformance_test.cpp: conformance renders of the shared Khronos glTF sample
// models (TextureCoordinateTest, NormalTangentTest, NormalTangentMirrorTest, TwoSidedPlane).
//
// The models live in RELIEF_SHARED_DIR/data/gltf; a test whose model is absent is skipped with
// the missing path, never passed. Cameras are the orbits of the Khronos glTF-Render-Fidelity
// goldens (data/gltf/render-fidelity-scenarios.json: theta = azimuth from +Z, phi = polar angle
// from +Y, looking at the origin), so a render can be set beside the golden thumbnails.
#include <OpenImageIO/imagebuf.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "renderer/scene/load.h"
#include "tests/render/render_fixture.h"

namespace relief::test {
namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// Shared helpers
// ---------------------------------------------------------------------------------------------

/// Absolute path of a file under RELIEF_SHARED_DIR/data/gltf.
std::string model_path(const std::string& relative) {
    return std::string(RELIEF_SHARED_DIR) + "/data/gltf/" + relative;
}

/// The message of a skipped test: which file is missing and where it was looked for.
std::string missing_message(const std::string& path) {
    return "shared glTF sample model not found: " + path +
           " (RELIEF_SHARED_DIR = " RELIEF_SHARED_DIR "; copy the Khronos sample there)";
}

/// Camera on an orbit around the origin, as model-viewer and the render-fidelity goldens
/// place it: theta = azimuth in degrees (0 = on +Z), phi = polar angle from +Y in degrees.
Camera orbit_camera(float theta_degrees, float phi_degrees, float radius, float yfov_degrees) {
    const float theta = glm::radians(theta_degrees), phi = glm::radians(phi_degrees);
    const vec3 eye = radius * vec3(std::sin(phi) * std::sin(theta), std::cos(phi),
                                   std::sin(phi) * std::cos(theta));
    Camera camera = look_at(eye, vec3(0.0f), yfov_degrees);
    camera.name = "orbit";
    return camera;
}

/// Loads a model. Several textured models load, render and are destroyed in one process here,
/// which also checks that a destroyed TextureStore leaves no per-thread OIIO state behind that
/// would crash the next store's lookups.
Scene load_model(const std::string& path) { return load_scene(path); }

struct RenderResult {
    Film film;
    RenderStats stats;
};

/// Renders `scene` through `camera` with a box filter at the given size, spp and integrator.
RenderResult render_view(Scene& scene, const Camera& camera, int width, int height, int spp,
                         IntegratorKind integrator) {
    scene.cameras = {camera};
    scene.settings.camera = "";
    scene.settings.width = width;
    scene.settings.height = height;
    scene.settings.spp = spp;
    scene.settings.filter = FilterKind::Box;
    scene.settings.integrator = integrator;
    Accel accel(scene);
    RenderOptions options;
    RenderStats stats;
    Film film = render(scene, accel, scene.settings, options, stats);
    return {std::move(film), stats};
}

/// First channel of each 3-channel film layer used here, looked up once.
struct FilmChannels {
    int normal = film_channel("normal.X"), geonormal = film_channel("geonormal.X");
    int tangent = film_channel("tangent.X"), position = film_channel("position.X");
    int albedo = film_channel("albedo.R"), uv = film_channel("uv.U");
    int coverage = film_channel("A"), depth = film_channel("depth.Z");
    int beauty = film_channel("R");
};

const FilmChannels& channels() {
    static const FilmChannels kChannels;
    return kChannels;
}

/// The 3-channel film layer starting at channel `c` at a pixel.
vec3 film_vec3(const Film& film, int x, int y, int c) {
    return vec3(film.at(x, y, c), film.at(x, y, c + 1), film.at(x, y, c + 2));
}

vec2 film_uv(const Film& film, int x, int y) {
    const int c = channels().uv;
    return vec2(film.at(x, y, c), film.at(x, y, c + 1));
}

float film_coverage(const Film& film, int x, int y) { return film.at(x, y, channels().coverage); }

/// sRGB decoding (IEC 61966-2-1), written out here so that the test does not borrow the
/// renderer's own conversion.
float decode_srgb(float v) {
    return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

/// An RGB image in memory with glTF/OIIO orientation: row 0 is the top of the image.
struct Image {
    int width = 0, height = 0;
    std::vector<vec3> texels;

    /// Texel (i, j), wrapped periodically (glTF REPEAT, the sampler of these models).
    const vec3& at(int i, int j) const {
        i = ((i % width) + width) % width;
        j = ((j % height) + height) % height;
        return texels[size_t(j) * width + i];
    }
};

/// Reads an 8-bit sRGB base colour image and decodes it to linear RGB, as the renderer must.
Image read_base_colour(const std::string& path) {
    OIIO::ImageBuf buf(path);
    Image image;
    if (!buf.read(0, 0, true, OIIO::TypeDesc::FLOAT)) {
        ADD_FAILURE() << "cannot read " << path << ": " << buf.geterror();
        return image;
    }
    image.width = buf.spec().width;
    image.height = buf.spec().height;
    const int n = buf.nchannels();
    std::vector<float> raw(size_t(image.width) * image.height * n);
    buf.get_pixels(buf.roi(), OIIO::TypeDesc::FLOAT, raw.data());
    image.texels.resize(size_t(image.width) * image.height);
    for (size_t k = 0; k < image.texels.size(); ++k)
        for (int c = 0; c < 3; ++c) image.texels[k][c] = decode_srgb(raw[k * n + (n >= 3 ? c : 0)]);
    return image;
}

// ---------------------------------------------------------------------------------------------
// TextureCoordinateTest
// ---------------------------------------------------------------------------------------------
//
// Four textured quads at z = 0 in front of a grey double-sided back plane at z = -0.053 (whose
// front faces -Z, so the camera on +Z sees its back). From the accessors of the .gltf: quad
// "Top Left" spans x in [-1.2, -0.2], y in [0.2, 1.2] with TEXCOORD_0 in [0, 0.4]^2, "Top
// Right" x in [0.2, 1.2], y in [0.2, 1.2], uv [0.6, 1] x [0, 0.4], and so on: every quad shows
// the corner of TextureCoordinateTemplate.png that carries its own label, upright: across a
// quad u grows by 0.4 from its left edge to its right one and v by 0.4 from its top edge
// (largest y) to its bottom one.

/// One of the four labelled quads, in the order of the table below.
struct LabelledQuad {
    const char* label;
    float x_sign, y_sign;  ///< quadrant of the quad's centre in world x, y (= image quadrant)
    Color factor;          ///< baseColorFactor of its material
    vec2 uv_origin;        ///< texture coordinate of the quad's top-left corner
};

constexpr float kQuadInner = 0.2f, kQuadOuter = 1.2f;  // |x|, |y| range of every quad
constexpr float kQuadUvSize = 0.4f;                    // uv extent of every quad

const std::array<LabelledQuad, 4> kQuads = {{
    {"Top Left", -1, +1, Color(0.8f, 0.8f, 0.0f), vec2(0.0f, 0.0f)},
    {"Top Right", +1, +1, Color(0.8f, 0.08f, 0.0f), vec2(0.6f, 0.0f)},
    {"Bottom Left", -1, -1, Color(0.0f, 0.16f, 0.8f), vec2(0.0f, 0.6f)},
    {"Bottom Right", +1, -1, Color(0.0f, 0.8f, 0.0f), vec2(0.6f, 0.6f)},
}};

/// The quad a world position lies on, or -1 (back plane, gap, or a pixel mixing surfaces).
int quad_at(const vec3& p) {
    // The quads lie at |z| < 6e-7 and the back plane at z = -0.053; 1e-3 separates them with
    // room for the float rounding of interpolated positions.
    if (std::abs(p.z) > 1e-3f) return -1;
    const float ax = std::abs(p.x), ay = std::abs(p.y);
    if (ax < kQuadInner || ax > kQuadOuter || ay < kQuadInner || ay > kQuadOuter) return -1;
    for (size_t q = 0; q < kQuads.size(); ++q)
        if (kQuads[q].x_sign * p.x > 0 && kQuads[q].y_sign * p.y > 0) return int(q);
    return -1;
}

/// Texture coordinate that the README's layout puts at world position p (on one of the quads)
/// if that quad showed label square `shown` in orientation `mirror` (bit 0 mirrors u, bit 1 mirrors
/// v; 0 = as the README shows it). Only position is used: this is independent of the mesh's
/// TEXCOORD_0.
vec2 layout_uv(const vec3& p, int shown, int mirror) {
    // Fraction across (left to right) and down (top to bottom) the quad that p lies on.
    const float left = p.x < 0.0f ? -kQuadOuter : kQuadInner;
    const float top = p.y > 0.0f ? kQuadOuter : -kQuadInner;
    float across = (p.x - left) / (kQuadOuter - kQuadInner);
    float down = (top - p.y) / (kQuadOuter - kQuadInner);
    if (mirror & 1) across = 1.0f - across;
    if (mirror & 2) down = 1.0f - down;
    return kQuads[size_t(shown)].uv_origin + kQuadUvSize * vec2(across, down);
}

/// A front-on render of the model, 1 sample per pixel so that each pixel's AOVs (uv, albedo,
/// position) all belong to the one camera sample: the albedo is exactly the texture lookup at
/// the recorded uv, with no averaging over the pixel.
struct TextureCoordinateRender {
    Film film{1, 1};
    RenderStats stats;
};

// The render-fidelity camera of this model is theta 0, phi 90 (front-on), radius 4, 45 degrees;
// it is moved in to 3.25 so the 2.4 m wide model fills the frame, and 1024 pixels make a 1 m
// quad about 380 pixels wide for its 205 texels: 0.54 texels per pixel, so the lookup
// magnifies (MIP level 0 only, no minification blur) and 10-texel checker squares are ~18
// pixels wide, leaving many pixels whose whole filter support lies in one flat texel colour.
constexpr int kTctResolution = 1024;
constexpr float kTctRadius = 3.25f;
constexpr float kTctFov = 45.0f;

const TextureCoordinateRender& render_texture_coordinate_test(const std::string& path) {
    static std::map<std::string, TextureCoordinateRender> cache;
    auto it = cache.find(path);
    if (it != cache.end()) return it->second;
    Scene scene = load_model(path);
    RenderResult r = render_view(scene, orbit_camera(0.0f, 90.0f, kTctRadius, kTctFov),
                                 kTctResolution, kTctResolution, 1, IntegratorKind::Aov);
    TextureCoordinateRender& out = cache[path];
    out.film = std::move(r.film);
    out.stats = r.stats;
    return out;
}

/// Pixels that saw one of the four quads (and nothing else), with that quad's index.
struct QuadPixel {
    int x, y, quad;
};

std::vector<QuadPixel> quad_pixels(const Film& film) {
    std::vector<QuadPixel> out;
    for (int y = 0; y < film.height(); ++y)
        for (int x = 0; x < film.width(); ++x) {
            if (film_coverage(film, x, y) < 1.0f) continue;
            const int q = quad_at(film_vec3(film, x, y, channels().position));
            if (q >= 0) out.push_back({x, y, q});
        }
    return out;
}

/// Albedo against the base colour texture at texture coordinates chosen per pixel.
struct AlbedoComparison {
    int checked = 0;      ///< pixels whose whole filter support is one flat texel colour
    int dark = 0;         ///< of those, texels darker than 0.5 (checker squares, crosses)
    float max_error = 0;  ///< largest |albedo - factor * texel| over channels and pixels
    int mismatched = 0;   ///< pixels off by more than kMismatch
    int worst_x = -1, worst_y = -1;
};

/// An albedo off by more than this is showing a different texel: flat regions of the template
/// are black or white, so a wrong one is off by 0.8 (the largest factor component) on some
/// channel, while a right one is off by at most the 1e-3 tolerance of the albedo test.
constexpr float kMismatch = 0.1f;

/// Compares the albedo AOV of each pixel of `pixels` with factor * texel at the texture
/// coordinate (s, t) = lookup(pixel), (0, 0) being the image's top-left corner. Only pixels
/// whose lookup cannot be blurred across a colour edge are compared: the texel block
/// [i - 2, i + 3] x [j - 2, j + 3] around the lookup must be one colour. Bicubic magnification
/// (OIIO's default "smart bicubic" at MIP level 0) reads texels i - 1 .. i + 2 of the lookup
/// point x = s * width - 0.5 (i = floor(x)); one more texel on each side is slack.
template <class Lookup>
AlbedoComparison compare_albedo(const Film& film, const Image& texture,
                                const std::vector<QuadPixel>& pixels, Lookup lookup) {
    AlbedoComparison r;
    for (const QuadPixel& qp : pixels) {
        const vec2 st = lookup(qp);
        const int i = int(std::floor(st.x * float(texture.width) - 0.5f));
        const int j = int(std::floor(st.y * float(texture.height) - 0.5f));
        const vec3 texel = texture.at(i, j);
        bool flat = true;
        for (int dj = -2; dj <= 3 && flat; ++dj)
            for (int di = -2; di <= 3 && flat; ++di) flat = texture.at(i + di, j + dj) == texel;
        if (!flat) continue;
        const vec3 want = kQuads[size_t(qp.quad)].factor * texel;
        const vec3 got = film_vec3(film, qp.x, qp.y, channels().albedo);
        const float error = max_component(glm::abs(got - want));
        ++r.checked;
        if (max_component(texel) < 0.5f) ++r.dark;
        if (error > kMismatch) ++r.mismatched;
        if (error > r.max_error) {
            r.max_error = error;
            r.worst_x = qp.x;
            r.worst_y = qp.y;
        }
    }
    return r;
}

/// compare_albedo at each pixel's own uv AOV, read with the glTF rule (v from the top) or,
/// when `v_from_bottom`, with the v-flipped rule of an OpenGL-origin bug (t = 1 - v).
AlbedoComparison compare_albedo_at_uv(const Film& film, const Image& texture, bool v_from_bottom) {
    return compare_albedo(film, texture, quad_pixels(film), [&](const QuadPixel& qp) {
        const vec2 uv = film_uv(film, qp.x, qp.y);
        return vec2(uv.x, v_from_bottom ? 1.0f - uv.y : uv.y);
    });
}

class GltfTextureCoordinateTest : public ::testing::TestWithParam<const char*> {
  protected:
    std::string path() const { return model_path(GetParam()); }
    std::string texture_path() const {
        return model_path("TextureCoordinateTest/glTF/TextureCoordinateTemplate.png");
    }
};

// The uv AOV follows glTF: on every quad u grows to the right and v downwards across the
// image, and at every pixel it equals the README's layout computed from the pixel's position.
TEST_P(GltfTextureCoordinateTest, UvGrowsRightwardsAndDownwards) {
    if (!fs::is_regular_file(path())) GTEST_SKIP() << missing_message(path());
    const TextureCoordinateRender& r = render_texture_coordinate_test(path());
    EXPECT_EQ(r.stats.bad_samples, 0u);
    const Film& film = r.film;
    const std::vector<QuadPixel> pixels = quad_pixels(film);
    // Each quad covers ~380^2 pixels of the 1024^2 frame; a quarter of that is a floor that
    // only a broken camera or loader would miss.
    ASSERT_GT(pixels.size(), size_t(4 * 380 * 380 / 4));

    // Per quad, least-squares planes u = a + b x + c y and v = d + e x + f y over pixel
    // coordinates (x right, y down). Front-on, each quad maps 0.4 uv onto ~380 pixels, so the
    // expected slopes are b = f = +0.4 / 380 ~ 1e-3 per pixel, and c = e = 0.
    float worst_layout = 0.0f;
    for (size_t q = 0; q < kQuads.size(); ++q) {
        SCOPED_TRACE(kQuads[q].label);
        double n = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0, su = 0, sv = 0;
        double sxu = 0, syu = 0, sxv = 0, syv = 0;
        for (const QuadPixel& qp : pixels) {
            if (qp.quad != int(q)) continue;
            const vec2 uv = film_uv(film, qp.x, qp.y);
            const vec3 p = film_vec3(film, qp.x, qp.y, channels().position);
            const vec2 want = layout_uv(p, int(q), 0);
            worst_layout = std::max(worst_layout, glm::length(uv - want));
            const double x = qp.x, y = qp.y;
            n += 1;
            sx += x, sy += y, sxx += x * x, syy += y * y, sxy += x * y;
            su += uv.x, sv += uv.y, sxu += x * uv.x, syu += y * uv.x, sxv += x * uv.y,
                syv += y * uv.y;
        }
        ASSERT_GT(n, 1000);
        // Centred normal equations of the 2-variable regression.
        const double cxx = sxx - sx * sx / n, cyy = syy - sy * sy / n, cxy = sxy - sx * sy / n;
        const double cxu = sxu - sx * su / n, cyu = syu - sy * su / n;
        const double cxv = sxv - sx * sv / n, cyv = syv - sy * sv / n;
        const double det = cxx * cyy - cxy * cxy;
        const double du_dx = (cyy * cxu - cxy * cyu) / det, du_dy = (cxx * cyu - cxy * cxu) / det;
        const double dv_dx = (cyy * cxv - cxy * cyv) / det, dv_dy = (cxx * cyv - cxy * cxv) / det;
        // u must grow to the right and v downwards. The cross slopes are zero for a front-on
        // quad up to the noise of regressing jittered samples on pixel coordinates (measured
        // 1e-5 of the main slopes); 1e-3 is that with margin, and a quarter turn or a
        // sheared mapping would give ~1.
        EXPECT_GT(du_dx, 0.0) << "u must grow to the right";
        EXPECT_GT(dv_dy, 0.0) << "v must grow downwards (glTF: v = 0 at the image's top)";
        EXPECT_LT(std::abs(du_dy), 1e-3 * std::abs(du_dx));
        EXPECT_LT(std::abs(dv_dx), 1e-3 * std::abs(dv_dy));
        // The slope itself: 0.4 uv over the quad's width in pixels, computed from the camera:
        // the quad is 1 m wide at distance 3.25, the frame 2 * 3.25 * tan(22.5 deg) m wide.
        const double pixels_per_metre =
            kTctResolution / (2.0 * kTctRadius * std::tan(glm::radians(kTctFov / 2.0)));
        const double want_slope = 0.4 / pixels_per_metre;
        // 0.5%: the quads' depth varies by 6e-7 m and the regression noise is ~1e-5
        // (measured 2e-5 relative), so only a real uv scale error (a stray uv transform,
        // a texel-size factor) can exceed it.
        EXPECT_NEAR(du_dx, want_slope, 5e-3 * want_slope);
        EXPECT_NEAR(dv_dy, want_slope, 5e-3 * want_slope);
    }
    // uv and position come from the same barycentrics of the same sample, and the model's
    // vertices sit within 2e-7 of the layout (e.g. u = 0.3999999 at x = -0.2000001): 1e-4
    // (0.05 texels of the 512-texel image) is float slack, far below any real mapping error.
    EXPECT_LT(worst_layout, 1e-4f) << "uv AOV differs from the README layout";
}

// The albedo AOV equals baseColorFactor * the sRGB-decoded base colour texel at the pixel's own
// uv with (0, 0) = the image's top-left texel; light and dark texels are both compared. (The
// .glb embeds the same PNG as the .gltf's folder holds, which is read here for both.)
TEST_P(GltfTextureCoordinateTest, AlbedoIsTextureAtUvFromTopLeft) {
    if (!fs::is_regular_file(path())) GTEST_SKIP() << missing_message(path());
    if (!fs::is_regular_file(texture_path())) GTEST_SKIP() << missing_message(texture_path());
    const Image texture = read_base_colour(texture_path());
    ASSERT_EQ(texture.width, 512);
    const TextureCoordinateRender& r = render_texture_coordinate_test(path());
    const AlbedoComparison c = compare_albedo_at_uv(r.film, texture, false);
    // Measured: ~509000 of the ~579000 quad pixels have a flat support, 2495 of them on dark
    // texels (checker squares, crosses). A fifth of each is required, so that a change of
    // framing or filter that leaves few comparable pixels fails instead of passing weakly, and
    // so that dark texels are compared, not only white paper.
    EXPECT_GT(c.checked, 100000);
    EXPECT_GT(c.dark, 500);
    // Tolerance 1e-3: the renderer stores the decoded texture as half floats (relative
    // rounding 2^-11 = 4.9e-4 of values <= 1, times factors <= 0.8) and the filter weights
    // over a flat support sum to 1 up to float rounding, so a right texel is within 4e-4
    // (measured 1.5e-8: flat texels are black or white, exact in half); a wrong one is off by
    // 0.8 on some channel.
    EXPECT_LT(c.max_error, 1e-3f) << "worst pixel (" << c.worst_x << ", " << c.worst_y << ") of "
                                  << c.checked << " (" << c.dark << " dark)";
    EXPECT_EQ(c.mismatched, 0);
}

// Negative control: the same comparison with the v-flipped rule (t = 1 - v, the classic
// OpenGL-origin bug) fails on this render, so AlbedoIsTextureAtUvFromTopLeft can fail.
TEST_P(GltfTextureCoordinateTest, VFlippedLookupRuleIsDetected) {
    if (!fs::is_regular_file(path())) GTEST_SKIP() << missing_message(path());
    if (!fs::is_regular_file(texture_path())) GTEST_SKIP() << missing_message(texture_path());
    const Image texture = read_base_colour(texture_path());
    const TextureCoordinateRender& r = render_texture_coordinate_test(path());
    const AlbedoComparison c = compare_albedo_at_uv(r.film, texture, true);
    // The template is nearly mirror-symmetric in v (checker corners, crosses), so mostly the
    // labels differ under the flip; measured ~7100 of the ~509000 compared pixels land on the
    // other colour (error > kMismatch, 100x the tolerance above). 1000 is a floor with margin
    // that still proves the comparison sees a flip.
    EXPECT_GT(c.mismatched, 1000) << "a v-flipped lookup would not be detected";
    EXPECT_GT(c.max_error, 0.5f);
}

// Each labelled square appears where the README's screenshot shows it: the image's top-left
// quadrant shows the "Top Left" corner of the texture upright, and so on. This uses only pixel
// positions, not the uv AOV: of 16 hypotheses per quadrant (4 label squares x 4 mirrorings),
// the README's matches the albedo at every compared pixel and each of the others does not.
TEST_P(GltfTextureCoordinateTest, LabelledSquaresAppearWhereTheReadmeShowsThem) {
    if (!fs::is_regular_file(path())) GTEST_SKIP() << missing_message(path());
    if (!fs::is_regular_file(texture_path())) GTEST_SKIP() << missing_message(texture_path());
    const Image texture = read_base_colour(texture_path());
    const TextureCoordinateRender& r = render_texture_coordinate_test(path());
    const Film& film = r.film;
    // The quadrant of the image must hold the quad of the same name: world +x is image right
    // and +y image top for this front-on camera (checked through pixel -> position).
    const int half = film.width() / 2;
    std::vector<std::vector<QuadPixel>> by_quad(kQuads.size());
    for (const QuadPixel& qp : quad_pixels(film)) {
        const bool right = qp.x >= half, bottom = qp.y >= half;
        const LabelledQuad& q = kQuads[size_t(qp.quad)];
        ASSERT_EQ(right, q.x_sign > 0) << q.label << " at pixel " << qp.x << ", " << qp.y;
        ASSERT_EQ(bottom, q.y_sign < 0) << q.label << " at pixel " << qp.x << ", " << qp.y;
        by_quad[size_t(qp.quad)].push_back(qp);
    }
    static const char* kMirror[] = {"upright", "mirrored in u", "mirrored in v", "rotated 180"};
    for (size_t q = 0; q < kQuads.size(); ++q) {
        for (int shown = 0; shown < 4; ++shown)
            for (int mirror = 0; mirror < 4; ++mirror) {
                const AlbedoComparison c =
                    compare_albedo(film, texture, by_quad[q], [&](const QuadPixel& qp) {
                        return layout_uv(film_vec3(film, qp.x, qp.y, channels().position), shown,
                                         mirror);
                    });
                const std::string hypothesis = std::string("image quadrant ") + kQuads[q].label +
                                               " showing the " + kQuads[size_t(shown)].label +
                                               " square " + kMirror[mirror];
                if (shown == int(q) && mirror == 0) {
                    // The README's layout: every compared pixel shows the expected texel.
                    EXPECT_EQ(c.mismatched, 0) << hypothesis << ": worst pixel (" << c.worst_x
                                               << ", " << c.worst_y << ") off by " << c.max_error;
                } else {
                    // Any other square or orientation moves the label text (the checker
                    // corners and crosses are nearly symmetric). Measured: 1100 to 11000
                    // mismatched pixels, except 85 to 600 where only "Left" and a mirrored
                    // "Right" differ (e.g. Bottom Right mirrored in u on the Bottom Left
                    // quad); 20, a quarter of the weakest, still tells every wrong layout
                    // apart from the README's, which has none.
                    EXPECT_GT(c.mismatched, 20) << hypothesis << " is not told apart";
                }
            }
    }
}

INSTANTIATE_TEST_SUITE_P(Gltf, GltfTextureCoordinateTest,
                         ::testing::Values("TextureCoordinateTest/glTF/TextureCoordinateTest.gltf",
                                           "TextureCoordinateTest/glTF-Binary/"
                                           "TextureCoordinateTest.glb"),
                         [](const ::testing::TestParamInfo<const char*>& param_info) {
                             return fs::path(param_info.param).extension() == ".glb" ? "glb"
                                                                                     : "gltf";
                         });

// ---------------------------------------------------------------------------------------------
// NormalTangentTest, NormalTangentMirrorTest, TwoSidedPlane: smoke renders and AOV invariants
// ---------------------------------------------------------------------------------------------

/// The worst deviations from the AOV contract seen over a film.
struct AovAudit {
    int covered = 0;           ///< pixels whose (single) sample hit
    int non_finite = 0;        ///< pixels with a NaN or Inf in any channel
    int empty_not_zero = 0;    ///< uncovered pixels with a non-zero attribute
    float unit_error = 0;      ///< max | |v| - 1 | over normal, geonormal, tangent
    float tangent_dot = 0;     ///< max |normal . tangent|
    float min_facing = 1;      ///< min normal . wo (wo = towards the camera)
    float min_geo_facing = 1;  ///< min geonormal . wo
    float outside_bounds = 0;  ///< max distance of a position outside the scene bounds
    float depth_error = 0;     ///< max |depth - |position - eye|| / depth
};

/// Audits a 1-spp AOV film (every attribute is that of one sample, so unit vectors stay unit).
AovAudit audit_aovs(const Film& film, const Scene& scene, const Camera& camera) {
    AovAudit a;
    vec3 lo, hi;
    scene.bounds(lo, hi);
    const vec3 eye = vec3(camera.camera_to_world[3]);
    const FilmChannels& ch = channels();
    for (int y = 0; y < film.height(); ++y)
        for (int x = 0; x < film.width(); ++x) {
            bool finite = true, all_zero = true;
            for (int c = 0; c < film.channel_count(); ++c) {
                finite = finite && std::isfinite(film.at(x, y, c));
                if (c >= 4) all_zero = all_zero && film.at(x, y, c) == 0.0f;
            }
            if (!finite) ++a.non_finite;
            if (film_coverage(film, x, y) == 0.0f) {
                if (!all_zero) ++a.empty_not_zero;
                continue;
            }
            ++a.covered;
            const vec3 n = film_vec3(film, x, y, ch.normal);
            const vec3 ng = film_vec3(film, x, y, ch.geonormal);
            const vec3 t = film_vec3(film, x, y, ch.tangent);
            const vec3 p = film_vec3(film, x, y, ch.position);
            for (const vec3& v : {n, ng, t})
                a.unit_error = std::max(a.unit_error, std::abs(glm::length(v) - 1.0f));
            a.tangent_dot = std::max(a.tangent_dot, std::abs(glm::dot(n, t)));
            const vec3 wo = glm::normalize(eye - p);
            a.min_facing = std::min(a.min_facing, glm::dot(n, wo));
            a.min_geo_facing = std::min(a.min_geo_facing, glm::dot(ng, wo));
            const vec3 outside = glm::max(lo - p, p - hi);
            a.outside_bounds = std::max(a.outside_bounds, max_component(outside));
            const float depth = film.at(x, y, ch.depth);
            a.depth_error = std::max(a.depth_error, std::abs(depth - glm::length(p - eye)) / depth);
        }
    return a;
}

/// Checks an audit against the AOV contract of docs/conventions.md for double-sided materials.
void expect_well_formed(const AovAudit& a, const Film& film, float min_coverage) {
    EXPECT_EQ(a.non_finite, 0) << "pixels with NaN/Inf";
    EXPECT_EQ(a.empty_not_zero, 0) << "uncovered pixels must have zero attributes";
    const float coverage = float(a.covered) / float(film.width() * film.height());
    EXPECT_GT(coverage, min_coverage) << "fraction of pixels that see the model";
    if (a.covered == 0) return;
    // Unit vectors of one sample each (1 spp): normalisation in float is good to ~1e-7;
    // 1e-4 is slack for that, while an interpolated but unnormalised vertex normal is short
    // by 1e-3 to 1e-1 on these curved cells.
    EXPECT_LT(a.unit_error, 1e-4f) << "normal, geonormal or tangent not unit length";
    // The BSDF frame is orthonormal (Gram-Schmidt of the tangent against the normal).
    EXPECT_LT(a.tangent_dot, 1e-4f) << "tangent not perpendicular to the shading normal";
    // Double-sided: a shading normal facing away is bent until cos(n, wo) = 0.01, which after
    // normalisation can read as low as 0.01 / sqrt(1 + 0.01^2) = 0.0099995; 0.0099 allows
    // the rounding of wo recomputed here from the position AOV.
    EXPECT_GT(a.min_facing, 0.0099f) << "shading normal faces away from the viewer";
    // Back-face hits of double-sided materials reverse the geometric normal: it faces the
    // viewer everywhere; -1e-4 allows wo's rounding at exactly grazing hits.
    EXPECT_GT(a.min_geo_facing, -1e-4f) << "geometric normal faces away from the viewer";
    // Positions are barycentric blends of vertices, inside the bounds up to rounding
    // (1e-5 m on models of ~2 m).
    EXPECT_LT(a.outside_bounds, 1e-5f) << "position outside the scene's bounds";
    // Depth is the camera distance of the same hit (relative rounding of hit.t, ~1e-6).
    EXPECT_LT(a.depth_error, 1e-4f) << "depth differs from |position - eye|";
}

/// A shared sample model and the render-fidelity camera orbit(s) it is seen from.
struct SampleModel {
    const char* label;  ///< test name suffix
    const char* file;   ///< under RELIEF_SHARED_DIR/data/gltf
    float front_phi;    ///< polar angle of the front view; the back view mirrors it
    float radius;
    bool mirror_back_in_y;  ///< the back view is below the model (plane) rather than behind
};

class GltfSampleModelTest : public ::testing::TestWithParam<SampleModel> {
  protected:
    std::string path() const { return model_path(GetParam().file); }
    /// The render-fidelity view, and the opposite one (behind the model, or below a plane).
    Camera view(bool back) const {
        const SampleModel& m = GetParam();
        if (!back) return orbit_camera(0.0f, m.front_phi, m.radius, 45.0f);
        return m.mirror_back_in_y ? orbit_camera(0.0f, 180.0f - m.front_phi, m.radius, 45.0f)
                                  : orbit_camera(180.0f, m.front_phi, m.radius, 45.0f);
    }
};

// The model loads with its materials double-sided as the file says, and 1-spp AOV renders from
// the front and from the back are finite and keep the AOV contract (unit normals facing the
// viewer, orthogonal tangents, positions in bounds, depth = distance, empty pixels zero).
TEST_P(GltfSampleModelTest, AovRendersAreWellFormedFromBothSides) {
    if (!fs::is_regular_file(path())) GTEST_SKIP() << missing_message(path());
    Scene scene = load_model(path());
    ASSERT_FALSE(scene.meshes.empty());
    for (const Material& m : scene.materials)
        EXPECT_TRUE(m.double_sided) << m.name << ": the file says doubleSided: true";
    for (const bool back : {false, true}) {
        SCOPED_TRACE(back ? "back view" : "front view");
        const Camera camera = view(back);
        const RenderResult r = render_view(scene, camera, 128, 128, 1, IntegratorKind::Aov);
        EXPECT_EQ(r.stats.bad_samples, 0u);
        const AovAudit a = audit_aovs(r.film, scene, camera);
        // Measured coverage 23% to 31% of the frame at these orbits; 10% fails a model that
        // is missing, mis-scaled or largely culled without depending on exact framing.
        expect_well_formed(a, r.film, 0.1f);
    }
}

// A small path-traced render under the default sky and sun has no NaN/Inf samples and lights
// the model (positive mean radiance where it is seen).
TEST_P(GltfSampleModelTest, PathRenderIsFiniteAndLit) {
    if (!fs::is_regular_file(path())) GTEST_SKIP() << missing_message(path());
    Scene scene = load_model(path());
    const RenderResult r = render_view(scene, view(false), 64, 64, 4, IntegratorKind::Path);
    EXPECT_EQ(r.stats.bad_samples, 0u)
        << "first bad sample at pixel (" << r.stats.bad_x << ", " << r.stats.bad_y << ")";
    double sum = 0.0;
    int covered = 0, negative = 0, non_finite = 0;
    for (int y = 0; y < r.film.height(); ++y)
        for (int x = 0; x < r.film.width(); ++x) {
            const vec3 rgb = film_vec3(r.film, x, y, channels().beauty);
            if (!is_finite(rgb)) ++non_finite;
            if (glm::any(glm::lessThan(rgb, vec3(0.0f)))) ++negative;
            if (film_coverage(r.film, x, y) < 1.0f) continue;
            sum += luminance(rgb);
            ++covered;
        }
    EXPECT_EQ(non_finite, 0);
    EXPECT_EQ(negative, 0);
    ASSERT_GT(covered, 0);
    EXPECT_GT(sum / covered, 0.0) << "the model renders black under the default lights";
}

INSTANTIATE_TEST_SUITE_P(
    Gltf, GltfSampleModelTest,
    ::testing::Values(
        SampleModel{"NormalTangentTest", "NormalTangentTest/glTF/NormalTangentTest.gltf", 90.0f,
                    4.25f, false},
        SampleModel{"NormalTangentTestGlb", "NormalTangentTest/glTF-Binary/NormalTangentTest.glb",
                    90.0f, 4.25f, false},
        SampleModel{"NormalTangentMirrorTest",
                    "NormalTangentMirrorTest/glTF/NormalTangentMirrorTest.gltf", 90.0f, 4.25f,
                    false},
        SampleModel{"NormalTangentMirrorTestGlb",
                    "NormalTangentMirrorTest/glTF-Binary/NormalTangentMirrorTest.glb", 90.0f, 4.25f,
                    false},
        SampleModel{"TextureCoordinateTest",
                    "TextureCoordinateTest/glTF/TextureCoordinateTest.gltf", 90.0f, 4.0f, false},
        SampleModel{"TwoSidedPlane", "TwoSidedPlane/glTF/TwoSidedPlane.gltf", 60.0f, 3.5f, true}),
    [](const ::testing::TestParamInfo<SampleModel>& param_info) {
        return std::string(param_info.param.label);
    });

// TwoSidedPlane: a 2 x 2 m plane at y = 0 facing +Y, its one material doubleSided: true. The
// front view is its render-fidelity orbit (phi 60: 30 degrees above the plane); the back view
// mirrors it through the plane (phi 120), so it sees the same image upside down.

const char* const kTwoSidedPlane = "TwoSidedPlane/glTF/TwoSidedPlane.gltf";

Camera plane_view(bool back) { return orbit_camera(0.0f, back ? 120.0f : 60.0f, 3.5f, 45.0f); }

/// Covered pixels of a 1-spp AOV film, and how many of them break the expected orientation:
/// geometric normal = (0, sign, 0) and shading normal on that side of the plane.
struct PlaneSide {
    int covered = 0;
    int wrong_geonormal = 0;
    int wrong_normal = 0;
};

PlaneSide plane_side(const Film& film, float sign) {
    PlaneSide s;
    for (int y = 0; y < film.height(); ++y)
        for (int x = 0; x < film.width(); ++x) {
            if (film_coverage(film, x, y) == 0.0f) continue;
            ++s.covered;
            // The plane's vertex normals are exactly (0, 1, 0), so its geometric normal is
            // exact up to the rounding of a cross product of axis-aligned edges (1e-6).
            const vec3 ng = film_vec3(film, x, y, channels().geonormal);
            if (glm::length(ng - vec3(0.0f, sign, 0.0f)) > 1e-6f) ++s.wrong_geonormal;
            // The shading normal may be perturbed by detail, but stays on the viewer's side.
            if (sign * film_vec3(film, x, y, channels().normal).y <= 0.0f) ++s.wrong_normal;
        }
    return s;
}

// The back of the double-sided plane is visible from below with both normals reversed towards
// the viewer, and it covers the same pixels as the front seen from the mirrored camera.
TEST(GltfTwoSidedPlane, BackSideIsVisibleWithReversedNormals) {
    const std::string path = model_path(kTwoSidedPlane);
    if (!fs::is_regular_file(path)) GTEST_SKIP() << missing_message(path);
    Scene scene = load_model(path);
    const Film front = render_view(scene, plane_view(false), 128, 128, 1, IntegratorKind::Aov).film;
    const Film back = render_view(scene, plane_view(true), 128, 128, 1, IntegratorKind::Aov).film;
    const PlaneSide f = plane_side(front, +1.0f), b = plane_side(back, -1.0f);
    EXPECT_EQ(f.wrong_geonormal, 0);
    EXPECT_EQ(f.wrong_normal, 0);
    EXPECT_EQ(b.wrong_geonormal, 0) << "back-face hits must reverse the geometric normal";
    EXPECT_EQ(b.wrong_normal, 0) << "back-face hits must reverse the shading normal";
    // The plane covers ~4400 of the 16384 pixels. The two views differ only in which of the
    // ~300 silhouette pixels their single jittered sample puts on the plane: 2% of the
    // covered count bounds that (measured 24 pixels); a culled back side would differ by 100%.
    ASSERT_GT(f.covered, 2000);
    EXPECT_NEAR(b.covered, f.covered, 0.02 * f.covered);
}

// Negative control for the test above: with doubleSided turned off the same back view sees
// nothing (glTF: single-sided means back-face culling) while the front view is unchanged.
TEST(GltfTwoSidedPlane, SingleSidedMaterialCullsTheBackSide) {
    const std::string path = model_path(kTwoSidedPlane);
    if (!fs::is_regular_file(path)) GTEST_SKIP() << missing_message(path);
    Scene scene = load_model(path);
    const Film front = render_view(scene, plane_view(false), 128, 128, 1, IntegratorKind::Aov).film;
    for (Material& m : scene.materials) m.double_sided = false;
    const Film front_single =
        render_view(scene, plane_view(false), 128, 128, 1, IntegratorKind::Aov).film;
    const Film back_single =
        render_view(scene, plane_view(true), 128, 128, 1, IntegratorKind::Aov).film;
    // Same seed, same sample positions, and front faces do not depend on the flag: exact.
    EXPECT_EQ(plane_side(front_single, +1.0f).covered, plane_side(front, +1.0f).covered);
    EXPECT_EQ(plane_side(back_single, -1.0f).covered, 0) << "single-sided back faces are culled";
}

/// Mean beauty luminance over fully covered pixels.
double mean_covered_luminance(const Film& film, int& covered) {
    double sum = 0.0;
    covered = 0;
    for (int y = 0; y < film.height(); ++y)
        for (int x = 0; x < film.width(); ++x) {
            if (film_coverage(film, x, y) < 1.0f) continue;
            sum += luminance(film_vec3(film, x, y, channels().beauty));
            ++covered;
        }
    return covered > 0 ? sum / covered : 0.0;
}

// Under a uniform sky alone the scene is symmetric about the plane, so the path-traced back
// side must be as bright as the front seen from the mirrored camera: the back is shaded with
// its reversed frame, not left black or lit through the plane.
TEST(GltfTwoSidedPlane, BackSideIsShadedLikeTheFrontUnderAUniformSky) {
    const std::string path = model_path(kTwoSidedPlane);
    if (!fs::is_regular_file(path)) GTEST_SKIP() << missing_message(path);
    Scene scene = load_model(path);
    // Keep the default sky, at radiance 1 from every direction, drop the sun, which lights the
    // front only. The detail stack is removed so that the mirror symmetry is exact: a normal
    // map on a back face is read in a frame whose bitangent is reversed too (glTF), which is
    // not the mirror image of the front's.
    std::erase_if(scene.lights, [](const Light& l) { return l.type != LightType::Environment; });
    ASSERT_EQ(scene.lights.size(), 1u);
    scene.lights[0].intensity = 1.0f;
    for (Material& m : scene.materials) m.detail.clear();
    int front_covered = 0, back_covered = 0;
    const RenderResult front =
        render_view(scene, plane_view(false), 64, 64, 16, IntegratorKind::Path);
    const RenderResult back =
        render_view(scene, plane_view(true), 64, 64, 16, IntegratorKind::Path);
    EXPECT_EQ(front.stats.bad_samples + back.stats.bad_samples, 0u);
    const double l_front = mean_covered_luminance(front.film, front_covered);
    const double l_back = mean_covered_luminance(back.film, back_covered);
    ASSERT_GT(front_covered, 500);
    ASSERT_GT(back_covered, 500);
    double albedo = 0.0;
    for (int y = 0; y < back.film.height(); ++y)
        for (int x = 0; x < back.film.width(); ++x)
            if (film_coverage(back.film, x, y) == 1.0f)
                albedo += luminance(film_vec3(back.film, x, y, channels().albedo));
    albedo /= back_covered;
    // Under radiance 1 from everywhere a surface reflects its BSDF's directional albedo. The
    // plane is a dielectric (metallic = 0 in all its texels, roughness 0.18 to 0.43), so that
    // is the diffuse part, at least (1 - F) of the base colour with F < 0.1 here, plus the
    // Fresnel reflection, Schlick F(60 deg) = 0.07 for F0 = 0.04 (measured: 0.183 against a
    // mean base colour luminance of 0.123). Bounds: half the base colour (light missing, e.g.
    // a back side lit only through the plane) and base colour + 0.2 (more than a dielectric's
    // specular lobe reflects at this angle).
    EXPECT_GT(l_back, 0.5 * albedo);
    EXPECT_LT(l_back, albedo + 0.2);
    // Each mean averages ~1000 pixels x 16 paths; measured difference 0.2%, about the noise
    // of one mean. 2% is several times that, while a back side shaded with the unreversed
    // frame is black (wo below the shading hemisphere).
    EXPECT_NEAR(l_back, l_front, 0.02 * l_front) << "back side shaded differently from the front";
}

}  // namespace
}  // namespace relief::test
