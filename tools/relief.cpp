// tools/relief.cpp: the `relief` program. Dispatches to subcommands; every error becomes one
// clear message and an exit code (0 success, 1 comparison failed, 2 bad input or usage).
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "renderer/scene/json_reader.h"
#include "renderer/shading/plugin_library.h"
#include "renderer/util/error.h"
#include "renderer/util/process.h"
#include "tools/commands.h"

int main(int argc, char** argv) {
    // Denormals flushed to zero (Embree tutorials): avoids slow paths in traversal and shading.
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
    // A run stopped by Ctrl-C, `kill` or a closed terminal removes the files it was writing.
    relief::install_signal_cleanup();

    CLI::App app{"Relief: a path tracer for comparing surface-detail techniques", "relief"};
    app.require_subcommand(1);
    app.set_version_flag("--version", std::string("relief ") + RELIEF_VERSION);
    // Plugin libraries (renderer/shading/plugin_library.h): `--plugins DIR`, before or after
    // the command's name, and the folders of RELIEF_PLUGIN_PATH; loaded before the command runs.
    std::vector<std::string> plugin_folders;
    app.add_option("--plugins", plugin_folders,
                   "A folder of plugin libraries (*.so) to load (repeatable); RELIEF_PLUGIN_PATH "
                   "lists more, colon-separated")
        ->type_name("DIR");
    app.fallthrough();
    std::map<CLI::App*, relief::tools::Runner> runners;
    auto add = [&](relief::tools::Runner (*make)(CLI::App&)) {
        const size_t before = app.get_subcommands({}).size();
        relief::tools::Runner run = make(app);
        auto subs = app.get_subcommands({});
        if (subs.size() > before) runners[subs.back()] = std::move(run);
    };
    add(relief::tools::add_render_command);
    add(relief::tools::add_compare_command);
    add(relief::tools::add_diff_command);
    add(relief::tools::add_plugins_command);
    add(relief::tools::add_bench_command);
    add(relief::tools::add_tangents_command);
    add(relief::tools::add_lint_command);
    add(relief::tools::add_height2normal_command);
    add(relief::tools::add_normal2height_command);
    add(relief::tools::add_bake_command);
    add(relief::tools::add_export_command);
    add(relief::tools::add_schema_command);
    add(relief::tools::add_merge_command);
    // A first word that names no command: say so (CLI11 would only say one is required).
    if (argc >= 2 && argv[1][0] != '-') {
        std::vector<std::string> names;
        for (const CLI::App* sub : app.get_subcommands({})) names.push_back(sub->get_name());
        if (std::find(names.begin(), names.end(), argv[1]) == names.end()) {
            std::string msg = std::string("unknown command \"") + argv[1] + "\"; expected one of " +
                              relief::join_names(names);
            const std::string guess = relief::closest_name(argv[1], names);
            if (!guess.empty()) msg += " (did you mean \"" + guess + "\"?)";
            std::fprintf(stderr, "relief: error: %s\nRun with --help for more information.\n",
                         msg.c_str());
            return 2;
        }
    }
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ExtrasError& e) {
        // An option the command does not have: name the closest one it has (`--sp` for
        // `--spp`), as for commands.
        const CLI::App* sub = argc >= 2 && argv[1][0] != '-' ? app.get_subcommand(argv[1]) : &app;
        std::vector<std::string> names;
        for (const CLI::Option* o : sub->get_options())
            for (const std::string& n : o->get_lnames()) names.push_back("--" + n);
        for (int i = 1; i < argc; ++i) {
            const std::string word = argv[i];
            if (word.rfind("-", 0) != 0 || word == "-" || word == "--") continue;
            const std::string flag = word.substr(0, word.find('='));
            bool known = false;
            for (const CLI::Option* o : sub->get_options()) known = known || o->check_name(flag);
            if (known) continue;
            std::string msg = "unknown option " + flag + " for `relief " + sub->get_name() + "`";
            const std::string guess = relief::closest_name(flag, names);
            if (!guess.empty()) msg += " (did you mean " + guess + "?)";
            std::fprintf(stderr, "relief: error: %s\nRun `relief %s --help` for its options.\n",
                         msg.c_str(), sub->get_name().c_str());
            return 2;
        }
        app.exit(e);
        return 2;
    } catch (const CLI::ParseError& e) {
        app.exit(e);
        return 2;
    }
    try {
        relief::load_plugin_path_from_environment();
        for (const std::string& folder : plugin_folders)
            relief::load_plugin_folder(folder, "--plugins");
        for (CLI::App* sub : app.get_subcommands())
            if (runners.count(sub)) return runners[sub]();
        return 2;
    } catch (const relief::InputError& e) {
        std::fprintf(stderr, "relief: error: %s\n", e.what());
        return 2;
    } catch (const std::bad_alloc&) {
        // Which scene was too big: the command line names it (and its size options).
        std::string command = "relief";
        for (int i = 1; i < argc; ++i) command += std::string(" ") + argv[i];
        std::fprintf(stderr,
                     "relief: error: out of memory running `%s`: the scene needs more memory "
                     "than this machine can give (lower --width/--height, the displacement's "
                     "tessellation or the texture sizes); no output was written\n",
                     command.c_str());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "relief: error: %s\n", e.what());
        return 2;
    }
}
