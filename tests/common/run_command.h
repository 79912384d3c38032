// tests/common/run_command.h: runs a shell command line and captures its output and exit code
// (the CLI tests run the `relief` binary through it).
#pragma once

#include <string>

namespace relief::test {

struct RunResult {
    int exit_code = -1;  ///< -1 when the command did not exit normally
    std::string output;  ///< stdout and stderr together
};

/// Runs `command_line` through the shell with stderr merged into stdout.
RunResult run_command(const std::string& command_line);

}  // namespace relief::test
