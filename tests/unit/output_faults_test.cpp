// tests/unit/output_faults_test.cpp: the output contract under faults. A run that is stopped,
// killed, runs out of space or memory, or cannot write where it was told leaves every earlier
// result whole and no file of its own behind; outputs that belong together are replaced
// together.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "renderer/film/film.h"
#include "renderer/film/image_diff.h"
#include "renderer/util/atomic_file.h"
#include "renderer/util/image_end.h"
#include "renderer/util/process.h"
#include "tests/common/run_command.h"

namespace relief {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
    const fs::path dir =
        fs::temp_directory_path() / ("relief-faults-" + std::to_string(getpid())) / name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

/// The names in `dir` that start with a dot: Relief's temporary files and locks.
std::vector<std::string> hidden_files(const fs::path& dir) {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir))
        if (e.path().filename().string()[0] == '.') out.push_back(e.path().filename().string());
    return out;
}

/// A pid that no process has: a child's, after it has exited and been reaped.
long dead_pid() {
    const pid_t child = fork();
    if (child == 0) _exit(0);
    int status = 0;
    waitpid(child, &status, 0);
    return long(child);
}

std::string render_command(const fs::path& out, int seed, int size = 64, int spp = 1) {
    return std::string(RELIEF_BINARY) + " render " +
           q(fs::path(RELIEF_SOURCE_DIR) / "scenes" / "demo.json") + " -o " + q(out) + " --width " +
           std::to_string(size) + " --height " + std::to_string(size) + " --spp " +
           std::to_string(spp) + " --seed " + std::to_string(seed) + " -q";
}

TEST(OutputGroup, AFailedWriteReplacesNoneOfTheGroup) {
    const fs::path dir = temp_dir("group");
    const std::string a = (dir / "a.txt").string(), b = (dir / "b.txt").string();
    write_text_atomically(a, "old a");
    write_text_atomically(b, "old b");
    try {
        OutputGroup group;
        write_text_atomically(a, "new a");
        // Written but not yet in place: the older file is what a reader sees.
        EXPECT_EQ(slurp(a), "old a");
        write_atomically(b, [](const std::string& tmp) {
            std::ofstream(tmp) << "half of new b";
            throw std::runtime_error("disk full");
        });
        group.commit();
        FAIL() << "the second write should have thrown";
    } catch (const std::runtime_error& e) {
        EXPECT_STREQ(e.what(), "disk full");
    }
    EXPECT_EQ(slurp(a), "old a") << "the first output must not be replaced alone";
    EXPECT_EQ(slurp(b), "old b");
    EXPECT_TRUE(hidden_files(dir).empty()) << "temporary files stayed: " << hidden_files(dir)[0];
    {
        OutputGroup group;
        write_text_atomically(a, "new a");
        write_text_atomically(b, "new b");
        group.commit();
    }
    EXPECT_EQ(slurp(a), "new a");
    EXPECT_EQ(slurp(b), "new b");
    EXPECT_TRUE(hidden_files(dir).empty());
}

TEST(Signals, AStoppedRunRemovesTheFilesItWasWritingAndEndsWithTheSignal) {
    const fs::path dir = temp_dir("signals");
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
        const fs::path writing = dir / ".writing", done = dir / "done";
        const pid_t child = fork();
        if (child == 0) {
            install_signal_cleanup();
            std::ofstream(writing) << "part";
            std::ofstream(done) << "whole";
            remove_on_signal(writing.string());
            remove_on_signal(done.string());
            forget_on_signal(done.string());  // renamed into place: it stays
            raise(sig);
            _exit(0);  // not reached: the signal ends the process
        }
        int status = 0;
        ASSERT_EQ(waitpid(child, &status, 0), child);
        EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig)
            << "signal " << sig << ": the exit status must still tell the signal";
        EXPECT_FALSE(fs::exists(writing)) << "signal " << sig;
        EXPECT_TRUE(fs::exists(done)) << "signal " << sig;
        fs::remove(done);
    }
}

// Stopped at ten moments spread over a render (loading, rendering, writing the EXR, writing
// the preview), each run leaves no temporary file, and the EXR and the PNG are each whole
// (the older or the newer one), never cut off.
TEST(Cli, AStoppedRenderLeavesNoTemporaryFileAndWholeOutputs) {
    const fs::path dir = temp_dir("stopped");
    const fs::path exr = dir / "a.exr", png = dir / "a.png";
    const auto start = std::chrono::steady_clock::now();
    const test::RunResult first = test::run_command(render_command(exr, 1, 384, 2));
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ASSERT_EQ(first.exit_code, 0) << first.output;
    int stopped = 0;
    for (int k = 1; k <= 10; ++k) {
        const double at = seconds * k / 10.0;
        const char* sig = k % 2 ? "TERM" : "INT";
        // Appended piece by piece: GCC 12 misreads "(" + std::string as an overlapping copy.
        std::string command = "(";
        command += render_command(exr, 1 + k, 384, 2);
        command += ") & pid=$!; sleep " + std::to_string(at) + "; kill -" + sig +
                   " $pid 2>/dev/null; wait $pid; echo status=$?";
        const test::RunResult r = test::run_command(command);
        stopped += r.output.find("status=0") == std::string::npos;
        EXPECT_TRUE(hidden_files(dir).empty())
            << "stopped at " << at << " s: " << hidden_files(dir)[0] << "\n"
            << r.output;
        EXPECT_NO_THROW(read_image(exr.string())) << "stopped at " << at << " s";
        EXPECT_FALSE(image_cut_off(png.string(), "png")) << "stopped at " << at << " s";
    }
    std::printf("[stopped render] %d of 10 runs were stopped before they ended (run %.2f s)\n",
                stopped, seconds);
    EXPECT_GT(stopped, 0) << "no run was stopped: the moments were all after the render";
}

// SIGKILL cannot be caught: what a killed run leaves, the next run into the folder removes,
// and only that: a live run's temporary file and another host's stay.
TEST(Cli, TheNextRunRemovesTheTemporaryFilesOfAKilledOne) {
    const fs::path dir = temp_dir("killed");
    const std::string host = host_name();
    const std::string dead = ".a.exr.relief-tmp." + std::to_string(dead_pid()) + "." + host;
    const std::string live = ".b.png.relief-tmp." + std::to_string(getpid()) + "." + host;
    const std::string other =
        ".c.exr.relief-tmp." + std::to_string(dead_pid()) + ".another-" + host;
    for (const std::string& name : {dead + ".exr", dead + ".png", live + ".png", other + ".exr"})
        std::ofstream(dir / name) << "left over";
    const test::RunResult r = test::run_command(render_command(dir / "a.exr", 1));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_FALSE(fs::exists(dir / (dead + ".exr")));
    EXPECT_FALSE(fs::exists(dir / (dead + ".png")));
    EXPECT_TRUE(fs::exists(dir / (live + ".png"))) << "a live run's file must stay";
    EXPECT_TRUE(fs::exists(dir / (other + ".exr"))) << "another host's file must stay";
}

// A file size limit (as a full disk does) fails the EXR write: exit 2 naming the output, the
// older EXR and PNG untouched (the preview is not replaced alone), nothing left behind.
TEST(Cli, AFailedWriteKeepsTheOlderRenderAndItsPreview) {
    const fs::path dir = temp_dir("limit");
    const fs::path exr = dir / "a.exr", png = dir / "a.png";
    ASSERT_EQ(test::run_command(render_command(exr, 1, 128)).exit_code, 0);
    const std::string old_exr = slurp(exr), old_png = slurp(png);
    ASSERT_GT(old_exr.size(), 16u * 512u) << "the EXR must be larger than the limit below";
    const test::RunResult r =
        test::run_command("bash -c \"ulimit -f 16; " + render_command(exr, 2, 128) + "\"");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("cannot write " + exr.string()), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("relief-tmp"), std::string::npos)
        << "the message names the output, not its temporary file: " << r.output;
    EXPECT_TRUE(slurp(exr) == old_exr) << "the older EXR must stay as it was";
    EXPECT_TRUE(slurp(png) == old_png) << "the older preview must stay as it was";
    EXPECT_TRUE(hidden_files(dir).empty()) << hidden_files(dir)[0];
    // Streamed in bands of 8 rows, the EXR is written on a thread of its own while the next
    // band renders: its failure comes back the same way.
    const test::RunResult streamed = test::run_command(
        "bash -c \"ulimit -f 16; " + render_command(exr, 2, 128) + " --band-rows 8\"");
    EXPECT_EQ(streamed.exit_code, 2) << streamed.output;
    EXPECT_NE(streamed.output.find("cannot write " + exr.string()), std::string::npos)
        << streamed.output;
    EXPECT_TRUE(slurp(exr) == old_exr) << "the older EXR must stay as it was";
    EXPECT_TRUE(slurp(png) == old_png) << "the older preview must stay as it was";
    EXPECT_TRUE(hidden_files(dir).empty()) << hidden_files(dir)[0];
}

// A folder nobody can write into (root included: /proc takes no new files) is refused before
// the work starts, by every command that writes files.
TEST(Cli, AnUnwritableOutputFolderIsRefusedBeforeTheWork) {
    const std::string scene = q(fs::path(RELIEF_SOURCE_DIR) / "scenes" / "demo.json");
    const test::RunResult render = test::run_command(std::string(RELIEF_BINARY) + " render " +
                                                     scene + " -o /proc/relief-test.exr");
    EXPECT_EQ(render.exit_code, 2) << render.output;
    EXPECT_NE(render.output.find("/proc/relief-test.exr: cannot write it: cannot create a file "
                                 "in /proc"),
              std::string::npos)
        << render.output;
    const fs::path dir = temp_dir("unwritable");
    std::vector<float> h(32 * 32, 0.5f);
    write_unorm_image((dir / "h.png").string(), 32, 32, {"Y"}, h.data(), 8);
    const test::RunResult h2n = test::run_command(std::string(RELIEF_BINARY) + " height2normal " +
                                                  q(dir / "h.png") + " -o /proc/n.png -q");
    EXPECT_EQ(h2n.exit_code, 2) << h2n.output;
    EXPECT_NE(h2n.output.find("/proc/n.png: cannot write it"), std::string::npos) << h2n.output;
}

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAddressSanitizer = true;
#else
constexpr bool kAddressSanitizer = false;
#endif

// Out of memory (a 1 GB address-space limit against an 8000 x 8000 film of 18 channels): one
// message that names the command and its scene, exit 2, no output.
TEST(Cli, OutOfMemoryNamesTheSceneAndWritesNothing) {
    if (kAddressSanitizer)
        GTEST_SKIP() << "AddressSanitizer reserves terabytes of address space; a ulimit -v "
                        "would stop it before Relief runs";
    const fs::path dir = temp_dir("memory");
    // --band-rows 8000: the film in one band (unbanded, an image this size streams in bands).
    const test::RunResult r =
        test::run_command("bash -c \"ulimit -v 1000000; " +
                          render_command(dir / "big.exr", 1, 8000) + " --band-rows 8000\"");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("relief: error: out of memory running `relief render "),
              std::string::npos)
        << r.output;
    EXPECT_NE(r.output.find("demo.json"), std::string::npos) << "the scene is named";
    EXPECT_FALSE(fs::exists(dir / "big.exr"));
    EXPECT_TRUE(hidden_files(dir).empty());
}

// A cut-off PNG, or one with a damaged chunk (a flipped byte: its CRC fails), is refused before
// it is decoded, so libpng prints nothing of its own: the only line is Relief's.
TEST(Cli, ACutOffOrDamagedPngGetsOneMessage) {
    const fs::path dir = temp_dir("cutoff");
    std::vector<float> noise(128 * 128);
    uint32_t state = 7;
    for (float& v : noise) {
        state = state * 1664525u + 1013904223u;
        v = float(state >> 8) / float(1 << 24);
    }
    write_unorm_image((dir / "whole.png").string(), 128, 128, {"Y"}, noise.data(), 8);
    const std::string whole = slurp(dir / "whole.png");
    std::ofstream(dir / "cut.png", std::ios::binary) << whole.substr(0, whole.size() / 2);
    std::string flipped = whole;
    flipped[flipped.find("IDAT") + 40] ^= 0x5A;
    std::ofstream(dir / "flipped.png", std::ios::binary) << flipped;
    for (const auto& [name, what] :
         {std::pair<std::string, std::string>{"cut.png", "cut.png: the PNG file is cut off"},
          {"flipped.png", "flipped.png: the PNG file is damaged (chunk IDAT at byte "}})
        for (const std::string& cmd :
             {"height2normal " + q(dir / name) + " -o " + q(dir / "n.png") + " --depth 0.1 -q",
              "diff " + q(dir / name) + " " + q(dir / "whole.png")}) {
            const test::RunResult r = test::run_command(std::string(RELIEF_BINARY) + " " + cmd);
            EXPECT_EQ(r.exit_code, 2) << r.output;
            EXPECT_NE(r.output.find(what), std::string::npos) << r.output;
            EXPECT_EQ(r.output.find("libpng"), std::string::npos) << r.output;
            EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
        }
}

}  // namespace
}  // namespace relief

namespace relief {
namespace {

// OIIO keeps an ImageBuf's header in its process-wide ImageCache, by file name: a file
// rewritten under its name (a compare unit rendered again) was decoded with the older size,
// past the end of its buffer (the texture fuzzer found it as heap corruption). Images are read
// straight from the file.
TEST(ImageRead, AFileRewrittenUnderItsNameIsReadAnew) {
    const fs::path dir = temp_dir("reread");
    const std::string path = (dir / "image.png").string();
    for (int size : {2, 16, 4}) {
        const std::vector<float> grey(size_t(size) * size, 0.25f * float(size % 3));
        write_unorm_image(path, size, size, {"Y"}, grey.data(), 8);
        const ImageData img = read_image(path);
        EXPECT_EQ(img.width, size);
        EXPECT_EQ(img.height, size);
        ASSERT_EQ(img.pixels.size(), size_t(size) * size);
        EXPECT_NEAR(img.pixels.back(), 0.25f * float(size % 3), 1.0f / 255.0f);
    }
}

}  // namespace
}  // namespace relief
