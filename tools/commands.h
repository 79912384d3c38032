// tools/commands.h: the subcommands of the `relief` program.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "renderer/scene/gltf_uri.h"
#include "renderer/util/error.h"

namespace relief::tools {

/// Each subcommand registers its options on `app` and returns the function that runs it
/// (returning the process exit code: 0 ok, 1 comparison failed or lint findings, 2 bad input).
using Runner = std::function<int()>;
Runner add_render_command(CLI::App& app);
Runner add_diff_command(CLI::App& app);
Runner add_compare_command(CLI::App& app);
Runner add_plugins_command(CLI::App& app);
Runner add_bench_command(CLI::App& app);
Runner add_tangents_command(CLI::App& app);
Runner add_lint_command(CLI::App& app);
Runner add_height2normal_command(CLI::App& app);
Runner add_normal2height_command(CLI::App& app);
Runner add_bake_command(CLI::App& app);
Runner add_export_command(CLI::App& app);
Runner add_schema_command(CLI::App& app);
Runner add_merge_command(CLI::App& app);

/// Refuses to write `output` when it is the file `input` (directly or through another
/// spelling): a run must never destroy what it reads.
inline void check_not_input(const std::string& input, const std::string& output) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const bool same = fs::exists(output, ec)
                          ? fs::equivalent(input, output, ec)
                          : fs::weakly_canonical(input, ec) == fs::weakly_canonical(output, ec);
    if (same)
        throw InputError(output + ": the output is the input file " + input +
                         "; refusing to overwrite it");
}

/// `--asset-root DIR` (repeatable) on a command that loads glTF files: folders outside each
/// asset's own from which its uris may read (a texture folder shared beside the models); and
/// `--gltf-light-units`. Set as the options are parsed, before the command runs.
inline void add_asset_root_option(CLI::App* cmd) {
    cmd->add_option_function<std::vector<std::string>>(
           "--asset-root",
           [](const std::vector<std::string>& roots) { gltf::set_asset_roots(roots); },
           "A folder outside a glTF asset's own that its uris may read (repeatable); without it "
           "uris, \"..\" and symbolic links may not leave the asset's folder")
        ->check(CLI::ExistingDirectory);
    cmd->add_option_function<std::string>(
           "--gltf-light-units",
           [](const std::string& units) {
               gltf::set_light_units(units == "radiometric" ? gltf::LightUnits::Radiometric
                                                            : gltf::LightUnits::Photometric);
           },
           "KHR_lights_punctual intensities: photometric (candela and lux, divided by 683 lm/W, "
           "as Blender imports them; the default) or radiometric (read as W/sr and W/m^2)")
        ->check(CLI::IsMember({"photometric", "radiometric"}));
}

/// `I/N` of an option such as `--tile` or `--shard`: part I of N, 0 <= I < N. InputError
/// naming the option and its text otherwise.
inline std::pair<int, int> parse_part(const std::string& option, const std::string& text) {
    int index = 0, count = 0;
    char slash = 0, rest = 0;
    if (std::sscanf(text.c_str(), "%d%c%d%c", &index, &slash, &count, &rest) != 3 || slash != '/' ||
        count < 1 || index < 0 || index >= count)
        throw InputError(option + " " + text + ": expected I/N with 0 <= I < N");
    return {index, count};
}

/// check_not_input for every pair of a file the command read and a file it will write.
inline void check_not_inputs(const std::vector<std::string>& inputs,
                             const std::vector<std::string>& outputs) {
    for (const std::string& output : outputs)
        for (const std::string& input : inputs) check_not_input(input, output);
}

}  // namespace relief::tools
