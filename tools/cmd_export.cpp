// tools/cmd_export.cpp: `relief export SCENE -o MESH.gltf` - the geometry a render would trace,
// as glTF: the base meshes (--detail none), or the displaced tessellation of true displacement
// (the high-poly reference a bake and a comparison can use; docs/bake.md).
#include <cstdio>
#include <filesystem>

#include "renderer/scene/gltf_writer.h"
#include "renderer/scene/load.h"
#include "renderer/util/atomic_file.h"
#include "renderer/util/error.h"
#include "tools/commands.h"
#include "tools/render_options.h"

namespace relief::tools {

Runner add_export_command(CLI::App& app) {
    struct Options {
        std::string scene, out, detail;
        int width = 0, height = 0;
    };
    auto o = std::make_shared<Options>();
    CLI::App* cmd = app.add_subcommand(
        "export",
        "Write the geometry of a scene as glTF (.gltf + .bin): its meshes as authored, or "
        "displaced (--detail displacement), in world space");
    add_asset_root_option(cmd);
    cmd->add_option("scene", o->scene, "Scene file or glTF asset")->required();
    cmd->add_option("-o,--output", o->out, "Output .gltf (its buffer is written beside it)")
        ->required();
    cmd->add_option("--detail", o->detail,
                    "Detail mode first (as `relief render --detail`): `displacement` bakes the "
                    "relief into the geometry, `none` keeps the base meshes");
    cmd->add_option("--width", o->width,
                    "Image width that adaptive tessellation sizes micro-edges for (default: "
                    "the scene's)")
        ->check(CLI::Range(1, 16384));
    cmd->add_option("--height", o->height, "Image height for adaptive tessellation")
        ->check(CLI::Range(1, 16384));
    return [o]() {
        if (std::filesystem::path(o->out).extension() != ".gltf")
            throw InputError(o->out + ": the output must be a .gltf file");
        Scene scene = load_scene(o->scene);
        if (!o->detail.empty()) scene.settings.detail = o->detail;
        if (o->width) scene.settings.width = o->width;
        if (o->height) scene.settings.height = o->height;
        check_output_path(o->out);
        const std::string bin = (std::filesystem::path(o->out).parent_path() /
                                 (std::filesystem::path(o->out).stem().string() + ".bin"))
                                    .string();
        check_not_inputs(scene.inputs, {o->out, bin});
        const std::string displacement = prepare_detail(scene);
        write_gltf(scene.meshes, o->out);
        std::printf("wrote %s: %zu meshes, %zu triangles%s%s\n", o->out.c_str(),
                    scene.meshes.size(), scene.triangle_count(), displacement.empty() ? "" : "; ",
                    displacement.c_str());
        return 0;
    };
}

}  // namespace relief::tools
