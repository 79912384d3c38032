// tests/unit/plugin_library_test.cpp: plugin libraries (renderer/shading/plugin_library.h) end
// to end through the `relief` program: where they are found, what `relief plugins` says of them,
// that a scene renders with one exactly as with the built-in plugin of the same maths, and one
// clear message and exit code 2 for every way a library can be wrong. The libraries are built
// from tests/plugin_libraries, each in its own folder under RELIEF_TEST_PLUGIN_DIR.
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "tests/common/run_command.h"

namespace fs = std::filesystem;

namespace {

using relief::test::RunResult;

RunResult run(const std::string& args, const std::string& env = "") {
    return relief::test::run_command(env + (env.empty() ? "" : " ") + RELIEF_BINARY + " " + args);
}

std::string folder(const std::string& name) {
    return std::string(RELIEF_TEST_PLUGIN_DIR) + "/" + name;
}

std::string library(const std::string& name) {
    return fs::canonical(folder(name) + "/lib" + name + ".so").string();
}

fs::path temp_dir() {
    const fs::path dir =
        fs::temp_directory_path() / ("relief-plugin-test-" + std::to_string(getpid()));
    fs::create_directories(dir);
    return dir;
}

std::string quoted(const std::string& s) { return "'" + s + "'"; }

std::vector<float> read_exr(const fs::path& file) {
    auto in = OIIO::ImageInput::open(file.string());
    if (!in) return {};
    const OIIO::ImageSpec& spec = in->spec();
    std::vector<float> pixels(size_t(spec.width) * size_t(spec.height) * 3);
    in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, pixels.data());
    return pixels;
}

/// A sphere on a floor under a sun, with `bsdf` on both; "plugins" lists `plugins` (a JSON array).
std::string scene_text(const std::string& bsdf, const std::string& plugins) {
    return R"({"version": 1, )" + (plugins.empty() ? "" : R"("plugins": )" + plugins + ", ") +
           R"("render": {"width": 48, "height": 32, "spp": 4, "max_depth": 3, "seed": 7},
  "cameras": [{"position": [0, 1.5, 4], "look_at": [0, 0.5, 0], "fov": 40}],
  "lights": [{"type": "sun", "direction": [-0.4, -1, -0.5], "irradiance": 3},
             {"type": "environment", "radiance": 0.3}],
  "materials": {"m": {"bsdf": {"type": ")" +
           bsdf + R"(", "reflectance": [0.6, 0.5, 0.4]}}},
  "objects": [{"shape": "plane", "size": 6, "material": "m"},
              {"shape": "sphere", "radius": 0.6, "material": "m",
               "transform": {"translate": [0, 0.6, 0]}}]})";
}

fs::path write(const fs::path& file, const std::string& text) {
    std::ofstream(file) << text;
    return file;
}

TEST(PluginLibrary, ListedWithTheFileTheyCameFrom) {
    for (const std::string& args : {"--plugins " + quoted(folder("test_matte")) + " plugins",
                                    "plugins --plugins " + quoted(folder("test_matte"))}) {
        const RunResult r = run(args);
        EXPECT_EQ(r.exit_code, 0) << args << ": " << r.output;
        EXPECT_NE(r.output.find("test_matte (bsdf): A test plugin library's Lambertian BSDF\n"
                                "  from: " +
                                library("test_matte")),
                  std::string::npos)
            << r.output;
        EXPECT_NE(r.output.find("diffuse (bsdf): Lambertian (ideal diffuse) reflection\n"
                                "  from: built into Relief"),
                  std::string::npos)
            << r.output;
    }
    // RELIEF_PLUGIN_PATH: colon-separated, empty entries skipped.
    const RunResult env =
        run("plugins", "RELIEF_PLUGIN_PATH=" + quoted("::" + folder("test_matte") + ":"));
    EXPECT_EQ(env.exit_code, 0) << env.output;
    EXPECT_NE(env.output.find("from: " + library("test_matte")), std::string::npos) << env.output;
    // Named twice (the variable and the option): loaded once.
    const RunResult twice = run("--plugins " + quoted(folder("test_matte")) + " plugins",
                                "RELIEF_PLUGIN_PATH=" + quoted(folder("test_matte")));
    EXPECT_EQ(twice.exit_code, 0) << twice.output;
    // Without any: not there, and a scene naming it says what exists.
    EXPECT_EQ(run("plugins").output.find("test_matte"), std::string::npos);
}

TEST(PluginLibrary, ASceneRendersWithItAsWithTheBuiltInOfTheSameMaths) {
    const fs::path dir = temp_dir() / "render";
    fs::create_directories(dir / "scenes");
    // "plugins" relative to the scene file.
    const std::string relative = fs::relative(library("test_matte"), dir / "scenes").string();
    const fs::path with_plugin =
        write(dir / "scenes" / "matte.json", scene_text("test_matte", "[\"" + relative + "\"]"));
    const fs::path builtin = write(dir / "scenes" / "diffuse.json", scene_text("diffuse", ""));
    const RunResult a = run("render " + quoted(with_plugin) + " -o " + quoted(dir / "a.exr"));
    ASSERT_EQ(a.exit_code, 0) << a.output;
    const RunResult b = run("render " + quoted(builtin) + " -o " + quoted(dir / "b.exr"));
    ASSERT_EQ(b.exit_code, 0) << b.output;
    const std::vector<float> pa = read_exr(dir / "a.exr"), pb = read_exr(dir / "b.exr");
    ASSERT_EQ(pa.size(), pb.size());
    ASSERT_FALSE(pa.empty());
    double sum = 0.0, max_diff = 0.0;
    for (size_t i = 0; i < pa.size(); ++i) {
        sum += pa[i];
        max_diff = std::max(max_diff, double(std::abs(pa[i] - pb[i])));
    }
    EXPECT_GT(sum / double(pa.size()), 0.05);  // lit, not black
    // The same samples through the same maths: the same image (the plugin's code is compiled
    // apart from Relief's, with the same floating-point contract; 1e-6 allows a last bit).
    EXPECT_LE(max_diff, 1e-6);
    // Without "plugins" the type is unknown, and the message lists what is known.
    const fs::path without = write(dir / "scenes" / "without.json", scene_text("test_matte", ""));
    const RunResult c = run("render " + quoted(without) + " -o " + quoted(dir / "c.exr"));
    EXPECT_EQ(c.exit_code, 2) << c.output;
    EXPECT_NE(c.output.find("unknown BSDF plugin \"test_matte\""), std::string::npos) << c.output;
}

TEST(PluginLibrary, EveryFaultExitsWithTwoAndOneMessageNamingTheFile) {
    struct Fault {
        std::string name, says;
    };
    for (const Fault& f : std::vector<Fault>{
             {"clash", "its plugin \"normal_map\" has the name of a plugin built into Relief"},
             {"wrong_version", "was built for plugin API version 42 (Relief 9.9.9); this Relief"},
             {"wrong_layout", "another layout fingerprint"},
             {"not_a_plugin", "is not a Relief plugin library: it has no `relief_plugin_library`"},
             {"missing_symbol", "undefined symbol"}}) {
        const RunResult r = run("--plugins " + quoted(folder(f.name)) + " plugins");
        EXPECT_EQ(r.exit_code, 2) << f.name << ": " << r.output;
        EXPECT_NE(r.output.find("relief: error: plugin library " + library(f.name)),
                  std::string::npos)
            << f.name << ": " << r.output;
        EXPECT_NE(r.output.find(f.says), std::string::npos) << f.name << ": " << r.output;
        EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    }
    const RunResult none = run("--plugins /no/such/folder plugins");
    EXPECT_EQ(none.exit_code, 2) << none.output;
    EXPECT_NE(none.output.find("plugin folder /no/such/folder (--plugins): no such folder"),
              std::string::npos)
        << none.output;
    const RunResult env = run("plugins", "RELIEF_PLUGIN_PATH=" + quoted(folder("not_a_plugin")));
    EXPECT_EQ(env.exit_code, 2) << env.output;
    EXPECT_NE(env.output.find("(RELIEF_PLUGIN_PATH) is not a Relief plugin library"),
              std::string::npos)
        << env.output;

    // In a scene file: the JSON path of the entry, for a missing file, a bad library and a
    // value that is no file name.
    const fs::path dir = temp_dir() / "faults";
    fs::create_directories(dir);
    const fs::path scene =
        write(dir / "bad.json",
              scene_text("diffuse", "[\"missing.so\", \"" + library("wrong_version") + "\", 3]"));
    const RunResult s = run("render " + quoted(scene) + " -o " + quoted(dir / "x.exr"));
    EXPECT_EQ(s.exit_code, 2) << s.output;
    for (const std::string& says :
         {std::string("plugins[0]"), std::string("missing.so: no such file"),
          std::string("plugins[1]"), std::string("built for plugin API version 42"),
          std::string("plugins[2]"), std::string("expected a plugin library file (a string)")})
        EXPECT_NE(s.output.find(says), std::string::npos) << says << "\n" << s.output;
    EXPECT_FALSE(fs::exists(dir / "x.exr"));
    const fs::path not_list = write(dir / "not_list.json", scene_text("diffuse", "\"a.so\""));
    const RunResult l = run("render " + quoted(not_list) + " -o " + quoted(dir / "y.exr"));
    EXPECT_EQ(l.exit_code, 2) << l.output;
    EXPECT_NE(l.output.find("expected an array of plugin library files"), std::string::npos)
        << l.output;
}

// `relief plugins --check` (renderer/conformance/plugin_checks.h): every built-in plugin passes,
// and each check catches the fault made for it (tests/plugin_libraries/broken.cpp), and only that
// one, so a check that cannot fail would show here.
TEST(PluginChecks, EveryBuiltInPluginPasses) {
    const RunResult r = run("plugins --check");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    for (const char* name : {"bump_map", "detail_blend", "diffuse", "displacement", "gltf_pbr",
                             "normal_map", "parallax"})
        EXPECT_NE(
            r.output.find(std::string(name) + std::string(16 - std::strlen(name), ' ') + " passed"),
            std::string::npos)
            << name << "\n"
            << r.output;
    EXPECT_NE(r.output.find("plugin(s) checked, 0 failed"), std::string::npos) << r.output;
}

TEST(PluginChecks, EachBrokenPluginFailsTheCheckItBreaks) {
    struct Case {
        std::string plugin, check, says;
    };
    const std::vector<std::string> checks = {"finite (",   "consistent (", "reciprocal (",
                                             "energy (",   "chi-square (", "hemisphere (",
                                             "identity (", "modes:"};
    for (const Case& c : std::vector<Case>{
             {"energy_gain", "energy (", "reflects 1.35 +- "},
             {"wrong_sampler", "chi-square (", "sample() does not draw the density pdf() gives"},
             {"one_way", "reciprocal (", "but the reverse is"},
             {"lopsided", "finite (", "(length 2)"}}) {
        const RunResult r =
            run("--plugins " + quoted(folder("broken")) + " plugins --check " + c.plugin);
        EXPECT_EQ(r.exit_code, 1) << c.plugin << ": " << r.output;
        EXPECT_NE(r.output.find(c.plugin + std::string(16 - c.plugin.size(), ' ') + " FAILED"),
                  std::string::npos)
            << r.output;
        EXPECT_NE(r.output.find(c.check), std::string::npos) << c.plugin << ": " << r.output;
        EXPECT_NE(r.output.find(c.says), std::string::npos) << c.plugin << ": " << r.output;
        for (const std::string& other : checks) {
            if (other == c.check || (c.plugin == "lopsided" && other == "identity (")) continue;
            EXPECT_EQ(r.output.find("    " + other), std::string::npos)
                << c.plugin << " fails " << other << " too:\n"
                << r.output;
        }
        EXPECT_NE(r.output.find("1 plugin(s) checked, 1 failed"), std::string::npos) << r.output;
    }
    // lopsided ignores its strength: no identity at 0 either.
    const RunResult l = run("--plugins " + quoted(folder("broken")) + " plugins --check lopsided");
    EXPECT_NE(l.output.find("identity (strength = 0 (defaults)): 360 shading points changed"),
              std::string::npos)
        << l.output;
    const RunResult unknown = run("plugins --check no_such_plugin");
    EXPECT_EQ(unknown.exit_code, 2) << unknown.output;
    EXPECT_NE(unknown.output.find("no plugin \"no_such_plugin\" to check; expected one of"),
              std::string::npos)
        << unknown.output;
    EXPECT_EQ(run("plugins diffuse").exit_code, 2);  // a name without --check
}

}  // namespace
