// tools/cmd_tangents.cpp: `relief tangents MODEL` - where each primitive's tangent frame comes
// from and how sound it is; --dump the per-corner tangents, --write a copy with MikkTSpace
// TANGENT added (docs/tangents-and-lint.md).
#include <tiny_gltf.h>

#include <cstdio>
#include <filesystem>

#include "renderer/scene/tangent_report.h"
#include "renderer/util/atomic_file.h"
#include "renderer/util/error.h"
#include "tools/commands.h"

namespace relief::tools {

namespace {

void print_report(const std::string& model, const std::vector<PrimitiveTangentReport>& report) {
    std::printf("%s: %zu primitives\n", model.c_str(), report.size());
    for (const PrimitiveTangentReport& r : report) {
        std::printf("%s\n", r.path.c_str());
        if (!r.triangles) {
            std::printf("  points or lines: no tangent frame\n");
            continue;
        }
        const char* why = r.source == TangentSource::Supplied    ? "TANGENT with NORMAL"
                          : r.source == TangentSource::Generated ? "MikkTSpace at load"
                          : r.source == TangentSource::Missing
                              ? "would be generated, but the uv set is missing"
                              : "no normalTexture: no tangent frame needed";
        std::printf("  tangents        %s (%s)%s\n", tangent_source_name(r.source), why,
                    r.tangents_ignored ? "; TANGENT ignored: no NORMAL" : "");
        std::printf("  uv set          TEXCOORD_%d%s\n", r.uv_set,
                    r.has_uv_set ? "" : " (missing)");
        std::printf("  triangles       %zu (zero area: %zu position, %zu uv)\n", r.triangle_count,
                    r.degenerate_position_triangles, r.degenerate_uv_triangles);
        if (r.has_uv_set)
            std::printf("  uv islands      %zu (%zu mirrored)\n", r.uv_islands,
                        r.mirrored_uv_islands);
        if (r.source == TangentSource::Supplied || r.source == TangentSource::Generated)
            std::printf("  mixed-w tris    %zu\n", r.mixed_w_triangles);
        if (r.source != TangentSource::Supplied) continue;
        std::printf("  max |N.T|       %.3g\n", r.max_normal_dot_tangent);
        std::printf("  non-unit        %zu\n", r.non_unit_tangents);
        if (r.compared)
            std::printf("  vs MikkTSpace   max %.3g degrees, %zu corners of other sign\n",
                        r.max_angle_to_mikktspace_degrees, r.sign_disagreements);
    }
}

}  // namespace

Runner add_tangents_command(CLI::App& app) {
    struct Options {
        std::string model, write, dump;
        bool json = false, quiet = false;
    };
    auto o = std::make_shared<Options>();
    CLI::App* cmd = app.add_subcommand(
        "tangents",
        "Report where each primitive's tangents come from and how sound they are; write a copy "
        "with MikkTSpace tangents added");
    add_asset_root_option(cmd);
    cmd->add_option("model", o->model, "glTF model (.gltf or .glb)")->required();
    cmd->add_flag("--json", o->json, "Print the report as JSON");
    cmd->add_option("--write", o->write,
                    "Write the model with TANGENT added where it lacks one (.gltf: buffers "
                    "embedded; .glb); never the input file");
    cmd->add_option(
        "--dump", o->dump,
        "Write the tangent of every triangle corner as JSON (docs/tangents-and-lint.md)");
    cmd->add_flag("-q,--quiet", o->quiet, "No messages about written files");
    return [o]() {
        if (!o->write.empty()) check_not_input(o->model, o->write);
        if (!o->dump.empty()) check_not_input(o->model, o->dump);
        const GltfDocument doc = read_gltf_document(o->model);
        // Nor the files the model reads: its buffers and images.
        for (const std::string& out : {o->write, o->dump}) {
            if (out.empty()) continue;
            for (const tinygltf::Buffer& b : doc.model->buffers)
                if (!b.uri.empty() && b.uri.rfind("data:", 0) != 0)
                    check_not_input((std::filesystem::path(doc.base_dir) / b.uri).string(), out);
            for (const std::string& image : doc.image_files) check_not_input(image, out);
        }
        const std::vector<PrimitiveTangentReport> report = tangent_report(doc);
        if (o->json)
            std::printf("%s\n", tangent_report_json(o->model, report).dump(2).c_str());
        else
            print_report(o->model, report);
        if (!o->dump.empty()) {
            write_text_atomically(o->dump, tangent_dump_json(doc).dump() + "\n");
            if (!o->quiet) std::fprintf(stderr, "wrote %s\n", o->dump.c_str());
        }
        if (!o->write.empty()) {
            const TangentWriteResult w = write_with_tangents(doc, o->write);
            if (!o->quiet) {
                std::fprintf(stderr, "wrote %s: TANGENT added to %zu primitives\n",
                             o->write.c_str(), w.added.size());
                for (const std::string& s : w.skipped)
                    std::fprintf(stderr, "  left without TANGENT: %s\n", s.c_str());
            }
        }
        return 0;
    };
}

}  // namespace relief::tools
