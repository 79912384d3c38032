// tools/cmd_render.cpp: `relief render SCENE -o OUT.exr`.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <tuple>

#include "renderer/accel/accel.h"
#include "renderer/film/film.h"
#include "renderer/film/film_parts.h"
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
    auto spp_range = std::make_shared<std::string>();
    cmd->add_option("--spp-range", *spp_range,
                    "A:B: take only samples A to B-1 of each pixel's --spp, and write their exact "
                    "sums (no preview); relief merge adds the ranges up to the whole render");
    auto band_rows = std::make_shared<int>(0);
    cmd->add_option("--band-rows", *band_rows,
                    "Render and write the image in bands of this many rows, holding two bands in "
                    "memory, one rendering and one being written (default: images whose film "
                    "needs over 0.5 GB, in bands of 64 rows)")
        ->check(CLI::Range(1, 16384));
    add_render_options(*cmd, *opts);
    return [opts, out, png, tile, spp_range, band_rows]() {
        int tile_index = 0, tile_count = 0;
        if (!tile->empty()) {
            std::tie(tile_index, tile_count) = parse_part("--tile", *tile);
            *png = false;
        }
        int sample_begin = 0, sample_end = 0;
        if (!spp_range->empty()) {
            char colon = 0, rest = 0;
            if (std::sscanf(spp_range->c_str(), "%d%c%d%c", &sample_begin, &colon, &sample_end,
                            &rest) != 3 ||
                colon != ':' || sample_begin < 0 || sample_end <= sample_begin)
                throw InputError("--spp-range " + *spp_range + ": expected A:B with 0 <= A < B");
            *png = false;
        }
        Scene scene = [&] {
            PhaseNote note("render: loading " + opts->scene, opts->quiet);
            return load_scene(opts->scene);
        }();
        apply_render_options(*opts, scene.settings);
        if (sample_end > scene.settings.spp)
            throw InputError("--spp-range " + *spp_range + ": the render takes " +
                             std::to_string(scene.settings.spp) + " samples per pixel (--spp)");
        constexpr int kBlock = PixelSums::kBlock;
        if (sample_end > 0 && (sample_begin % kBlock != 0 ||
                               (sample_end % kBlock != 0 && sample_end != scene.settings.spp)))
            throw InputError("--spp-range " + *spp_range + ": A and B must be multiples of " +
                             std::to_string(kBlock) + " (B may also be the --spp, " +
                             std::to_string(scene.settings.spp) +
                             "): samples are summed exactly in blocks of " +
                             std::to_string(kBlock));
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
        if (sample_end > 0) {
            ro.sample_begin = sample_begin;
            ro.sample_end = sample_end;
            ro.keep_sums = true;
        }
        const int film_rows = (rows.second < 0 ? scene.settings.height : rows.second) - rows.first;
        constexpr double kStreamBytes = 0.5e9;
        if (*band_rows == 0 && sample_end == 0 &&
            Film::bytes_needed(scene.settings.width, film_rows) > kStreamBytes)
            *band_rows = 64;
        if (*band_rows > 0 && sample_end > 0)
            throw InputError(
                "--band-rows: a part of the samples (--spp-range) is written whole; "
                "split a large image with --tile as well");

        RenderStats stats;
        stats.displacement = displacement;
        const Camera camera = select_camera(scene, scene.settings);
        const ExrCameraMatrices matrices =
            exr_camera_matrices(camera, scene.settings.width, scene.settings.height);
        // A band of --tile or a part of the samples keeps float, whatever --half says:
        // relief merge picks the pixel types from the whole image's values, as one render does.
        const bool partial = tile_count > 0 || sample_end > 0;
        const bool half = scene.settings.half_float && !partial;
        const auto part_metadata = [&] {
            std::map<std::string, std::string> m = render_metadata(scene, stats);
            if (tile_count > 0) m["relief:tile"] = *tile;
            if (sample_end > 0)
                m["relief:samples"] =
                    std::to_string(sample_begin) + ":" + std::to_string(sample_end);
            return m;
        };
        std::string png_path = *png ? png_out : "";
        // The EXR and its preview are replaced together: both or neither.
        OutputGroup outputs;
        if (*band_rows > 0) {
            // Streamed: the header goes first, before the render's time is known.
            ro.band_rows = *band_rows;
            stats.bvh_bytes = accel.bytes();
            stats.camera = camera.name;
            std::map<std::string, std::string> metadata = part_metadata();
            metadata.erase("relief:render_seconds");
            const int height = scene.settings.height, width = scene.settings.width;
            write_atomically(*out, [&](const std::string& exr_tmp) {
                ExrWriter exr(exr_tmp, *out, width, height, streamed_exr_float_channels(half),
                              metadata, &matrices, rows);
                const auto run = [&](PngPreviewWriter* preview) {
                    // Each band is compressed and written while the next one renders.
                    std::unique_ptr<BackgroundBandWriter> writer;
                    render_bands(scene, accel, scene.settings, ro, stats, [&](Film& band) {
                        if (!writer)
                            writer =
                                std::make_unique<BackgroundBandWriter>(band, [&](const Film& done) {
                                    exr.write(done);
                                    if (preview) preview->write(done);
                                });
                        writer->hand(band);
                    });
                    if (writer) writer->finish();
                    progress.finish();
                    exr.close();
                    if (preview) preview->close();
                };
                if (png_path.empty()) return run(nullptr);
                write_atomically(png_path, [&](const std::string& png_tmp) {
                    PngPreviewWriter preview(png_tmp, png_path, width, height,
                                             scene.settings.exposure);
                    run(&preview);
                });
            });
        } else {
            Film film = render(scene, accel, scene.settings, ro, stats);
            progress.finish();
            if (sample_end > 0)
                write_sample_part(film, *out, part_metadata(), &matrices);
            else
                write_exr(film, *out, half, part_metadata(), &matrices);
            if (!png_path.empty()) write_png_preview(film, png_path, scene.settings.exposure);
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
