// tests/unit/height_maps_cli_test.cpp: `relief height2normal` and `relief normal2height` end to
// end: exit codes and messages on bad input, output formats, the y convention, units.
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "renderer/film/film.h"
#include "renderer/film/image_diff.h"
#include "tests/common/run_command.h"

namespace fs = std::filesystem;

namespace relief {
namespace {

test::RunResult run(const std::string& args) {
    return test::run_command(std::string(RELIEF_BINARY) + " " + args);
}

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

/// A folder of inputs: a grey 8-bit PNG height (range 0.1 .. 0.9), an RGB 16-bit PNG height,
/// an EXR with a NaN, a file that is not an image.
class HeightMapCli : public ::testing::Test {
  protected:
    static constexpr int kW = 48, kH = 40;
    fs::path dir;
    void SetUp() override {
        dir = fs::temp_directory_path() /
              ("relief-h2n-test-" + std::to_string(getpid()) + "-" +
               ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::create_directories(dir);
        std::vector<float> grey(kW * kH), rgb(kW * kH * 3);
        for (int j = 0; j < kH; ++j)
            for (int i = 0; i < kW; ++i) {
                const float h = 0.5f + 0.4f * std::sin(2.0f * 3.14159265f * i / kW) *
                                           std::cos(2.0f * 3.14159265f * j / kH);
                grey[j * kW + i] = h;
                for (int c = 0; c < 3; ++c) rgb[(j * kW + i) * 3 + c] = h;
            }
        write_unorm_image((dir / "grey.png").string(), kW, kH, {"Y"}, grey.data(), 8);
        write_unorm_image((dir / "rgb16.png").string(), kW, kH, {"R", "G", "B"}, rgb.data(), 16);
        grey[7 * kW + 5] = std::nanf("");
        write_float_image((dir / "nan.exr").string(), kW, kH, {"Y"}, grey.data());
        std::ofstream(dir / "garbage.png") << "this is not a PNG file";
    }
    void TearDown() override { fs::remove_all(dir); }
};

/// Channel count and bits of an image file.
std::pair<int, int> channels_and_bits(const fs::path& path) {
    auto in = OIIO::ImageInput::open(path.string());
    if (!in) return {0, 0};
    const OIIO::ImageSpec spec = in->spec();
    return {spec.nchannels, int(spec.format.size() * 8)};
}

TEST_F(HeightMapCli, WrongChannelIndexNamesTheChannelCount) {
    auto r = run("height2normal " + q(dir / "grey.png") + " -o " + q(dir / "n.png") +
                 " --strength 2 --channel 3");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("has 1 channel (Y)"), std::string::npos) << r.output;
    r = run("height2normal " + q(dir / "rgb16.png") + " -o " + q(dir / "n.png") +
            " --strength 2 --channel 5");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("has 3 channels (R, G, B)"), std::string::npos) << r.output;
    r = run("height2normal " + q(dir / "rgb16.png") + " -o " + q(dir / "n.png") +
            " --strength 2 --channel green");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    r = run("normal2height " + q(dir / "grey.png") + " -o " + q(dir / "h.exr"));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("has 1 channel"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir / "n.png"));
    // A valid channel index of the RGB image works.
    r = run("height2normal " + q(dir / "rgb16.png") + " -o " + q(dir / "n.png") +
            " --strength 2 --channel 1");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("channel 1 (G)"), std::string::npos) << r.output;
}

TEST_F(HeightMapCli, UnreadableMissingAndNanInputsExitWithTwo) {
    for (const char* name : {"garbage.png", "missing.png"}) {
        const auto r =
            run("height2normal " + q(dir / name) + " -o " + q(dir / "n.png") + " --strength 1");
        EXPECT_EQ(r.exit_code, 2) << r.output;
        EXPECT_NE(r.output.find(name), std::string::npos) << r.output;
        const auto r2 = run("normal2height " + q(dir / name) + " -o " + q(dir / "h.exr"));
        EXPECT_EQ(r2.exit_code, 2) << r2.output;
    }
    const auto r =
        run("height2normal " + q(dir / "nan.exr") + " -o " + q(dir / "n.exr") + " --strength 1");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("pixel (5, 7) is not a finite number"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir / "n.exr"));
    // A float normal map far outside [0, 1] (3e38) made normal2height's solve overflow into an
    // all-NaN height map, with exit 0.
    std::vector<float> normals(size_t(kW) * kH * 3, 0.5f);
    normals[2] = 3e38f;
    write_float_image((dir / "huge.exr").string(), kW, kH, {"R", "G", "B"}, normals.data());
    const auto huge = run("normal2height " + q(dir / "huge.exr") + " -o " + q(dir / "h.exr"));
    EXPECT_EQ(huge.exit_code, 2) << huge.output;
    EXPECT_NE(huge.output.find("channel B at pixel (0, 0) is"), std::string::npos) << huge.output;
    EXPECT_FALSE(fs::exists(dir / "h.exr"));
}

TEST_F(HeightMapCli, RefusesToOverwriteTheInputAndAbsurdSizes) {
    const fs::path in = dir / "grey.png";
    const auto before = fs::file_size(in);
    for (const std::string& out : {in.string(), (dir / "." / "grey.png").string()}) {
        const auto r = run("height2normal " + q(in) + " -o '" + out + "' --strength 1");
        EXPECT_EQ(r.exit_code, 2) << r.output;
        EXPECT_NE(r.output.find("refusing to overwrite"), std::string::npos) << r.output;
        EXPECT_EQ(fs::file_size(in), before);
    }
    const auto r = run("normal2height " + q(in) + " -o " + q(in));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    // 40000 x 1 is past the 32768 texels per side limit; it is refused from the header, before
    // decoding (a 560 KB PNG declaring 24000 x 24000 took 4.6 GB when the size was checked
    // after reading).
    std::vector<float> row(40000, 0.5f);
    write_unorm_image((dir / "wide.png").string(), 40000, 1, {"Y"}, row.data(), 8);
    const auto wide =
        run("height2normal " + q(dir / "wide.png") + " -o " + q(dir / "n.png") + " --strength 1");
    EXPECT_EQ(wide.exit_code, 2) << wide.output;
    EXPECT_NE(wide.output.find("image size 40000x1 is outside the accepted range (1..32768 per "
                               "side"),
              std::string::npos)
        << wide.output;
    // An output format the tools do not write is refused before any work.
    const auto bmp = run("height2normal " + q(in) + " -o " + q(dir / "n.bmp") + " --strength 1");
    EXPECT_EQ(bmp.exit_code, 2) << bmp.output;
    EXPECT_NE(bmp.output.find("unsupported output format"), std::string::npos) << bmp.output;
    EXPECT_EQ(bmp.output.find("height2normal:"), std::string::npos) << "no report first";
    // JPEG is refused with the reason (the help lists .png, .tif and .exr only).
    const auto jpg = run("height2normal " + q(in) + " -o " + q(dir / "n.jpg") + " --strength 1");
    EXPECT_EQ(jpg.exit_code, 2) << jpg.output;
    EXPECT_NE(jpg.output.find("n.jpg: JPEG is lossy"), std::string::npos) << jpg.output;
    EXPECT_FALSE(fs::exists(dir / "n.jpg"));
    // Units are required, and must be sane.
    for (const char* units : {"", "--depth -1", "--depth 0.1 --extent 0,1", "--strength nan",
                              "--depth 0.1 --strength 1"}) {
        const auto u = run("height2normal " + q(in) + " -o " + q(dir / "n.png") + " " + units);
        EXPECT_EQ(u.exit_code, 2) << units << ": " << u.output;
    }
}

TEST_F(HeightMapCli, WritesEightAndSixteenBitPngAndExr) {
    struct Out {
        const char* name;
        const char* bits;
        int expect_bits;
    };
    for (const Out& o : {Out{"n8.png", "", 8}, Out{"n16.png", "--bits 16", 16},
                         Out{"n.exr", "", 32}, Out{"n16.tif", "--bits 16", 16}}) {
        const auto r = run("height2normal " + q(dir / "grey.png") + " -o " + q(dir / o.name) +
                           " --depth 0.02 --extent 0.5,0.4 " + o.bits);
        ASSERT_EQ(r.exit_code, 0) << r.output;
        EXPECT_NE(r.output.find("depth D 0.02 over extent 0.5 x 0.4"), std::string::npos)
            << r.output;
        const auto [channels, bits] = channels_and_bits(dir / o.name);
        EXPECT_EQ(channels, 3) << o.name;
        EXPECT_EQ(bits, o.expect_bits) << o.name;
    }
    // 8 and 16 bit hold the same normals up to 8-bit quantisation.
    const ImageData a = read_image((dir / "n8.png").string());
    const ImageData b = read_image((dir / "n16.png").string());
    const ImageData e = read_image((dir / "n.exr").string());
    for (size_t t = 0; t < a.pixels.size(); ++t) {
        EXPECT_NEAR(a.pixels[t], e.pixels[t], 0.5 / 255 + 1e-6);
        EXPECT_NEAR(b.pixels[t], e.pixels[t], 0.5 / 65535 + 1e-6);
    }
    const auto r = run("normal2height " + q(dir / "n.exr") + " -o " + q(dir / "h16.png") +
                       " --depth 0.02 "
                       "--extent 0.5,0.4");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(channels_and_bits(dir / "h16.png"), std::make_pair(1, 16));
}

TEST_F(HeightMapCli, DxNegatesGreen) {
    const std::string base = "height2normal " + q(dir / "grey.png") + " --strength 3 -o ";
    ASSERT_EQ(run(base + q(dir / "gl.exr")).exit_code, 0);
    ASSERT_EQ(run(base + q(dir / "dx.exr") + " --y dx").exit_code, 0);
    const ImageData gl = read_image((dir / "gl.exr").string());
    const ImageData dx = read_image((dir / "dx.exr").string());
    double max_green = 0.0;
    for (size_t t = 0; t < gl.pixels.size(); t += 3) {
        EXPECT_EQ(gl.pixels[t], dx.pixels[t]);
        EXPECT_NEAR(dx.pixels[t + 1] - 0.5f, -(gl.pixels[t + 1] - 0.5f), 1e-6);
        EXPECT_EQ(gl.pixels[t + 2], dx.pixels[t + 2]);
        max_green = std::max(max_green, std::abs(gl.pixels[t + 1] - 0.5));
    }
    EXPECT_GT(max_green, 0.1) << "the test image must have slopes";
}

// Round trip through both commands in world units, and the depth reported when normal2height
// is given no depth: it must be the true one (height range x D).
TEST_F(HeightMapCli, RoundTripAndReportedDepth) {
    auto r = run("height2normal " + q(dir / "grey.png") + " -o " + q(dir / "n.exr") +
                 " --depth 0.05 --extent 0.5,0.4");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    r = run("normal2height " + q(dir / "n.exr") + " -o " + q(dir / "h.exr") +
            " --depth 0.05 --extent 0.5,0.4");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("heights in units of D"), std::string::npos) << r.output;
    const ImageData in = read_image((dir / "grey.png").string());
    const ImageData out = read_image((dir / "h.exr").string());
    ASSERT_EQ(out.channels.size(), 1u);
    double mean = 0.0, sum = 0.0;
    for (size_t t = 0; t < in.pixels.size(); ++t) mean += out.pixels[t] - in.pixels[t];
    mean /= double(in.pixels.size());
    for (size_t t = 0; t < in.pixels.size(); ++t)
        sum += std::pow(out.pixels[t] - in.pixels[t] - mean, 2.0);
    const double rms = std::sqrt(sum / double(in.pixels.size()));
    std::printf("[cli round trip] RMS %.2e D\n", rms);
    EXPECT_LT(rms, 0.01);

    r = run("normal2height " + q(dir / "n.exr") + " -o " + q(dir / "hn.exr") + " --extent 0.5,0.4");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const std::string key = "corresponds to depth D = ";
    const size_t at = r.output.find(key);
    ASSERT_NE(at, std::string::npos) << r.output;
    const double reported = std::stod(r.output.substr(at + key.size()));
    const auto [lo, hi] = std::minmax_element(in.pixels.begin(), in.pixels.end());
    const double truth = 0.05 * (*hi - *lo);
    std::printf("[cli depth] reported %.5f world units, true %.5f\n", reported, truth);
    EXPECT_NEAR(reported, truth, 0.03 * truth);
    const ImageData norm = read_image((dir / "hn.exr").string());
    EXPECT_EQ(*std::max_element(norm.pixels.begin(), norm.pixels.end()), 1.0f);
}

}  // namespace
}  // namespace relief

namespace relief {
namespace {

// A full disk (simulated by a file size limit: with SIGXFSZ ignored, writes past it fail with
// EFBIG) cuts a PNG off while OIIO's writer still reports success. The write must fail with exit
// 2 and a message, leave no file behind, and never replace a good older output.
TEST(PngWrite, FullDiskIsAnErrorAndKeepsTheOlderFile) {
    const fs::path dir =
        fs::temp_directory_path() / ("relief-fulldisk-" + std::to_string(getpid()));
    fs::create_directories(dir);
    constexpr int kSize = 512;
    std::vector<float> noise(size_t(kSize) * kSize);
    uint32_t state = 12345;
    for (float& v : noise) {
        state = state * 1664525u + 1013904223u;
        v = float(state >> 8) / float(1 << 24);
    }
    write_unorm_image((dir / "h.png").string(), kSize, kSize, {"Y"}, noise.data(), 8);
    const std::string command = "height2normal " + q(dir / "h.png") + " -o " + q(dir / "n.png") +
                                " --depth 0.02 --extent 1,1";
    auto r = run(command);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const auto good = fs::file_size(dir / "n.png");
    ASSERT_GT(good, 64u * 512u) << "the map must be larger than the limit below";
    // 64 blocks of 512 bytes: far less than the map.
    r = test::run_command("bash -c \"trap '' XFSZ; ulimit -f 64; " + std::string(RELIEF_BINARY) +
                          " " + command + "\"");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("n.png: the file came out incomplete"), std::string::npos) << r.output;
    EXPECT_EQ(fs::file_size(dir / "n.png"), good) << "the older map must stay as it was";
    size_t temps = 0;
    for (const auto& e : fs::directory_iterator(dir))
        temps += e.path().filename().string()[0] == '.';
    EXPECT_EQ(temps, 0u) << "no temporary file may stay behind";
    fs::remove_all(dir);
}

}  // namespace
}  // namespace relief
