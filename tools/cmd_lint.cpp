// tools/cmd_lint.cpp: `relief lint MODEL` - normal-mapping problems of a glTF asset, each with
// the file, the JSON path and an explanation. Exit 0 clean, 1 findings, 2 unreadable input.
#include <cctype>
#include <cstdio>
#include <filesystem>

#include "renderer/scene/normal_lint.h"
#include "renderer/util/error.h"
#include "tools/commands.h"

namespace relief::tools {

Runner add_lint_command(CLI::App& app) {
    struct Options {
        std::string model;
        bool json = false;
    };
    auto o = std::make_shared<Options>();
    CLI::App* cmd = app.add_subcommand(
        "lint",
        "Report normal-mapping problems (DirectX green, sRGB normal maps, texels below the "
        "surface, missing uvs or tangents, mixed handedness); exit 1 when there are findings");
    add_asset_root_option(cmd);
    cmd->add_option("model", o->model, "glTF model (.gltf or .glb)")->required();
    cmd->add_flag("--json", o->json, "Print the findings as JSON");
    return [o]() {
        std::string ext = std::filesystem::path(o->model).extension().string();
        for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
        if (ext != ".gltf" && ext != ".glb")
            throw InputError(
                o->model + ": relief lint reads glTF files (.gltf, .glb)" +
                (ext == ".obj" || ext == ".ply"
                     ? "; an OBJ or PLY file is checked as `relief render` loads it (numbers, "
                       "indices, maps: docs/mesh-files.md)"
                 : ext == ".json" ? "; a scene file is checked as `relief render` loads it"
                                  : ""));
        const GltfDocument doc = read_gltf_document(o->model, /*allow_missing_uv_sets=*/true);
        const LintResult result = lint_document(doc);
        const std::vector<LintFinding>& findings = result.findings;
        if (o->json) {
            std::printf("%s\n", lint_json(o->model, result).dump(2).c_str());
        } else {
            for (const LintFinding& f : findings)
                std::printf("%s: %s [%s]: %s\n", Location{f.file, f.path}.str().c_str(),
                            f.severity.c_str(), f.code.c_str(), f.message.c_str());
            std::printf("%s: %zu finding%s\n", o->model.c_str(), findings.size(),
                        findings.size() == 1 ? "" : "s");
        }
        return findings.empty() ? 0 : 1;
    };
}

}  // namespace relief::tools
