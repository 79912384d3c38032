// tests/unit/exr_output_test.cpp: what `relief render` writes into the EXR besides the pixels'
// radiance: the background modes and their alpha, 32-bit position and depth, and OpenEXR's
// camera matrices, which must project each pixel's position layer back onto that pixel.
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <glm/glm.hpp>

#include "renderer/scene/load.h"
#include "tests/common/run_command.h"

namespace relief {
namespace {

namespace fs = std::filesystem;

struct Exr {
    OIIO::ImageSpec spec;
    std::vector<float> px;
    int channel(const std::string& name) const { return spec.channelindex(name); }
    float at(int x, int y, int c) const {
        return px[(size_t(y) * size_t(spec.width) + size_t(x)) * size_t(spec.nchannels) +
                  size_t(c)];
    }
};

Exr render(const std::string& options) {
    const fs::path out =
        fs::temp_directory_path() / ("relief-exr-" + std::to_string(getpid()) + "-" +
                                     std::to_string(std::hash<std::string>()(options)) + ".exr");
    const std::string tile = std::string(RELIEF_FIXTURES_DIR) + "/mesh/tile.obj";
    const test::RunResult r = test::run_command(
        std::string(RELIEF_BINARY) + " render '" + tile + "' -o '" + out.string() +
        "' --width 64 --height 24 --spp 4 --filter box --no-png -q " + options + " 2>&1");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    Exr e;
    auto in = OIIO::ImageInput::open(out.string());
    if (!in) return e;
    e.spec = in->spec();
    e.px.resize(size_t(e.spec.width) * size_t(e.spec.height) * size_t(e.spec.nchannels));
    in->read_image(0, 0, 0, e.spec.nchannels, OIIO::TypeDesc::FLOAT, e.px.data());
    in->close();
    fs::remove(out);
    return e;
}

TEST(ExrOutput, BackgroundModesSetWhatMissesShowAndTheAlpha) {
    const Exr env = render("--background env"), black = render("--background black"),
              clear = render("--background transparent");
    ASSERT_FALSE(env.px.empty() || black.px.empty() || clear.px.empty());
    const int A = env.channel("A"), R = env.channel("R");
    size_t misses = 0, hits = 0;
    for (int y = 0; y < env.spec.height; ++y)
        for (int x = 0; x < env.spec.width; ++x) {
            const float coverage = env.at(x, y, A);
            EXPECT_EQ(coverage, clear.at(x, y, A));  // the same coverage
            EXPECT_EQ(black.at(x, y, A), 1.0f);      // opaque
            EXPECT_EQ(black.at(x, y, R), clear.at(x, y, R));
            if (coverage == 0.0f) {
                ++misses;
                // The default sky (radiance 0.3, in half) behind; nothing in the others.
                EXPECT_NEAR(env.at(x, y, R), kDefaultSkyRadiance, 1e-3f);
                EXPECT_EQ(clear.at(x, y, R), 0.0f);
            } else if (coverage == 1.0f) {
                ++hits;
            }
        }
    EXPECT_GT(misses, 50u);
    EXPECT_GT(hits, 50u);
}

TEST(ExrOutput, CameraMatricesProjectEachPositionOntoItsPixel) {
    const Exr e = render("");
    ASSERT_FALSE(e.px.empty());
    const OIIO::ParamValue* to_ndc = e.spec.find_attribute("worldToNDC", OIIO::TypeMatrix44);
    const OIIO::ParamValue* to_cam = e.spec.find_attribute("worldToCamera", OIIO::TypeMatrix44);
    ASSERT_TRUE(to_ndc && to_cam);
    // Imath's row-vector matrices have glm's column-vector memory layout.
    mat4 ndc, cam;
    std::memcpy(&ndc[0][0], to_ndc->data(), sizeof ndc);
    std::memcpy(&cam[0][0], to_cam->data(), sizeof cam);
    const int px = e.channel("position.X"), A = e.channel("A");
    ASSERT_GE(px, 0);
    EXPECT_EQ(e.spec.channelformat(px), OIIO::TypeDesc::FLOAT);
    EXPECT_EQ(e.spec.channelformat(e.channel("depth.Z")), OIIO::TypeDesc::FLOAT);
    size_t checked = 0;
    for (int y = 0; y < e.spec.height; ++y)
        for (int x = 0; x < e.spec.width; ++x) {
            if (e.at(x, y, A) < 1.0f) continue;  // whole pixels: their mean position is inside
            const vec4 p(e.at(x, y, px), e.at(x, y, px + 1), e.at(x, y, px + 2), 1.0f);
            const vec4 q = ndc * p;
            // The box filter's samples lie inside the pixel, and so does their mean position
            // on a plane (a quad's): its projection is within the pixel, half a pixel off at most.
            EXPECT_NEAR(q.x / q.w * float(e.spec.width), float(x) + 0.5f, 0.5f) << x << "," << y;
            EXPECT_NEAR(q.y / q.w * float(e.spec.height), float(y) + 0.5f, 0.5f) << x << "," << y;
            // Camera space is left-handed with +z the viewing direction: in front, at the depth.
            const vec4 c = cam * p;
            EXPECT_NEAR(glm::length(vec3(c)), e.at(x, y, e.channel("depth.Z")), 2e-3f);
            EXPECT_GT(c.z, 0.0f);
            ++checked;
        }
    EXPECT_GT(checked, 50u);
}

}  // namespace
}  // namespace relief
