// tools/cmd_render.cpp: `relief render SCENE -o OUT.exr`.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>

#include "renderer/accel/accel.h"
#include "renderer/film/film.h"
#include "renderer/integrators/render.h"
#include "renderer/scene/detail_mode.h"
#include "renderer/scene/load.h"
#include "renderer/util/atomic_file.h"
#include "renderer/util/error.h"
#include "renderer/util/progress.h"
#include "tools/commands.h"
#include "tools/render_options.h"

namespace relief::tools {

Runner add_render_command(CLI::App& app) {
    CLI::App* cmd =
        app.add_subcommand("render", "Render a scene file (.json) or a glTF (.gltf/.glb)");
    add_asset_root_option(cmd);
    auto opts = std::make_shared<RenderCliOptions>();
    auto out = std::make_shared<std::string>();
    auto png = std::make_shared<bool>(true);
    cmd->add_option("scene", opts->scene, "Scene file or glTF asset")->required();
    cmd->add_option("-o,--output", *out, "Output layered EXR (a PNG preview is written beside it)")
        ->required();
    cmd->add_flag("!--no-png", *png, "Do not write the PNG preview");
    auto tile = std::make_shared<std::string>();
    cmd->add_option("--tile", *tile,
                    "I/N: render only band I of N equal bands of rows (0 <= I < N), as an EXR of "
                    "that band (no preview); relief merge joins the bands into the whole image");
    add_render_options(*cmd, *opts);
    return [opts, out, png, tile]() {
        int tile_index = 0, tile_count = 0;
        if (!tile->empty()) {
            char slash = 0, rest = 0;
            if (std::sscanf(tile->c_str(), "%d%c%d%c", &tile_index, &slash, &tile_count, &rest) !=
                    3 ||
                slash != '/' || tile_count < 1 || tile_index < 0 || tile_index >= tile_count)
                throw InputError("--tile " + *tile + ": expected I/N with 0 <= I < N");
            *png = false;
        }
        Scene scene = [&] {
            PhaseNote note("render: loading " + opts->scene, opts->quiet);
            return load_scene(opts->scene);
        }();
        apply_render_options(*opts, scene.settings);
        const std::string displacement = [&] {
            PhaseNote note("render: preparing the detail (tessellation, height bounds)",
                           opts->quiet);
            return prepare_detail(scene);
        }();
        const std::filesystem::path out_path(*out);
        if (out_path.extension() != ".exr")
            throw InputError(*out + ": the output must be an .exr file");
        // Both outputs must be writable before the render starts (none is written otherwise),
        // and neither may be a file the scene was read from (a texture named like the preview).
        const std::string png_out = std::filesystem::path(*out).replace_extension(".png").string();
        check_output_path(*out);
        if (*png) check_output_path(png_out);
        check_not_inputs(scene.inputs, *png ? std::vector<std::string>{*out, png_out}
                                            : std::vector<std::string>{*out});

        std::optional<Accel> built;
        {
            PhaseNote note("render: building the BVH", opts->quiet);
            built.emplace(scene);
        }
        Accel& accel = *built;
        Progress progress("render", opts->quiet);
        RenderOptions ro;
        ro.threads = resolve_threads(opts->threads, opts->quiet);
        ro.progress = [&progress](double f) { progress.update(f); };
        std::pair<int, int> rows{0, -1};
        if (tile_count > 0) {
            if (tile_count > scene.settings.height)
                throw InputError("--tile " + *tile + ": more bands than the image's " +
                                 std::to_string(scene.settings.height) + " rows");
            rows = tile_rows(tile_index, tile_count, scene.settings.height);
            ro.row_begin = rows.first;
            ro.row_end = rows.second;
        }
        RenderStats stats;
        Film film = render(scene, accel, scene.settings, ro, stats);
        stats.displacement = displacement;
        progress.finish();

        // The EXR and its preview are replaced together: both or neither.
        OutputGroup outputs;
        const ExrCameraMatrices matrices = exr_camera_matrices(
            select_camera(scene, scene.settings), scene.settings.width, scene.settings.height);
        std::map<std::string, std::string> metadata = render_metadata(scene, stats);
        if (tile_count > 0) metadata["relief:tile"] = *tile;
        write_exr(film, *out, scene.settings.half_float, metadata, &matrices, rows);
        std::string png_path;
        if (*png) {
            png_path = png_out;
            write_png_preview(film, png_path, scene.settings.exposure);
        }
        outputs.commit();
        for (const std::string& e : scene.textures->take_errors())
            std::fprintf(stderr, "relief: warning: texture read failed: %s\n", e.c_str());
        if (stats.bad_samples)
            std::fprintf(
                stderr, "relief: warning: %llu NaN/Inf samples discarded (first at pixel %d, %d)\n",
                (unsigned long long)stats.bad_samples, stats.bad_x, stats.bad_y);
        if (!opts->quiet) print_summary(scene, stats, *out, png_path);
        return 0;
    };
}

}  // namespace relief::tools
