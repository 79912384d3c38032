// tests/unit/cli_test.cpp: the `relief` program end to end: exit codes, messages, outputs.
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "renderer/film/film.h"
#include "renderer/scene/gltf_writer.h"
#include "renderer/scene/shapes.h"
#include "renderer/shading/plugin_docs.h"
#include "tests/common/run_command.h"

namespace fs = std::filesystem;

namespace {

using relief::test::RunResult;

RunResult run(const std::string& args) {
    return relief::test::run_command(std::string(RELIEF_BINARY) + " " + args);
}

fs::path temp_dir() {
    const fs::path dir =
        fs::temp_directory_path() / ("relief-cli-test-" + std::to_string(getpid()));
    fs::create_directories(dir);
    return dir;
}

std::vector<fs::path> bad_files() {
    std::vector<fs::path> out;
    const fs::path root = fs::path(RELIEF_FIXTURES_DIR) / "bad";
    if (!fs::exists(root)) return out;
    for (const auto& e : fs::recursive_directory_iterator(root)) {
        const std::string ext = e.path().extension().string();
        if (e.is_regular_file() &&
            (ext == ".json" || ext == ".gltf" || ext == ".glb" || ext == ".obj" || ext == ".ply"))
            out.push_back(e.path());
    }
    std::sort(out.begin(), out.end());
    return out;
}

TEST(Cli, HelpOnEverySubcommand) {
    for (const char* sub : {"render", "compare", "diff", "plugins", "bench", "tangents", "lint",
                            "height2normal", "normal2height", "merge"}) {
        const RunResult r = run(std::string(sub) + " --help");
        EXPECT_EQ(r.exit_code, 0) << sub << ": " << r.output;
        EXPECT_NE(r.output.find("Usage"), std::string::npos) << sub;
    }
}

TEST(Cli, UsageErrorsExitWithTwo) {
    EXPECT_EQ(run("").exit_code, 2);
    EXPECT_EQ(run("no-such-command").exit_code, 2);
    const RunResult typo = run("rendr x.json");
    EXPECT_EQ(typo.exit_code, 2);
    EXPECT_NE(typo.output.find("unknown command \"rendr\"; expected one of "), std::string::npos)
        << typo.output;
    EXPECT_NE(typo.output.find("did you mean \"render\"?"), std::string::npos) << typo.output;
    EXPECT_EQ(run("render").exit_code, 2);  // scene and -o are required
    EXPECT_EQ(run("render x.json -o y.exr --spp 0").exit_code, 2);
    EXPECT_EQ(run("render x.json -o y.exr --integrator magic").exit_code, 2);
    const std::string demo = std::string(RELIEF_SOURCE_DIR) + "/scenes/demo.json";
    const RunResult huge = run("render '" + demo + "' -o '" + (temp_dir() / "huge.exr").string() +
                               "' --width 16384 --height 16385");
    EXPECT_EQ(huge.exit_code, 2) << huge.output;
    // 16384 x 16384 renders (in bands); one more row is refused where the option is read.
    EXPECT_NE(huge.output.find("16384"), std::string::npos) << huge.output;
    // Options outside what the scene file allows for the same setting, and NaNs, which pass
    // range checks that only compare.
    const std::string small = "render '" + demo + "' -o '" + (temp_dir() / "small.exr").string() +
                              "' --width 8 --height 8 --spp 1 ";
    for (const char* bad : {"--exposure nan", "--exposure inf", "--exposure 1e300"})
        EXPECT_EQ(run(small + bad).exit_code, 2) << bad;
    const std::string image =
        std::string(RELIEF_SOURCE_DIR) + "/docs/images/cycles-lamps-side-by-side.png";
    EXPECT_EQ(run("diff '" + image + "' '" + image + "' --fail-above nan").exit_code, 2);
}

// Every file of the bad-input corpus gets exit code 2 and one message naming the file; the
// renderer never crashes on it and writes no output.
TEST(Cli, BadInputCorpusExitsWithTwoAndNamesTheFile) {
    const auto files = bad_files();
    if (files.empty()) GTEST_SKIP() << "no bad-input corpus under tests/fixtures/bad";
    const fs::path out = temp_dir() / "bad.exr";
    for (const fs::path& f : files) {
        const RunResult r = run("render '" + f.string() + "' -o '" + out.string() + "' --quiet");
        EXPECT_EQ(r.exit_code, 2) << f << "\n" << r.output;
        EXPECT_NE(r.output.find(f.filename().string()), std::string::npos)
            << f << ": the message must name the file\n"
            << r.output;
        EXPECT_EQ(r.output.find("terminate"), std::string::npos) << r.output;
        EXPECT_FALSE(fs::exists(out)) << f;
    }
}

TEST(Cli, MissingSceneFileIsExitTwo) {
    const RunResult r =
        run("render /nonexistent/scene.json -o '" + (temp_dir() / "never.exr").string() + "'");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.output.find("/nonexistent/scene.json"), std::string::npos) << r.output;
}

// Renders the demo scene small, checks the layered EXR and the PNG, then checks `relief diff`:
// identical images give RMSE 0 and exit 0; --fail-above below the real error gives exit 1.
TEST(Cli, RenderWritesLayeredExrAndDiffThresholds) {
    const fs::path dir = temp_dir();
    const std::string scene = std::string(RELIEF_SOURCE_DIR) + "/scenes/demo.json";
    const fs::path a = dir / "a.exr", b = dir / "b.exr";
    RunResult r = run("render '" + scene + "' -o '" + a.string() +
                      "' --width 48 --height 32 --spp 2 --seed 1");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("rays/s"), std::string::npos) << "summary line: " << r.output;
    EXPECT_TRUE(fs::exists(a));
    EXPECT_TRUE(fs::exists(dir / "a.png"));
    {
        // The layers issue 2 asks for, and a header recording what made the image.
        auto in = OIIO::ImageInput::open(a.string());
        ASSERT_TRUE(in) << OIIO::geterror();
        const OIIO::ImageSpec& spec = in->spec();
        EXPECT_EQ(spec.width, 48);
        EXPECT_EQ(spec.height, 32);
        for (const char* c :
             {"R",          "G",           "B",           "A",           "normal.X",   "normal.Y",
              "normal.Z",   "geonormal.X", "geonormal.Y", "geonormal.Z", "tangent.X",  "tangent.Y",
              "tangent.Z",  "uv.U",        "uv.V",        "depth.Z",     "position.X", "position.Y",
              "position.Z", "albedo.R",    "albedo.G",    "albedo.B"})
            EXPECT_NE(std::find(spec.channelnames.begin(), spec.channelnames.end(), c),
                      spec.channelnames.end())
                << "no channel " << c;
        EXPECT_EQ(spec.get_string_attribute("relief:scene"), scene);
        EXPECT_EQ(spec.get_string_attribute("relief:detail"), "as-authored");
        EXPECT_EQ(spec.get_string_attribute("relief:integrator"), "path");
        EXPECT_EQ(spec.get_string_attribute("relief:spp"), "2");
        EXPECT_EQ(spec.get_string_attribute("relief:seed"), "1");
        EXPECT_EQ(spec.get_string_attribute("relief:resolution"), "48x32");
        EXPECT_GE(std::stod(spec.get_string_attribute("relief:render_seconds", "-1")), 0.0);
        EXPECT_FALSE(spec.get_string_attribute("relief:version").empty());
        // Half by default, but position and depth are always 32-bit float.
        EXPECT_EQ(spec.channelformat(spec.channelindex("R")), OIIO::TypeDesc::HALF);
        EXPECT_EQ(spec.channelformat(spec.channelindex("normal.X")), OIIO::TypeDesc::HALF);
        EXPECT_EQ(spec.channelformat(spec.channelindex("position.X")), OIIO::TypeDesc::FLOAT);
        EXPECT_EQ(spec.channelformat(spec.channelindex("depth.Z")), OIIO::TypeDesc::FLOAT);
        EXPECT_EQ(spec.get_string_attribute("relief:background"), "env");
    }
    {
        const fs::path f = dir / "float.exr";
        ASSERT_EQ(run("render '" + scene + "' -o '" + f.string() +
                      "' --width 8 --height 8 --spp 1 --float -q")
                      .exit_code,
                  0);
        auto in = OIIO::ImageInput::open(f.string());
        ASSERT_TRUE(in) << OIIO::geterror();
        EXPECT_EQ(in->spec().format, OIIO::TypeDesc::FLOAT);
    }
    r = run("render '" + scene + "' -o '" + b.string() +
            "' --width 48 --height 32 --spp 2 --seed 2 -q");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_TRUE(r.output.empty()) << "--quiet prints nothing: " << r.output;

    r = run("diff '" + a.string() + "' '" + a.string() + "' --layers beauty,normal,depth --json");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("\"rmse\": 0,"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("\"hdr_flip\": null"), std::string::npos)
        << "FLIP compares colour only: " << r.output;
    r = run("diff '" + a.string() + "' '" + a.string() + "' --json");
    EXPECT_NE(r.output.find("\"hdr_flip\": 0.000000"), std::string::npos) << r.output;
    r = run("diff '" + a.string() + "' '" + b.string() + "' --metric flip --fail-above 1e-9");
    EXPECT_EQ(r.exit_code, 1) << "different seeds differ perceptibly: " << r.output;
    EXPECT_NE(r.output.find("HDR-FLIP"), std::string::npos) << r.output;
    r = run("diff '" + a.string() + "' '" + b.string() +
            "' --layers normal --metric flip --fail-above 1");
    EXPECT_EQ(r.exit_code, 2) << "FLIP of a non-colour layer is refused: " << r.output;

    r = run("diff '" + a.string() + "' '" + b.string() + "' --fail-above 1e-9");
    EXPECT_EQ(r.exit_code, 1) << "different seeds differ: " << r.output;
    r = run("diff '" + a.string() + "' '" + b.string() + "' --fail-above 1e9 -o '" +
            (dir / "err.exr").string() + "'");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_TRUE(fs::exists(dir / "err.exr"));
    EXPECT_TRUE(fs::exists(dir / "err.png"));
    r = run("diff '" + a.string() + "' '" + b.string() + "' --layers nosuchlayer");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    // The error image must not replace an input, nor its heat map an input's PNG.
    const auto size = fs::file_size(a);
    r = run("diff '" + a.string() + "' '" + b.string() + "' -o '" + a.string() + "'");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("refusing to overwrite it"), std::string::npos) << r.output;
    EXPECT_EQ(fs::file_size(a), size);
    r = run("diff '" + b.string() + "' '" + (dir / "a.png").string() + "' -o '" +
            (dir / "a.exr").string() + "'");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_EQ(fs::file_size(a), size);
    fs::remove_all(dir);
}

// `relief bench` reports the path tracer next to raw traversal of the same rays, round by
// round: one line per round on stderr, the ray counts, and the ratio of the best times with the
// median and range of the rounds' ratios. The raw replays must find the same hits one by one as
// in packets, up to the rays that graze a triangle edge (Embree's packet and single-ray tests
// round differently; a couple of rays in a million, and none in this scene on this machine).
// More threads than the machine runs at once: Relief says how many it uses, and TBB (which
// would cap the arena anyway) has nothing to warn about. 1024 is the option's maximum.
TEST(Cli, MoreThreadsThanTheMachineRunsAreCappedWithANote) {
    const fs::path dir = temp_dir();
    const std::string scene = std::string(RELIEF_SOURCE_DIR) + "/scenes/demo.json";
    const std::string out = (dir / "threads.exr").string();
    RunResult r = run("render '" + scene + "' -o '" + out +
                      "' --width 16 --height 16 --spp 1 --threads 1024");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("--threads 1024 is more than the "), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("TBB"), std::string::npos) << r.output;
    r = run("render '" + scene + "' -o '" + out +
            "' --width 16 --height 16 --spp 1 --threads 1024 -q");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_TRUE(r.output.empty()) << "--quiet prints nothing: " << r.output;
    fs::remove_all(dir);
}

// `relief bench --suite` tables every subject scene: the brick plane in five detail modes, the
// glTF asset, flat and dense, one row each (without the shared assets the brick and glTF rows
// say `skipped` and name the file they could not read). On the brick plane the normal map reads
// one texture per vertex and bump three heights, the counts the lookups column reports. A
// scene with --suite, or neither, is a usage error.
TEST(Cli, BenchSuiteTablesEverySubjectScene) {
    const RunResult r =
        run("bench --suite --no-peers --repeats 1 --width 16 --height 16 --spp 1 -q");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("| scene | mode | Relief s |"), std::string::npos) << r.output;
    const auto rows = [&](const std::string& start) {
        int n = 0;
        for (size_t at = r.output.find(start); at != std::string::npos;
             at = r.output.find(start, at + 1))
            ++n;
        return n;
    };
    EXPECT_EQ(rows("| bricks_detail.json | "), 5) << r.output;
    EXPECT_EQ(rows("| gltf_mirror.json | "), 1) << r.output;
    EXPECT_EQ(rows("| flat.json | "), 1) << r.output;
    EXPECT_EQ(rows("| dense.json | "), 1) << r.output;
    EXPECT_EQ(r.output.find("| flat.json | as authored | skipped"), std::string::npos) << r.output;
    if (r.output.find("| bricks_detail.json | none | skipped") != std::string::npos) {
        std::printf("shared assets absent: the brick rows are skipped\n");
        EXPECT_NE(r.output.find("Bricks061"), std::string::npos) << "names the file: " << r.output;
    } else {
        EXPECT_NE(r.output.find("| bricks_detail.json | normal | "), std::string::npos);
        const size_t normal = r.output.find("| bricks_detail.json | normal | ");
        const std::string row = r.output.substr(normal, r.output.find('\n', normal) - normal);
        EXPECT_NE(row.find("| 1.00 |"), std::string::npos) << row;
        const size_t bump = r.output.find("| bricks_detail.json | bump | ");
        const std::string bump_row = r.output.substr(bump, r.output.find('\n', bump) - bump);
        EXPECT_NE(bump_row.find("| 3.00 |"), std::string::npos) << bump_row;
    }
    const std::string scene = std::string(RELIEF_SOURCE_DIR) + "/scenes/bench/flat.json";
    EXPECT_EQ(run("bench --suite '" + scene + "' --no-peers").exit_code, 2);
    EXPECT_EQ(run("bench --no-peers").exit_code, 2);
}

TEST(Cli, BenchReportsRoundsAndTheSameHitsOneByOneAndInPackets) {
    const std::string scene = std::string(RELIEF_SOURCE_DIR) + "/scenes/bench/flat.json";
    const RunResult r = run("bench '" + scene + "' --width 32 --height 32 --spp 4 --repeats 3");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    for (const char* line : {"bench: round 1:", "bench: round 3:", "path tracer ", "raw Embree ",
                             "raw, as packets ", "ratio by round   median "})
        EXPECT_NE(r.output.find(line), std::string::npos) << line << " in " << r.output;
    EXPECT_EQ(r.output.find("bench: round 4:"), std::string::npos) << r.output;
    // "... (same N rays one by one, H hits)" and "... (the path tracer's packets, H hits)".
    const auto hits_after = [&](const std::string& key) {
        const size_t at = r.output.find(key);
        if (at == std::string::npos) return -1.0;
        const size_t open = r.output.find(", ", r.output.find('(', at));
        return std::stod(r.output.substr(open + 2));
    };
    const double one_by_one = hits_after("raw Embree "),
                 in_packets = hits_after("raw, as packets ");
    EXPECT_GT(one_by_one, 1000.0) << r.output;
    EXPECT_NEAR(one_by_one, in_packets, std::max(2.0, 1e-4 * one_by_one)) << r.output;
}

// A failing render must leave an existing result untouched.
TEST(Cli, FailedRenderKeepsExistingOutput) {
    const fs::path dir = temp_dir();
    const fs::path out = dir / "keep.exr";
    { std::ofstream(out) << "previous result"; }
    const RunResult r = run("render /nonexistent.gltf -o '" + out.string() + "'");
    EXPECT_EQ(r.exit_code, 2);
    std::ifstream in(out);
    std::stringstream ss;
    ss << in.rdbuf();
    EXPECT_EQ(ss.str(), "previous result");
    fs::remove_all(dir);
}

// An output that cannot be written stops the run before it renders, and nothing is written:
// the PNG preview's path is a folder, so the EXR beside it must not appear either.
TEST(Cli, UnwritableOutputIsRefusedBeforeRendering) {
    const fs::path dir = temp_dir();
    fs::create_directories(dir / "out.png");
    const std::string scene = std::string(RELIEF_SOURCE_DIR) + "/scenes/demo.json";
    RunResult r = run("render '" + scene + "' -o '" + (dir / "out.exr").string() +
                      "' --width 8 --height 8 --spp 1");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("out.png: cannot write it: it exists and is not a regular file"),
              std::string::npos)
        << r.output;
    EXPECT_EQ(r.output.find("rays/s"), std::string::npos) << "it rendered first: " << r.output;
    EXPECT_FALSE(fs::exists(dir / "out.exr"));
    r = run("render '" + scene + "' -o '" + (dir / "nowhere" / "out.exr").string() + "'");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("does not exist"), std::string::npos) << r.output;
    fs::remove_all(dir);
}

namespace {
/// A small float EXR of `channels` channels, every value `value` but the first, `first`.
void write_test_exr(const fs::path& path, int channels, float value, float first) {
    auto out = OIIO::ImageOutput::create(path.string());
    ASSERT_TRUE(out);
    std::vector<float> pixels(8 * 4 * size_t(channels), value);
    pixels[0] = first;
    ASSERT_TRUE(out->open(path.string(), OIIO::ImageSpec(8, 4, channels, OIIO::TypeDesc::FLOAT)));
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, pixels.data()));
    out->close();
}
}  // namespace

// Found by a second fuzzing pass: values no image layer, height map or environment can hold.
TEST(Cli, ValuesOutOfTheirRangeInImagesAreRefusedOrKept) {
    const fs::path dir = temp_dir();
    const std::string head = R"({"cameras": [{"position": [0, 1.5, 2.5], "look_at": [0, 0, 0]}],
        "materials": {"m": {"bsdf": {"type": "diffuse"}DETAIL}},
        "objects": [{"shape": "plane", "size": 2, "material": "m"}], "lights": [LIGHT]})";
    auto scene = [&](const std::string& name, const std::string& detail, const std::string& light) {
        std::string text = head;
        text.replace(text.find("DETAIL"), 6, detail);
        text.replace(text.find("LIGHT"), 5, light);
        std::ofstream(dir / name) << text;
        return "render '" + (dir / name).string() + "' -o '" + (dir / "out.exr").string() +
               "' --width 8 --height 8 --spp 1 -q";
    };
    // A float height map's 1e20 sent parallax rays Embree aborts on: heights are in [0, 1].
    write_test_exr(dir / "height.exr", 1, 0.5f, 1e20f);
    RunResult r =
        run(scene("parallax.json",
                  R"(, "detail": [{"type": "parallax", "height": {"texture": "height.exr"}}])",
                  R"({"type": "sun", "direction": [0, -1, 0]})"));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("texel at (0, 0) is 100000002004087734272"), std::string::npos)
        << r.output;
    // Negative or NaN radiance in an environment map was rendered (NaN samples, negative
    // pixels): refused with the texel.
    for (const float bad : {-5.0f, std::numeric_limits<float>::quiet_NaN()}) {
        write_test_exr(dir / "sky.exr", 3, 0.5f, bad);
        r = run(scene("sky.json", "", R"({"type": "environment", "file": "sky.exr"})"));
        EXPECT_EQ(r.exit_code, 2) << r.output;
        EXPECT_NE(r.output.find("sky.exr: environment texel (0, 0) has"), std::string::npos)
            << r.output;
    }
    // Half floats end at 65504: a depth of 99 km was written as infinity. Such a layer is
    // written as float, the others stay half.
    std::ofstream(dir / "far.json") << R"({"cameras": [{"position": [0, 70000, 70000],
        "look_at": [0, 0, 0]}], "materials": {"m": {"bsdf": {"type": "diffuse"}}},
        "objects": [{"shape": "plane", "size": 400000, "material": "m"}],
        "lights": [{"type": "sun", "direction": [0, -1, 0]}]})";
    r = run("render '" + (dir / "far.json").string() + "' -o '" + (dir / "far.exr").string() +
            "' --width 8 --height 8 --spp 1 -q");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    auto in = OIIO::ImageInput::open((dir / "far.exr").string());
    ASSERT_TRUE(in);
    const OIIO::ImageSpec spec = in->spec();
    std::vector<float> pixels(size_t(spec.image_pixels()) * spec.nchannels);
    ASSERT_TRUE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, pixels.data()));
    const int depth = spec.channelindex("depth.Z");
    ASSERT_GE(depth, 0);
    EXPECT_EQ(spec.channelformat(depth), OIIO::TypeDesc::FLOAT);
    EXPECT_EQ(spec.channelformat(0), OIIO::TypeDesc::HALF);  // beauty R
    for (size_t i = 0; i < size_t(spec.image_pixels()); ++i)
        EXPECT_TRUE(std::isfinite(pixels[i * spec.nchannels + size_t(depth)])) << i;
    EXPECT_GT(pixels[size_t(depth)], 65504.0f);
    fs::remove_all(dir);
}

// docs/plugins.md is generated from the schemas; it must match them exactly.
TEST(Cli, PluginDocsAreInSyncWithSchemas) {
    const fs::path doc = fs::path(RELIEF_SOURCE_DIR) / "docs/plugins.md";
    std::ifstream in(doc);
    ASSERT_TRUE(in) << doc;
    std::stringstream ss;
    ss << in.rdbuf();
    EXPECT_EQ(ss.str(), relief::plugins_markdown())
        << "regenerate with: build/tools/relief plugins --markdown > docs/plugins.md";
    const RunResult r = run("plugins");
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_NE(r.output.find("gltf_pbr"), std::string::npos);
    EXPECT_NE(r.output.find("diffuse"), std::string::npos);
}

// An output never replaces an input: with -o DIR/T.exr the preview is DIR/T.png, and a model
// whose normal texture is DIR/T.png must be refused (exit 2, naming it) before anything is
// written, and the texture left as it was. The same for relief export onto its own source.
TEST(Cli, AnOutputThatIsAnInputIsRefused) {
    const fs::path dir = temp_dir() / "output-is-input";
    fs::create_directories(dir);
    std::vector<float> flat(16 * 16 * 3);
    for (size_t i = 0; i < flat.size(); ++i) flat[i] = i % 3 == 2 ? 1.0f : 0.5f;
    relief::write_unorm_image((dir / "T.png").string(), 16, 16, {"R", "G", "B"}, flat.data(), 8);
    relief::GltfWriteMaterial material;
    material.normal_texture = "T.png";
    relief::write_gltf({relief::make_plane(1.0f, 1)}, (dir / "T.gltf").string(), &material);
    const auto before = fs::file_size(dir / "T.png");
    const RunResult r = run("render '" + (dir / "T.gltf").string() + "' -o '" +
                            (dir / "T.exr").string() + "' --width 16 --height 16 --spp 1 -q");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("T.png: the output is the input file"), std::string::npos) << r.output;
    EXPECT_EQ(fs::file_size(dir / "T.png"), before);
    EXPECT_FALSE(fs::exists(dir / "T.exr")) << "nothing may be written";
    // --no-png writes no preview, so the same render is fine.
    EXPECT_EQ(run("render '" + (dir / "T.gltf").string() + "' -o '" + (dir / "T.exr").string() +
                  "' --width 16 --height 16 --spp 1 -q --no-png")
                  .exit_code,
              0);
    const RunResult e =
        run("export '" + (dir / "T.gltf").string() + "' -o '" + (dir / "T.gltf").string() + "'");
    EXPECT_EQ(e.exit_code, 2) << e.output;
    fs::remove_all(dir);
}

}  // namespace

namespace {

// The rough edges a new user hit, each with its fix: an option's typo gets the closest option,
// lint on an OBJ says what it reads, diff reports SSIM and tests it, a failed Slurm submission
// exits 3 (not 1, the code of a failed threshold).
TEST(Cli, TyposGetTheClosestOption) {
    const RunResult sp = run("render x.json -o y.exr --sp 16");
    EXPECT_EQ(sp.exit_code, 2);
    EXPECT_NE(sp.output.find("unknown option --sp for `relief render` (did you mean --spp?)"),
              std::string::npos)
        << sp.output;
    const RunResult layers = run("diff a.exr b.exr --layrs normal");
    EXPECT_EQ(layers.exit_code, 2);
    EXPECT_NE(layers.output.find("(did you mean --layers?)"), std::string::npos) << layers.output;
}

TEST(Cli, LintSaysWhatItReads) {
    const std::string obj = std::string(RELIEF_FIXTURES_DIR) + "/mesh/tile.obj";
    const RunResult r = run("lint '" + obj + "'");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.output.find("tile.obj: relief lint reads glTF files (.gltf, .glb); an OBJ or PLY "
                            "file is checked as `relief render` loads it"),
              std::string::npos)
        << r.output;
    EXPECT_EQ(r.output.find("JSON"), std::string::npos) << r.output;
}

TEST(Cli, DiffReportsSsimAndTestsItFromBelow) {
    const fs::path dir = temp_dir();
    const std::string a = (dir / "ssim_a.exr").string(), b = (dir / "ssim_b.exr").string();
    std::vector<float> pa(32 * 32 * 3), pb(32 * 32 * 3);
    for (size_t i = 0; i < pa.size(); ++i) {
        pa[i] = float((i / 3) % 32) / 32.0f;
        pb[i] = pa[i] + (i % 7 == 0 ? 0.2f : 0.0f);
    }
    relief::write_float_image(a, 32, 32, {"R", "G", "B"}, pa.data());
    relief::write_float_image(b, 32, 32, {"R", "G", "B"}, pb.data());
    const RunResult same = run("diff '" + a + "' '" + a + "' --json");
    EXPECT_EQ(same.exit_code, 0) << same.output;
    EXPECT_NE(same.output.find("\"ssim\": 1.0"), std::string::npos) << same.output;
    const RunResult differ = run("diff '" + b + "' '" + a + "'");
    EXPECT_NE(differ.output.find("SSIM "), std::string::npos) << differ.output;
    EXPECT_EQ(run("diff '" + b + "' '" + a + "' --metric ssim-below --fail-above 0.999").exit_code,
              1);
    EXPECT_EQ(run("diff '" + b + "' '" + a + "' --metric ssim-below --fail-above 0.1").exit_code,
              0);
}

TEST(Cli, AFailedSlurmSubmissionExitsThree) {
    // A stand-in sbatch that fails as a cancelled job array does (--wait returns its code).
    const fs::path bin = temp_dir() / "fake-slurm";
    fs::create_directories(bin);
    std::ofstream(bin / "sbatch") << "#!/bin/sh\necho 'sbatch: error: Job cancelled' >&2\nexit 1\n";
    fs::permissions(bin / "sbatch", fs::perms::owner_all);
    const std::string script = std::string(RELIEF_SOURCE_DIR) + "/scripts/slurm/compare.sh";
    const std::string scene = std::string(RELIEF_SOURCE_DIR) + "/scenes/compare/brick_plane.json";
    const RunResult r = relief::test::run_command(
        "PATH='" + bin.string() + "':$PATH '" + script + "' --relief " + RELIEF_BINARY + " '" +
        scene + "' '" + (temp_dir() / "slurm-out").string() + "'");
    EXPECT_EQ(r.exit_code, 3) << r.output;
    EXPECT_NE(r.output.find("sbatch refused the job array (exit 1)"), std::string::npos)
        << r.output;
}

}  // namespace
