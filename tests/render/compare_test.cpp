// tests/render/compare_test.cpp: `relief compare` end to end: the sweep's cameras, every output
// and its schema, resuming, identity, the expected ordering of the techniques, --fail-above,
// bad input, and the report in a real browser (headless Chromium).
#include "renderer/compare/compare.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <glm/gtc/matrix_transform.hpp>
#include <iostream>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>

#include "renderer/compare/sweep.h"
#include "tests/common/run_command.h"

namespace fs = std::filesystem;
using namespace relief;

namespace {

test::RunResult relief_cmd(const std::string& args) {
    return test::run_command(std::string(RELIEF_BINARY) + " " + args);
}

fs::path temp_dir(const std::string& name) {
    const fs::path dir =
        fs::temp_directory_path() / ("relief-compare-test-" + std::to_string(getpid())) / name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

std::string scene(const std::string& name) {
    return std::string(RELIEF_SOURCE_DIR) + "/scenes/compare/" + name + ".json";
}

nlohmann::json read_json(const fs::path& p) {
    std::ifstream in(p);
    return nlohmann::json::parse(in);
}

/// The value of one metric row, NaN when absent.
double metric(const nlohmann::json& j, const std::string& mode, const std::string& camera,
              const std::string& region, const std::string& name) {
    for (const auto& r : j["rows"])
        if (r["mode"] == mode && r["camera"] == camera && r["region"] == region &&
            r["metric"] == name)
            return r["value"].get<double>();
    return std::nan("");
}

/// The rows without the timings (which a re-rendered unit changes).
nlohmann::json image_rows(const nlohmann::json& j) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& r : j["rows"])
        if (r["metric"] != "render_seconds" && r["metric"] != "build_seconds") out.push_back(r);
    return out;
}

int count_lines(const std::string& text, const std::string& needle) {
    int n = 0;
    for (size_t p = text.find(needle); p != std::string::npos; p = text.find(needle, p + 1)) ++n;
    return n;
}

}  // namespace

TEST(CompareSweep, CamerasOrbitTheTargetAtTheBaseDistance) {
    Scene s;
    Camera base;
    base.camera_to_world = glm::inverse(glm::lookAt(vec3(3, 1, 4), vec3(1, 0, 0), vec3(0, 1, 0)));
    base.focus_distance = glm::length(vec3(2, 1, 4));
    const Orbit o = orbit_of(base, s);
    EXPECT_NEAR(glm::length(o.target - vec3(1, 0, 0)), 0.0f, 1e-5f);
    EXPECT_NEAR(o.azimuth, glm::degrees(std::atan2(2.0f, 4.0f)), 1e-3f);
    const std::vector<SweepCamera> cams = make_sweep(o, {90, 45, 5, 0}, {0, 30});
    ASSERT_EQ(cams.size(), 8u);
    EXPECT_EQ(cams[0].name, "e90_a0");
    EXPECT_EQ(cams[5].name, "e5_a30");
    for (const SweepCamera& c : cams) {
        const vec3 eye(c.camera.camera_to_world[3]);
        const vec3 forward = -vec3(c.camera.camera_to_world[2]);
        EXPECT_NEAR(glm::length(eye - o.target), o.distance, 1e-4f) << c.name;
        // The image centre looks at the target.
        EXPECT_NEAR(glm::length(glm::cross(glm::normalize(o.target - eye), forward)), 0.0f, 1e-5f);
        // Elevation is the angle above the target's horizon.
        EXPECT_NEAR(glm::degrees(std::asin((eye.y - o.target.y) / o.distance)), c.elevation, 1e-2f);
        // The azimuth offset turns about +Y from the base camera's azimuth.
        if (c.elevation < 89.0f) {
            const float az = glm::degrees(std::atan2(eye.x - o.target.x, eye.z - o.target.z));
            EXPECT_NEAR(std::remainder(az - o.azimuth - c.azimuth, 360.0f), 0.0f, 1e-2f);
        }
        // The image's up stays upright (or, looking down, points away from the viewer).
        const vec3 up(c.camera.camera_to_world[1]);
        EXPECT_GE(up.y, -1e-5f) << c.name;
    }
    EXPECT_THROW(make_sweep(o, {95}, {0}), std::exception);
}

TEST(Compare, WritesEveryOutputWithItsSchemaAndResumes) {
    const fs::path out = temp_dir("outputs");
    const std::string args = scene("brick_plane") + " -o " + out.string() +
                             " --modes none,normal,pom --elevations 60,30 --size 64x64 --spp 2";
    const test::RunResult first = relief_cmd("compare " + args);
    ASSERT_EQ(first.exit_code, 0) << first.output;
    // 4 modes x 2 cameras, and the reference check's coarse and reseeded renders.
    EXPECT_EQ(count_lines(first.output, "relief compare: rendered "), 10) << first.output;
    EXPECT_NE(first.output.find("report: "), std::string::npos);
    for (const char* f : {"metrics.csv", "metrics.json", "report.html"})
        EXPECT_TRUE(fs::is_regular_file(out / f)) << f;
    for (const char* mode : {"displacement", "none", "normal", "pom"})
        for (const char* cam : {"e60_a0", "e30_a0"}) {
            const fs::path stem = out / "renders" / mode / cam;
            EXPECT_TRUE(fs::is_regular_file(stem.string() + ".exr")) << stem;
            EXPECT_TRUE(fs::is_regular_file(stem.string() + ".png")) << stem;
            if (std::string(mode) == "displacement") continue;
            const std::string name = std::string(mode) + "_" + cam + ".png";
            EXPECT_TRUE(fs::is_regular_file(out / "heatmaps" / name)) << name;
            EXPECT_TRUE(fs::is_regular_file(out / "silhouettes" / name)) << name;
        }

    // The documented schema: one row per (mode, camera, region, metric), every value finite.
    const nlohmann::json j = read_json(out / "metrics.json");
    EXPECT_EQ(j["schema"], "relief-compare/1");
    EXPECT_EQ(j["reference"], "displacement");
    EXPECT_EQ(j["settings"]["width"], 64);
    EXPECT_EQ(j["settings"]["spp"], 2);
    ASSERT_EQ(j["cameras"].size(), 2u);
    EXPECT_EQ(j["cameras"][1]["elevation"], 30.0);
    for (const auto& r : j["rows"]) {
        for (const char* k :
             {"mode", "camera", "elevation", "azimuth", "region", "metric", "value"})
            ASSERT_TRUE(r.contains(k)) << r.dump();
        ASSERT_TRUE(std::isfinite(r["value"].get<double>())) << r.dump();
    }
    for (const char* region : {"all", "interior", "silhouette"})
        for (const char* m : {"rmse", "relmse", "psnr", "ssim", "flip", "hdr_flip"})
            EXPECT_FALSE(std::isnan(metric(j, "normal", "e30_a0", region, m))) << region << m;
    for (const char* m : {"iou", "differing_pixels", "max_distance", "mean_distance"})
        EXPECT_FALSE(std::isnan(metric(j, "pom", "e60_a0", "silhouette", m))) << m;
    EXPECT_FALSE(std::isnan(metric(j, "normal", "e60_a0", "interior", "normal_angle")));
    // The reference reports its convergence checks: the tessellation's own, per camera, and
    // the measured one (coarser tessellation against another seed's noise).
    ASSERT_TRUE(j.contains("reference_check"));
    EXPECT_EQ(j["reference_check"]["camera"], "e30_a0");
    EXPECT_GT(j["reference_check"]["seed_relmse"].get<double>(), 0.0);
    EXPECT_EQ(j["reference_check"]["converged"].get<bool>(),
              j["reference_check"]["coarse_relmse"].get<double>() <=
                  j["reference_check"]["seed_relmse"].get<double>());
    for (const auto& u : j["units"])
        if (u["mode"] == "displacement") {
            EXPECT_TRUE(u.contains("converged"));
            EXPECT_NE(u["convergence"].get<std::string>().find("converged"), std::string::npos);
        }
    // The CSV holds the same rows.
    std::ifstream csv(out / "metrics.csv");
    std::string header;
    std::getline(csv, header);
    EXPECT_EQ(header, "mode,camera,elevation,azimuth,region,metric,value");
    size_t lines = 0;
    for (std::string line; std::getline(csv, line);) ++lines;
    EXPECT_EQ(lines, j["rows"].size());

    // A second run finds every unit complete and renders nothing; the metrics are the same.
    const test::RunResult again = relief_cmd("compare " + args);
    ASSERT_EQ(again.exit_code, 0) << again.output;
    EXPECT_EQ(count_lines(again.output, "relief compare: rendered "), 0) << again.output;
    EXPECT_EQ(count_lines(again.output, "relief compare: resumed "), 10) << again.output;
    EXPECT_EQ(read_json(out / "metrics.json")["rows"], j["rows"]);

    // An interrupted run (a unit's EXR missing) redoes only that unit; a changed setting
    // redoes everything.
    fs::remove(out / "renders" / "pom" / "e30_a0.exr");
    const test::RunResult resumed = relief_cmd("compare " + args);
    ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
    EXPECT_EQ(count_lines(resumed.output, "relief compare: rendered "), 1) << resumed.output;
    EXPECT_NE(resumed.output.find("rendered pom e30_a0"), std::string::npos);
    EXPECT_EQ(image_rows(read_json(out / "metrics.json")), image_rows(j));
    const test::RunResult changed = relief_cmd("compare " + args + " --seed 7");
    ASSERT_EQ(changed.exit_code, 0) << changed.output;
    EXPECT_EQ(count_lines(changed.output, "relief compare: rendered "), 10) << changed.output;
}

TEST(Compare, AKilledRunResumesToTheSameResult) {
    // A run killed (SIGKILL, no chance to clean up) part-way and then rerun gives exactly the
    // metrics of an uninterrupted run: finished units are kept, a half-written file is never
    // taken for a finished one (temporary file + rename), and the rest is rendered.
    const fs::path whole = temp_dir("whole"), killed = temp_dir("killed");
    const std::string args = " --modes normal,pom --elevations 45,10 --size 96x96 --spp 4 -q";
    ASSERT_EQ(
        relief_cmd("compare " + scene("brick_cube") + " -o " + whole.string() + args).exit_code, 0);
    const test::RunResult cut =
        test::run_command("timeout -s KILL 1 " + std::string(RELIEF_BINARY) + " compare " +
                          scene("brick_cube") + " -o " + killed.string() + args);
    const test::RunResult rest = relief_cmd("compare " + scene("brick_cube") + " -o " +
                                            killed.string() + args.substr(0, args.size() - 3));
    ASSERT_EQ(rest.exit_code, 0) << rest.output;
    const int resumed = count_lines(rest.output, "relief compare: resumed "),
              rendered = count_lines(rest.output, "relief compare: rendered ");
    EXPECT_EQ(resumed + rendered, 8) << rest.output;  // 3 modes x 2 cameras + 2 checks
    if (cut.exit_code == 0) std::cerr << "note: the first run finished before the kill\n";
    EXPECT_EQ(image_rows(read_json(killed / "metrics.json")),
              image_rows(read_json(whole / "metrics.json")));
}

TEST(Compare, ADamagedUnitIsRenderedAgainNotReused) {
    // A unit EXR whose header (with its resume key) is whole but whose pixels are cut off, as a
    // killed write on a file system that does not order its writes leaves it, used to be
    // reused, and every rerun then failed. A resumed run checks each unit before reuse.
    const fs::path dir = temp_dir("damaged");
    const std::string cmd = "compare " + scene("brick_plane") + " -o " + dir.string() +
                            " --modes normal,pom --elevations 45 --size 64x64 --spp 2";
    const test::RunResult first = relief_cmd(cmd + " -q");
    ASSERT_EQ(first.exit_code, 0) << first.output;
    const auto whole = image_rows(read_json(dir / "metrics.json"));
    const fs::path unit = dir / "renders" / "pom" / "e45_a0.exr";
    ASSERT_TRUE(fs::exists(unit));
    fs::resize_file(unit, fs::file_size(unit) * 7 / 10);
    const test::RunResult again = relief_cmd(cmd);
    ASSERT_EQ(again.exit_code, 0) << again.output;
    EXPECT_NE(again.output.find(" is damaged ("), std::string::npos) << again.output;
    EXPECT_EQ(count_lines(again.output, "relief compare: rendered "), 1) << again.output;
    EXPECT_EQ(image_rows(read_json(dir / "metrics.json")), whole);
}

TEST(Compare, ShardsAndAMergeGiveTheSingleRunsMetrics) {
    // Two shards render disjoint parts of the work (8 items: 3 modes x 2 cameras and the two
    // check renders, split by their estimated cost), a merge renders nothing and measures; the
    // result is the single run's.
    const fs::path single = temp_dir("single"), sharded = temp_dir("sharded");
    const std::string args = " --modes normal,pom --elevations 45,10 --size 64x64 --spp 2";
    ASSERT_EQ(
        relief_cmd("compare " + scene("brick_plane") + " -o " + single.string() + args + " -q")
            .exit_code,
        0);
    const std::string base = "compare " + scene("brick_plane") + " -o " + sharded.string() + args;
    const test::RunResult early = relief_cmd(base + " --merge-only");
    EXPECT_EQ(early.exit_code, 2) << early.output;
    EXPECT_NE(early.output.find("8 of 8 units are not rendered"), std::string::npos)
        << early.output;
    const test::RunResult s0 = relief_cmd(base + " --shard 0/2");
    ASSERT_EQ(s0.exit_code, 0) << s0.output;
    std::smatch m0, m1;
    ASSERT_TRUE(std::regex_search(s0.output, m0,
                                  std::regex("shard 0/2: rendered ([0-9]+), found 0 complete")))
        << s0.output;
    EXPECT_FALSE(fs::exists(sharded / "metrics.json"));
    EXPECT_EQ(relief_cmd(base + " --merge-only").exit_code, 2);
    const test::RunResult s1 = relief_cmd(base + " --shard 1/2");
    ASSERT_EQ(s1.exit_code, 0) << s1.output;
    ASSERT_TRUE(std::regex_search(s1.output, m1, std::regex("shard 1/2: rendered ([0-9]+)")))
        << s1.output;
    EXPECT_EQ(std::stoi(m0[1]) + std::stoi(m1[1]), 8);
    EXPECT_GE(std::stoi(m0[1]), 2);
    EXPECT_GE(std::stoi(m1[1]), 2);
    const test::RunResult merged = relief_cmd(base + " --merge-only");
    ASSERT_EQ(merged.exit_code, 0) << merged.output;
    EXPECT_EQ(count_lines(merged.output, "relief compare: rendered "), 0);
    EXPECT_EQ(image_rows(read_json(sharded / "metrics.json")),
              image_rows(read_json(single / "metrics.json")));
    for (const char* bad : {" --shard 2/2", " --shard 1", " --shard 0/2 --merge-only"})
        EXPECT_EQ(relief_cmd(base + bad).exit_code, 2) << bad;
}

TEST(Compare, ARunWithOtherSettingsCannotShareTheFolder) {
    // Two runs with different settings into one folder would both exit 0 and leave metrics
    // that match neither (--spp 8 and --spp 4: 263 and 656 of 703 values differed). While one
    // runs, a run with other settings is refused (exit 2, naming the holder); shards of one job
    // share the folder; locks of killed or lost runs are stale and removed.
    const fs::path dir = temp_dir("locked");
    const std::string base = "compare " + scene("brick_plane") + " -o " + dir.string() +
                             " --modes normal,pom --elevations 45,10 --size 96x96 -q";
    const std::string log = (dir.parent_path() / "locked-first.log").string();
    // The first run, in the background; its lock appears before it renders anything.
    test::run_command(std::string(RELIEF_BINARY) + " " + base + " --spp 64 >" + log +
                      " 2>&1 & echo $! >" + log + ".pid");
    bool locked = false;
    for (int i = 0; i < 200 && !locked; ++i) {
        for (const auto& e : fs::directory_iterator(dir))
            locked |= e.path().filename().string().rfind(".relief-compare.lock.", 0) == 0;
        if (!locked) usleep(50000);
    }
    ASSERT_TRUE(locked) << "the first run's lock did not appear";
    const test::RunResult second = relief_cmd(base + " --spp 4");
    EXPECT_EQ(second.exit_code, 2) << second.output;
    EXPECT_NE(second.output.find("another relief compare with other settings is writing into "
                                 "this folder (pid "),
              std::string::npos)
        << second.output;
    // Wait for the first run; then the folder is free again.
    std::string pid;
    std::ifstream(log + ".pid") >> pid;
    test::run_command("while kill -0 " + pid + " 2>/dev/null; do sleep 0.1; done");
    EXPECT_TRUE(read_json(dir / "metrics.json")["settings"]["spp"] == 64);
    // Stale locks: a lost host's (heartbeat a minute old) and a dead pid's on this host.
    {
        std::ofstream(dir / ".relief-compare.lock.lost-host.77")
            << "key=other\nhost=lost-host\npid=77\nstarted=then\nstarted_ns=1\n";
        fs::last_write_time(dir / ".relief-compare.lock.lost-host.77",
                            fs::file_time_type::clock::now() - std::chrono::minutes(5));
        char host[256] = {};
        gethostname(host, sizeof host - 1);
        std::ofstream(dir / (std::string(".relief-compare.lock.") + host + ".999999"))
            << "key=other\nhost=" << host << "\npid=999999\nstarted=then\nstarted_ns=1\n";
    }
    const test::RunResult after = relief_cmd(base + " --spp 4");
    EXPECT_EQ(after.exit_code, 0) << after.output;
    size_t locks = 0;
    for (const auto& e : fs::directory_iterator(dir))
        locks += e.path().filename().string().rfind(".relief-compare.lock.", 0) == 0;
    EXPECT_EQ(locks, 0u) << "stale locks are removed, and a finished run removes its own";
    // The shards of one job run at the same time in one folder.
    const fs::path shards = temp_dir("locked-shards");
    const std::string job = std::string(RELIEF_BINARY) + " compare " + scene("brick_plane") +
                            " -o " + shards.string() +
                            " --modes normal --elevations 45 --size 48x48 --spp 2 -q --shard ";
    const test::RunResult both =
        test::run_command("(" + job + "0/2 & " + job + "1/2 & wait %1 && wait %2) 2>&1");
    EXPECT_EQ(both.exit_code, 0) << both.output;
}

TEST(Compare, IdenticalTechniquesMeasureZero) {
    // With zero relief every technique draws the base surface: the renders agree, and every
    // metric says so (FLIP 0 and SSIM 1 only for bit-identical images; allow float noise).
    const fs::path out = temp_dir("identity");
    std::ifstream in(scene("brick_plane"));
    nlohmann::json s = nlohmann::json::parse(in);
    s["materials"]["bricks"]["detail"][0]["scale"] = 0.0;
    const fs::path file = out / "flat.json";
    std::ofstream(file) << s.dump(1);
    const test::RunResult r =
        relief_cmd("compare " + file.string() + " -o " + (out / "c").string() +
                   " --reference none --modes normal,bump,parallax,pom --elevations 45,20 "
                   "--size 64x64 --spp 2 -q");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const nlohmann::json j = read_json(out / "c" / "metrics.json");
    for (const char* mode : {"normal", "bump", "parallax", "pom"})
        for (const char* cam : {"e45_a0", "e20_a0"}) {
            EXPECT_LT(metric(j, mode, cam, "all", "rmse"), 1e-4) << mode << cam;
            EXPECT_LT(metric(j, mode, cam, "all", "flip"), 1e-3) << mode << cam;
            EXPECT_GT(metric(j, mode, cam, "all", "ssim"), 0.9999) << mode << cam;
            EXPECT_LT(metric(j, mode, cam, "interior", "normal_angle"), 0.01) << mode << cam;
            EXPECT_EQ(metric(j, mode, cam, "silhouette", "iou"), 1.0) << mode << cam;
            EXPECT_EQ(metric(j, mode, cam, "silhouette", "differing_pixels"), 0.0);
            EXPECT_EQ(metric(j, mode, cam, "silhouette", "max_distance"), 0.0);
        }
}

TEST(Compare, TechniquesRankAsTheirGeometrySays) {
    // The brick plane against true displacement: inside the object POM follows the relief and
    // normal mapping only shades it, and no detail at all is worst; the margins are large
    // (factors, not percents) so 8 spp of noise cannot reorder them. On the outline every
    // technique but displacement keeps the base plane's silhouette.
    const fs::path out = temp_dir("ranking");
    const test::RunResult r =
        relief_cmd("compare " + scene("brick_plane") + " -o " + out.string() +
                   " --modes none,normal,pom --elevations 60,20 --size 96x96 --spp 8 -q");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const nlohmann::json j = read_json(out / "metrics.json");
    for (const char* cam : {"e60_a0", "e20_a0"}) {
        const double none = metric(j, "none", cam, "interior", "relmse"),
                     normal = metric(j, "normal", cam, "interior", "relmse"),
                     pom = metric(j, "pom", cam, "interior", "relmse");
        EXPECT_LT(2.0 * pom, normal) << cam;
        EXPECT_LT(normal, none) << cam;
        EXPECT_LT(metric(j, "pom", cam, "interior", "normal_angle"),
                  0.5 * metric(j, "normal", cam, "interior", "normal_angle"))
            << cam;
        EXPECT_LT(metric(j, "pom", cam, "silhouette", "iou"), 1.0) << cam;
    }
    // The report's findings say the same in words.
    std::ifstream html(out / "report.html");
    std::stringstream report;
    report << html.rdbuf();
    EXPECT_NE(report.str().find("At 60&#176; the interior is closest to the reference with "
                                "<b>pom</b>"),
              std::string::npos);
    // The outline error grows towards grazing: at 20 degrees the 3 cm relief spans more pixels
    // of the far edge than at 60.
    EXPECT_GE(metric(j, "normal", "e20_a0", "silhouette", "differing_pixels"),
              metric(j, "normal", "e60_a0", "silhouette", "differing_pixels"));
}

TEST(Compare, DetailVariantsAreModesOfTheirOwn) {
    // A mode with fixes ("normal+leave") is measured like any mode, in its own files: leave's
    // black fringes at a grazing view put it further from displacement than normal mapping
    // with bend (the default), and the microfacet policy differs from both. An unknown fix is
    // exit 2 with one message.
    const fs::path out = temp_dir("variants");
    const test::RunResult r = relief_cmd(
        "compare " + scene("brick_plane") + " -o " + out.string() +
        " --modes normal,normal+leave,normal+microfacet --elevations 10 --size 96x96 --spp 8 -q");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const nlohmann::json j = read_json(out / "metrics.json");
    EXPECT_EQ(j["modes"], nlohmann::json({"normal", "normal+leave", "normal+microfacet"}));
    const double bend = metric(j, "normal", "e10_a0", "interior", "relmse");
    const double leave = metric(j, "normal+leave", "e10_a0", "interior", "relmse");
    const double microfacet = metric(j, "normal+microfacet", "e10_a0", "interior", "relmse");
    EXPECT_TRUE(std::isfinite(microfacet));
    EXPECT_LT(bend, leave);
    EXPECT_NE(bend, microfacet);
    EXPECT_TRUE(fs::exists(out / "heatmaps" / "normal_leave_e10_a0.png"));
    const test::RunResult bad = relief_cmd("compare " + scene("brick_plane") + " -o " +
                                           (out / "bad").string() + " --modes normal+shiny -q");
    EXPECT_EQ(bad.exit_code, 2);
    EXPECT_EQ(count_lines(bad.output, "unknown option \"shiny\""), 1) << bad.output;
}

TEST(Compare, AReferenceWithoutReliefIsAnError) {
    // Without a height source "displacement" draws the base mesh; measuring against it would
    // be meaningless, so compare stops with exit 2 and says why.
    const fs::path out = temp_dir("no-relief");
    std::ifstream in(scene("brick_plane"));
    nlohmann::json s = nlohmann::json::parse(in);
    s["materials"]["bricks"].erase("detail");
    const fs::path file = out / "plain.json";
    std::ofstream(file) << s.dump(1);
    const test::RunResult r =
        relief_cmd("compare " + file.string() + " -o " + (out / "c").string() +
                   " --modes normal --elevations 30 --size 32x32 --spp 1");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("no material has a height source"), std::string::npos) << r.output;
    // Found before rendering: nothing was created.
    EXPECT_EQ(r.output.find("rendered"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out / "c")) << "an empty output folder was left";
}

TEST(Compare, MissingShardsNameWhatAResubmissionMustRun) {
    // Work items in order: the reference at 45 and 10 degrees, normal at both, the two checks.
    const fs::path out = temp_dir("missing-shards");
    const std::string base = "compare " + scene("brick_plane") + " -o " + out.string() +
                             " --modes normal --elevations 45,10 --size 32x32 --spp 1 -q ";
    test::RunResult r = relief_cmd(base + "--missing-shards 4");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(r.output, "0,1,2,3\n") << "nothing rendered yet: every shard";
    ASSERT_EQ(relief_cmd(base).exit_code, 0);
    r = relief_cmd(base + "--missing-shards 4");
    EXPECT_EQ(r.output, "\n") << "all complete";
    fs::remove(out / "renders" / "normal" / "e10_a0.exr");  // work item 3
    for (const char* n : {"4", "2"}) {
        // One shard holds it (which one is the cost-balanced assignment's), and rendering that
        // shard alone completes the comparison.
        r = relief_cmd(base + "--missing-shards " + n);
        ASSERT_EQ(r.exit_code, 0) << r.output;
        ASSERT_TRUE(std::regex_match(r.output, std::regex("[0-9]\n"))) << r.output;
        EXPECT_LT(std::stoi(r.output), std::stoi(n));
        if (std::string(n) == "2") {
            ASSERT_EQ(relief_cmd(base + "--missing-shards 2 --merge-only").exit_code, 2);
            ASSERT_EQ(relief_cmd(base + "--shard " + r.output.substr(0, 1) + "/2").exit_code, 0);
            EXPECT_EQ(relief_cmd(base + "--missing-shards 2").output, "\n");
            EXPECT_TRUE(fs::exists(out / "renders" / "normal" / "e10_a0.exr"));
        }
    }
}

TEST(Compare, ShardsAreBalancedByEstimatedCost) {
    // The estimate follows the measured order of the modes, and the picture's coverage.
    EXPECT_LT(estimated_unit_cost("none", false, 2.0f, 1.0f),
              estimated_unit_cost("normal", false, 2.0f, 1.0f));
    EXPECT_LT(estimated_unit_cost("bump+point", false, 2.0f, 1.0f),
              estimated_unit_cost("pom", false, 2.0f, 1.0f));
    EXPECT_LT(estimated_unit_cost("displacement", false, 2.0f, 1.0f),
              estimated_unit_cost("displacement", true, 2.0f, 1.0f));
    EXPECT_LT(estimated_unit_cost("pom", false, 2.0f, 0.1f),
              estimated_unit_cost("pom", false, 2.0f, 0.9f));
    // Coverage: a unit box seen from the front fills more of the image than from far away.
    Camera near, far;
    const vec3 up(0.0f, 1.0f, 0.0f);
    near.camera_to_world = glm::inverse(glm::lookAt(vec3(0.0f, 0.0f, 4.0f), vec3(0.0f), up));
    far.camera_to_world = glm::inverse(glm::lookAt(vec3(0.0f, 0.0f, 40.0f), vec3(0.0f), up));
    const float c_near = box_coverage(near, 64, 64, vec3(-1.0f), vec3(1.0f));
    const float c_far = box_coverage(far, 64, 64, vec3(-1.0f), vec3(1.0f));
    EXPECT_GT(c_near, 0.3f);
    EXPECT_LE(c_near, 1.0f);
    EXPECT_LT(c_far, 0.1f * c_near);
    // Longest first onto the least loaded shard: one costly item and many cheap ones.
    std::vector<double> costs = {1, 1, 1, 1, 9, 1, 1, 1, 1, 1, 1, 1, 1, 1};
    const std::vector<int> shard = assign_shards(costs, 3);
    std::vector<double> load(3, 0.0);
    for (size_t i = 0; i < costs.size(); ++i) load[size_t(shard[i])] += costs[i];
    EXPECT_EQ(*std::max_element(load.begin(), load.end()), 9.0) << "the costly item alone";
    EXPECT_EQ(*std::min_element(load.begin(), load.end()), 6.0);
    // Round robin would have given shard 1 the costly item and four more: 13 against 22/3.
    EXPECT_EQ(assign_shards(costs, 3), shard) << "deterministic";
    EXPECT_EQ(assign_shards({2, 2, 2}, 1), std::vector<int>({0, 0, 0}));
}

TEST(Compare, FailAboveAndBelowSetTheExitCode) {
    const fs::path out = temp_dir("thresholds");
    const std::string base = "compare " + scene("brick_plane") + " -o " + out.string() +
                             " --modes normal --elevations 30 --size 48x48 --spp 2 -q ";
    const test::RunResult fail = relief_cmd(base + "--fail-above flip@interior=0.0001");
    EXPECT_EQ(fail.exit_code, 1) << fail.output;
    EXPECT_NE(fail.output.find("FAIL: normal e30_a0 flip@interior"), std::string::npos)
        << fail.output;
    EXPECT_EQ(relief_cmd(base + "--fail-above flip=1.01").exit_code, 0);
    EXPECT_EQ(relief_cmd(base + "--fail-below ssim=0.999").exit_code, 1);
    EXPECT_EQ(relief_cmd(base + "--fail-below iou@silhouette=0").exit_code, 0);
}

TEST(Compare, BadInputExitsTwoWithOneMessage) {
    const fs::path out = temp_dir("bad");
    const std::string plane = scene("brick_plane") + " -o " + out.string() + " ";
    struct Case {
        std::string args, message;
    };
    const Case cases[] = {
        {plane + "--modes normal,wobble", "unknown mode \"wobble\""},
        {plane + "--reference nope", "--reference: unknown mode"},
        {plane + "--size 64", "--size 64: expected WxH"},
        {plane + "--size 16000x16000", "pixels (got 16000x16000)"},
        {plane + "--elevations 30,30", "the camera e30_a0 appears twice"},
        {plane + "--elevations 100", "outside [-90, 90]"},
        {plane + "--fail-above flip", "expected metric=value"},
        {plane + "--fail-above speed=3", "unknown metric \"speed\""},
        {plane + "--fail-above flip@edge=3", "unknown region \"edge\""},
        {plane + "--modes displacement", "nothing to compare"},
        {"/nonexistent/scene.json -o " + out.string(), "/nonexistent/scene.json"},
    };
    for (const Case& c : cases) {
        const test::RunResult r = relief_cmd("compare " + c.args);
        EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.output;
        EXPECT_NE(r.output.find(c.message), std::string::npos) << c.args << "\n" << r.output;
        EXPECT_EQ(count_lines(r.output, "error"), 1) << r.output;
    }
}

TEST(CompareReport, PlotsTellCoincidentModesAndNoiseApart) {
    // normal and bump on the brick plane's height share one outline (shading-only techniques):
    // their IoU lines coincide and the legend must say so; the relMSE plot has the reference's
    // noise band; no axis repeats a tick label.
    const fs::path out = temp_dir("report-plots");
    const test::RunResult r =
        relief_cmd("compare " + scene("brick_plane") + " -o " + out.string() +
                   " --modes normal,bump,pom --elevations 60,30,10 --size 48x48 --spp 2 -q");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    std::ifstream in(out / "report.html");
    std::stringstream html;
    html << in.rdbuf();
    const std::string h = html.str();
    EXPECT_NE(h.find("bump (= normal)"), std::string::npos);
    EXPECT_NE(h.find("class=\"noise\""), std::string::npos) << "no noise band";
    EXPECT_NE(h.find("select class=\"zoom\""), std::string::npos) << "no zoom in the viewer";
    // Each plot's y labels (text-anchor end, left of the frame) are distinct.
    size_t at = 0, plots = 0;
    while ((at = h.find("<svg class=\"plot\"", at)) != std::string::npos) {
        const size_t end = h.find("</svg>", at);
        const std::string svg = h.substr(at, end - at);
        std::set<std::string> labels;
        size_t k = 0, count = 0;
        const std::string key = "text-anchor=\"end\">";
        while ((k = svg.find(key, k)) != std::string::npos) {
            k += key.size();
            const std::string label = svg.substr(k, svg.find('<', k) - k);
            if (label.find_first_of("0123456789") == std::string::npos) continue;
            ++count;
            EXPECT_TRUE(labels.insert(label).second) << "repeated tick " << label;
        }
        EXPECT_GE(count, 2u) << svg.substr(0, 200);
        ++plots;
        at = end;
    }
    EXPECT_GE(plots, 6u);
}

TEST(CompareReport, LoadsInHeadlessChromiumWithoutErrors) {
    // The report is opened from the file system in Debian's Chromium: no console message
    // (errors, failed loads), every image decoded (the page's own check, read back from the
    // DOM), and a screenshot saved for people to look at.
    const char* candidates[] = {"/usr/bin/chromium", "/usr/bin/chromium-browser"};
    std::string chromium;
    for (const char* c : candidates)
        if (fs::exists(c)) chromium = c;
    if (chromium.empty())
        GTEST_SKIP() << "Chromium is not installed (scripts/install-deps.sh installs it)";
    const fs::path out = temp_dir("report");
    const test::RunResult r =
        relief_cmd("compare " + scene("golf_ball") + " -o " + out.string() +
                   " --modes normal,pom --elevations 60,5 --size 64x64 --spp 2 -q");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const std::string url = "file://" + fs::absolute(out / "report.html").string();
    const std::string flags =
        " --headless --no-sandbox --disable-gpu --hide-scrollbars "
        "--no-first-run --user-data-dir=" +
        (out / "chromium-profile").string();
    const test::RunResult dom = test::run_command("timeout 120 " + chromium + flags +
                                                  " --enable-logging=stderr --v=0 --dump-dom '" +
                                                  url + "' 2>" + (out / "console.txt").string());
    ASSERT_EQ(dom.exit_code, 0) << dom.output;
    // 2 cameras x (reference + 2 modes) renders, + per mode a heat map, a silhouette mask,
    // and per camera the viewer's two images.
    const int expected = 2 * 3 + 2 * 2 * 2 + 2 * 2;
    EXPECT_NE(dom.output.find("data-status=\"ok " + std::to_string(expected) + " images\""),
              std::string::npos)
        << dom.output.substr(0, 400);
    std::ifstream console(out / "console.txt");
    std::stringstream log;
    log << console.rdbuf();
    for (std::string line; std::getline(log, line);)
        EXPECT_EQ(line.find(":CONSOLE"), std::string::npos) << line;

    const fs::path shot = fs::path(RELIEF_BINARY).parent_path().parent_path() / "Testing" /
                          "compare-report-screenshot.png";
    fs::create_directories(shot.parent_path());
    fs::remove(shot);
    const test::RunResult s = test::run_command(
        "timeout 120 " + chromium + flags +
        " --window-size=1280,2000 --screenshot=" + shot.string() + " '" + url + "' 2>/dev/null");
    ASSERT_EQ(s.exit_code, 0) << s.output;
    ASSERT_TRUE(fs::exists(shot));
    EXPECT_GT(fs::file_size(shot), 20000u) << "the screenshot looks empty";
}
