// tools/cmd_plugins.cpp: `relief plugins` - every plugin with its parameters, and their
// conformance checks (`--check [NAME]`, renderer/conformance/plugin_checks.h).
#include <cstdio>

#include "renderer/conformance/plugin_checks.h"
#include "renderer/shading/plugin_docs.h"
#include "renderer/util/atomic_file.h"
#include "tools/commands.h"

namespace relief::tools {

namespace {

int run_checks(const std::string& name) {
    const std::string scratch = make_temp_folder("relief-plugin-check");
    std::vector<PluginCheckResult> results;
    try {
        results = check_plugins(name, scratch, [](const std::string& plugin) {
            std::fprintf(stderr, "plugins --check: %s ...\n", plugin.c_str());
        });
    } catch (...) {
        std::error_code ec;
        std::filesystem::remove_all(scratch, ec);
        throw;
    }
    std::error_code ec;
    std::filesystem::remove_all(scratch, ec);
    int failed = 0;
    for (const PluginCheckResult& r : results) {
        const std::string from = r.origin.empty() ? "built into Relief" : r.origin;
        if (r.ok()) {
            std::printf("%-16s passed %3d checks in %5.1f s  (%s)\n", r.plugin.c_str(), r.checks,
                        r.seconds, from.c_str());
            continue;
        }
        ++failed;
        std::printf("%-16s FAILED %zu of %d checks  (%s)\n", r.plugin.c_str(), r.failures.size(),
                    r.checks, from.c_str());
        // The first few (each names its check, variant and direction); the rest counted.
        constexpr size_t kShown = 6;
        for (size_t i = 0; i < r.failures.size() && i < kShown; ++i)
            std::printf("    %s\n", r.failures[i].c_str());
        if (r.failures.size() > kShown)
            std::printf("    ... and %zu more\n", r.failures.size() - kShown);
    }
    std::printf("%zu plugin(s) checked, %d failed\n", results.size(), failed);
    return failed == 0 ? 0 : 1;
}

}  // namespace

Runner add_plugins_command(CLI::App& app) {
    auto markdown = std::make_shared<bool>(false);
    auto check = std::make_shared<bool>(false);
    auto name = std::make_shared<std::string>();
    CLI::App* cmd =
        app.add_subcommand("plugins", "List every plugin with its parameters, defaults and ranges");
    cmd->add_flag("--markdown", *markdown, "Print the Markdown reference (docs/plugins.md)");
    cmd->add_flag("--check", *check,
                  "Run the conformance checks (energy, reciprocity, chi-square sampling, finite "
                  "values, identity at zero strength, normals, modes) on every plugin or on NAME; "
                  "exit 1 when one fails");
    cmd->add_option("name", *name, "With --check: the one plugin to check");
    return [markdown, check, name]() {
        if (*check) return run_checks(*name);
        if (!name->empty()) throw InputError("plugins " + *name + ": a name goes with --check");
        const std::string text = *markdown ? plugins_markdown() : plugins_text();
        std::fwrite(text.data(), 1, text.size(), stdout);
        return 0;
    };
}

}  // namespace relief::tools
