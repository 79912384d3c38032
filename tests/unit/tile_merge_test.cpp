// tests/unit/tile_merge_test.cpp: `relief render --tile I/N`, `--spp-range A:B`,
// `--band-rows` and `relief merge`: the bands and the sample ranges of one image, rendered by
// separate processes in any order, merge to exactly the pixels (every layer, bit for bit) and
// the pixel types of one render; parts that do not belong together are refused; an image
// streamed in bands is the image of one film, and a large one renders in bounded memory.
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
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

std::string render(const std::string& out, const std::string& extra, int spp = 3) {
    const std::string scene = std::string(RELIEF_SOURCE_DIR) + "/scenes/demo.json";
    return "render '" + scene + "' -o '" + out + "' --width 80 --height 61 --spp " +
           std::to_string(spp) + " -q " + extra;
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

/// How many values differ, by bit pattern (NaNs compare as equal), between two EXRs that must
/// hold the same pixels; -1 when their sizes, channels or pixel types differ.
long differing_values(const fs::path& a, const fs::path& b) {
    OIIO::ImageSpec sa, sb;
    const std::vector<float> pa = pixels(a, &sa), pb = pixels(b, &sb);
    if (pa.empty() || pa.size() != pb.size() || sa.channelnames != sb.channelnames) return -1;
    for (int c = 0; c < sa.nchannels; ++c)
        if (sa.channelformat(c) != sb.channelformat(c)) return -1;
    long n = 0;
    for (size_t i = 0; i < pa.size(); ++i) n += std::memcmp(&pa[i], &pb[i], sizeof(float)) != 0;
    return n;
}

std::string quoted(const fs::path& p) { return " '" + p.string() + "'"; }

TEST(TileMerge, SampleRangesMergeToTheSamePixelsAsOneRender) {
    // Four ranges of 56 samples (16, 16, 16 and the last 8), rendered out of order: the exact
    // sums add up to the very bits one process accumulates (float sums would differ in the last
    // bits).
    const fs::path d = dir() / "samples";
    fs::create_directories(d);
    const std::string black = " --background black";
    ASSERT_EQ(relief(render((d / "whole.exr").string(), "--no-png" + black, 56)).exit_code, 0);
    std::string parts;
    for (const std::string range : {"48:56", "0:16", "32:48", "16:32"}) {
        const fs::path part = d / ("s" + range.substr(0, range.find(':')) + ".exr");
        const RunResult r = relief(render(part.string(), "--spp-range " + range + black, 56));
        ASSERT_EQ(r.exit_code, 0) << r.output;
        parts += quoted(part);
        OIIO::ImageSpec spec;
        pixels(part, &spec);
        EXPECT_EQ(spec.get_string_attribute("relief:samples"), range);
    }
    EXPECT_FALSE(fs::exists(d / "s0.png")) << "a part of the samples writes no preview";
    RunResult m = relief("merge" + parts + " -o" + quoted(d / "merged.exr"));
    ASSERT_EQ(m.exit_code, 0) << m.output;
    EXPECT_EQ(differing_values(d / "whole.exr", d / "merged.exr"), 0);
    OIIO::ImageSpec merged;
    pixels(d / "merged.exr", &merged);
    EXPECT_TRUE(merged.get_string_attribute("relief:samples").empty());
    EXPECT_EQ(merged.get_string_attribute("relief:spp"), "56");

    // Bands and sample ranges together: band 1 of 3 in two ranges, the others whole.
    std::string mixed;
    for (const char* band : {"0/3", "2/3"}) {
        const fs::path part = d / (std::string("b") + band[0] + ".exr");
        ASSERT_EQ(
            relief(render(part.string(), std::string("--tile ") + band + black, 56)).exit_code, 0);
        mixed += quoted(part);
    }
    for (const std::string range : {"0:32", "32:56"}) {
        const fs::path part = d / ("b1-" + range.substr(0, range.find(':')) + ".exr");
        ASSERT_EQ(
            relief(render(part.string(), "--tile 1/3 --spp-range " + range + black, 56)).exit_code,
            0);
        mixed += quoted(part);
    }
    m = relief("merge" + mixed + " -o" + quoted(d / "mixed.exr"));
    ASSERT_EQ(m.exit_code, 0) << m.output;
    EXPECT_EQ(differing_values(d / "whole.exr", d / "mixed.exr"), 0);
}

TEST(TileMerge, SampleRangesThatDoNotAddUpAreRefused) {
    const fs::path d = dir() / "bad-samples";
    fs::create_directories(d);
    for (const std::string range : {"0:16", "16:32", "0:32"})
        ASSERT_EQ(relief(render((d / ("s" + range.substr(0, range.find(':')) + "-" +
                                      range.substr(range.find(':') + 1) + ".exr"))
                                    .string(),
                                "--spp-range " + range, 32))
                      .exit_code,
                  0);
    const std::string out = " -o" + quoted(d / "m.exr");
    RunResult r = relief("merge" + quoted(d / "s0-16.exr") + out);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.output.find("samples 16:32 of rows 0-60 are missing"), std::string::npos)
        << r.output;
    r = relief("merge" + quoted(d / "s0-16.exr") + quoted(d / "s0-32.exr") + out);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.output.find("overlap"), std::string::npos) << r.output;
    r = relief("merge" + quoted(d / "s0-16.exr") + quoted(d / "s0-16.exr") +
               quoted(d / "s16-32.exr") + out);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.output.find("given twice"), std::string::npos) << r.output;
    // A whole render is not a part; a part of another seed is another render.
    ASSERT_EQ(relief(render((d / "whole.exr").string(), "--no-png", 32)).exit_code, 0);
    r = relief("merge" + quoted(d / "s0-16.exr") + quoted(d / "whole.exr") + out);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.output.find("whole.exr: not a part"), std::string::npos) << r.output;
    ASSERT_EQ(relief(render((d / "seed.exr").string(), "--spp-range 16:32 --seed 4", 32)).exit_code,
              0);
    r = relief("merge" + quoted(d / "s0-16.exr") + quoted(d / "seed.exr") + out);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.output.find("relief:seed"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(d / "m.exr"));
    // Beyond the spp, empty, not A:B, negative, not on the 16-sample blocks, streamed.
    for (const char* bad :
         {"--spp-range 16:48", "--spp-range 16:16", "--spp-range 5", "--spp-range -1:2",
          "--spp-range 8:16", "--spp-range 0:16 --band-rows 8"}) {
        r = relief(render((d / "x.exr").string(), bad, 32));
        EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.output;
        EXPECT_TRUE(r.output.find("--spp-range") != std::string::npos ||
                    r.output.find("--band-rows") != std::string::npos)
            << r.output;
        EXPECT_FALSE(fs::exists(d / "x.exr")) << bad;
    }
    r = relief(render((d / "x.exr").string(), "--spp-range 8:16", 32));
    EXPECT_NE(r.output.find("multiples of 16"), std::string::npos) << r.output;
}

TEST(TileMerge, AnImageStreamedInBandsIsTheImageOfOneFilm) {
    // --band-rows 7 renders 61 rows in 9 bands, each written as it is done; with float
    // channels (a streamed image cannot pick half per layer: it does not know the values
    // yet) every value and the preview's every byte are those of the render held whole.
    const fs::path d = dir() / "streamed";
    fs::create_directories(d);
    ASSERT_EQ(relief(render((d / "whole.exr").string(), "--float")).exit_code, 0);
    const RunResult r = relief(render((d / "bands.exr").string(), "--float --band-rows 7"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(differing_values(d / "whole.exr", d / "bands.exr"), 0);
    EXPECT_EQ(relief::test::run_command("cmp '" + (d / "whole.png").string() + "' '" +
                                        (d / "bands.png").string() + "'")
                  .exit_code,
              0)
        << "the previews differ";
    // With half, the directions stay half and the rest is float.
    ASSERT_EQ(relief(render((d / "half.exr").string(), "--band-rows 16 --no-png")).exit_code, 0);
    OIIO::ImageSpec spec;
    pixels(d / "half.exr", &spec);
    for (int c = 0; c < spec.nchannels; ++c) {
        const std::string& name = spec.channelnames[size_t(c)];
        const bool direction = name.rfind("normal.", 0) == 0 || name.rfind("geonormal.", 0) == 0 ||
                               name.rfind("tangent.", 0) == 0;
        EXPECT_EQ(spec.channelformat(c), direction ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT)
            << name;
    }
}

TEST(TileMerge, ALargeImageRendersInBoundedMemory) {
    // 16384 x 2048 pixels: held whole, its film alone would take 3.1 GB (23 floats a pixel).
    // Streamed in bands of 64 rows (the default above 0.5 GB) the whole process stays under
    // 1 GB, which is what it holds besides the film: the scene, the BVH, the libraries, two
    // bands and the writers' buffers (0.44 GB measured at 16384 x 16384).
    const fs::path d = dir() / "large";
    fs::create_directories(d);
    const std::string scene = std::string(RELIEF_SOURCE_DIR) + "/scenes/demo.json";
    const RunResult r = relief("render '" + scene + "' -o" + quoted(d / "large.exr") +
                               " --width 16384 --height 2048 --spp 1 --integrator aov --no-png");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const size_t at = r.output.find("peak memory ");
    ASSERT_NE(at, std::string::npos) << r.output;
    const double peak_gb = std::atof(r.output.c_str() + at + 12);
    EXPECT_GT(peak_gb, 0.0);
    EXPECT_LT(peak_gb, 1.0) << r.output;
    auto in = OIIO::ImageInput::open((d / "large.exr").string());
    ASSERT_TRUE(in);
    EXPECT_EQ(in->spec().width, 16384);
    EXPECT_EQ(in->spec().height, 2048);
    // The last band's last row holds the image too (the sky over the demo's floor).
    std::vector<float> row(size_t(16384) * size_t(in->spec().nchannels));
    ASSERT_TRUE(in->read_scanline(2047, 0, OIIO::TypeDesc::FLOAT, row.data()));
    in.reset();
    fs::remove_all(d);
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
