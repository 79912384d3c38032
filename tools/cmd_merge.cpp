// tools/cmd_merge.cpp: `relief merge -o OUT.exr PART.exr...` - joins the parts that `relief
// render --tile I/N` (bands of rows) and `--spp-range A:B` (ranges of samples) wrote into the
// whole image, pixel for pixel what one process renders (every pixel is computed from the seed
// and the pixel alone, and sample ranges add up exactly: renderer/film/film_parts.h).
#include <cstdio>
#include <filesystem>

#include "renderer/film/film_parts.h"
#include "renderer/util/atomic_file.h"
#include "renderer/util/error.h"
#include "tools/commands.h"

namespace relief::tools {

Runner add_merge_command(CLI::App& app) {
    struct Options {
        std::vector<std::string> parts;
        std::string out;
    };
    auto o = std::make_shared<Options>();
    CLI::App* cmd = app.add_subcommand(
        "merge",
        "Join the parts of relief render --tile I/N and --spp-range A:B into the whole image "
        "(an EXR with the same pixels, layers and header as one render)");
    cmd->add_option("parts", o->parts, "The parts' EXRs (any order)")->required();
    cmd->add_option("-o,--output", o->out, "The whole image (.exr)")->required();
    return [o]() {
        if (std::filesystem::path(o->out).extension() != ".exr")
            throw InputError(o->out + ": the output must be an .exr file");
        check_output_path(o->out);
        const MergeSummary m = merge_parts(o->parts, o->out);
        std::printf("relief merge: %zu parts -> %s (%dx%d, %.3f s of rendering)\n", m.parts,
                    o->out.c_str(), m.width, m.height, m.render_seconds);
        return 0;
    };
}

}  // namespace relief::tools
