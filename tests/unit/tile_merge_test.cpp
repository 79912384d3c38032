// tests/unit/tile_merge_test.cpp: `relief render --tile I/N` and `relief merge`: the bands of
// one image, rendered by separate processes in any order, merge to exactly the pixels (every
// layer) of one render; bands that do not belong together are refused.
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>

#include "tests/common/run_command.h"

namespace {

namespace fs = std::filesystem;
using relief::test::RunResult;

fs::path dir() {
    const fs::path d = fs::temp_directory_path() / ("relief-tiles-" + std::to_string(getpid()));
    fs::create_directories(d);
    return d;
}

RunResult relief(const std::string& args) {
    return relief::test::run_command(std::string(RELIEF_BINARY) + " " + args + " 2>&1");
}

std::string render(const std::string& out, const std::string& extra) {
    const std::string scene = std::string(RELIEF_SOURCE_DIR) + "/scenes/demo.json";
    return "render '" + scene + "' -o '" + out + "' --width 80 --height 61 --spp 3 -q " + extra;
}

std::vector<float> pixels(const fs::path& file, OIIO::ImageSpec* spec = nullptr) {
    auto in = OIIO::ImageInput::open(file.string());
    if (!in) return {};
    std::vector<float> px(size_t(in->spec().width) * size_t(in->spec().height) *
                          size_t(in->spec().nchannels));
    in->read_image(0, 0, 0, in->spec().nchannels, OIIO::TypeDesc::FLOAT, px.data());
    if (spec) *spec = in->spec();
    return px;
}

TEST(TileMerge, BandsMergeToTheSamePixelsAsOneRender) {
    const fs::path d = dir();
    ASSERT_EQ(relief(render((d / "whole.exr").string(), "--no-png")).exit_code, 0);
    // 61 rows in 4 bands: 15, 15, 15 and 16 rows; rendered out of order.
    for (int i : {3, 1, 0, 2}) {
        const RunResult r = relief(render((d / ("band" + std::to_string(i) + ".exr")).string(),
                                          "--tile " + std::to_string(i) + "/4"));
        ASSERT_EQ(r.exit_code, 0) << r.output;
    }
    EXPECT_FALSE(fs::exists(d / "band0.png")) << "a band writes no preview";
    const RunResult m =
        relief("merge '" + (d / "band2.exr").string() + "' '" + (d / "band0.exr").string() + "' '" +
               (d / "band3.exr").string() + "' '" + (d / "band1.exr").string() + "' -o '" +
               (d / "merged.exr").string() + "'");
    ASSERT_EQ(m.exit_code, 0) << m.output;
    OIIO::ImageSpec whole_spec, merged_spec;
    const std::vector<float> whole = pixels(d / "whole.exr", &whole_spec);
    const std::vector<float> merged = pixels(d / "merged.exr", &merged_spec);
    ASSERT_FALSE(whole.empty());
    EXPECT_EQ(merged_spec.channelnames, whole_spec.channelnames);
    EXPECT_EQ(merged_spec.height, 61);
    EXPECT_EQ(merged_spec.y, 0);
    for (int c = 0; c < whole_spec.nchannels; ++c)
        EXPECT_EQ(merged_spec.channelformat(c), whole_spec.channelformat(c)) << c;
    ASSERT_EQ(merged.size(), whole.size());
    size_t differing = 0;
    // Bit patterns, so that NaNs (layers without a value somewhere) compare as equal too.
    for (size_t i = 0; i < whole.size(); ++i)
        differing += std::memcmp(&merged[i], &whole[i], sizeof(float)) != 0;
    EXPECT_EQ(differing, 0u) << "of " << whole.size() << " values";
    for (const char* key : {"relief:spp", "relief:seed", "relief:scene", "relief:resolution"})
        EXPECT_EQ(merged_spec.get_string_attribute(key), whole_spec.get_string_attribute(key));
    EXPECT_TRUE(merged_spec.get_string_attribute("relief:tile").empty());
    EXPECT_TRUE(merged_spec.find_attribute("worldToNDC"));
}

TEST(TileMerge, BandsThatDoNotBelongTogetherAreRefused) {
    const fs::path d = dir() / "bad";
    fs::create_directories(d);
    for (const char* i : {"0", "1", "2"}) {
        const std::string band = std::string("b") + i + ".exr", tile = std::string(i) + "/3";
        ASSERT_EQ(relief(render((d / band).string(), "--tile " + tile)).exit_code, 0);
    }
    ASSERT_EQ(relief(render((d / "other_seed.exr").string(), "--tile 2/3 --seed 9")).exit_code, 0);
    const std::string out = " -o '" + (d / "m.exr").string() + "'";
    const auto q = [&](const char* name) {
        return std::string(" '").append((d / name).string()).append("'");
    };
    RunResult r = relief("merge" + q("b0.exr") + q("b1.exr") + out);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.output.find("bands missing: 2/3"), std::string::npos) << r.output;
    r = relief("merge" + q("b0.exr") + q("b1.exr") + q("other_seed.exr") + out);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.output.find("relief:seed"), std::string::npos) << r.output;
    r = relief("merge" + q("b0.exr") + q("b0.exr") + q("b1.exr") + q("b2.exr") + out);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.output.find("given twice"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(d / "m.exr"));
    for (const char* bad : {"--tile 3/3", "--tile 1", "--tile -1/2", "--tile 0/1000"}) {
        r = relief(render((d / "x.exr").string(), bad));
        EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.output;
        EXPECT_NE(r.output.find("--tile"), std::string::npos) << r.output;
    }
}

}  // namespace
