// tools/commands.h: the subcommands of the `relief` program.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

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

}  // namespace relief::tools
