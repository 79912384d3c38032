// tests/common/run_command.cpp
#include "tests/common/run_command.h"

#include <sys/wait.h>

#include <array>
#include <cstdio>

namespace relief::test {

RunResult run_command(const std::string& command_line) {
    const std::string cmd = command_line + " 2>&1";
    RunResult r;
    FILE* pipe = popen(cmd.c_str(), "r");
    if (!pipe) return r;
    std::array<char, 4096> buf;
    size_t n;
    while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
    const int status = pclose(pipe);
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

}  // namespace relief::test
