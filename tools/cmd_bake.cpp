// tools/cmd_bake.cpp: `relief bake HIGH LOW -o DIR` - maps of a high-poly mesh on a low-poly
// one's uv layout (docs/bake.md), and a scene that renders LOW with them.
#include <tbb/task_arena.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <tuple>

#include "renderer/bake/bake.h"
#include "renderer/bake/bake_parts.h"
#include "renderer/film/film.h"
#include "renderer/scene/gltf_writer.h"
#include "renderer/scene/load.h"
#include "renderer/util/atomic_file.h"
#include "renderer/util/error.h"
#include "renderer/util/progress.h"
#include "tools/commands.h"
#include "tools/render_options.h"

namespace relief::tools {

namespace {

namespace fs = std::filesystem;

/// Loads a glTF mesh for baking; the message names which side it is.
Scene load_mesh(const std::string& path, const char* role) {
    const std::string ext = fs::path(path).extension().string();
    if (ext != ".gltf" && ext != ".glb")
        throw InputError(path + ": the " + std::string(role) +
                         " mesh must be a .gltf or .glb file");
    Scene scene = load_scene(path);
    if (scene.meshes.empty()) throw InputError(path + ": has no meshes to bake");
    // Bake rays run along the grid of texels and meet shared edges exactly; traced watertight,
    // as displaced geometry is, none slips through between two triangles.
    for (Mesh& m : scene.meshes) m.displaced = true;
    return scene;
}

/// `relief bake`'s command line, as parsed.
struct BakeCliOptions {
    std::string high, low, out, cage;
    BakeOptions bake;
    std::string ray_normals = "averaged", y = "gl";
    int bits = 8;
    bool quiet = false, write_gltf = false, exr = false;
    std::string tile;
    int merge_tiles = 0, threads = 0;
};

/// The bake as the command line asks for it (add_bake_command).
int run_bake(const std::shared_ptr<BakeCliOptions>& o) {
    o->bake.averaged_normals = o->ray_normals == "averaged";
    o->bake.dx = o->y == "dx";
    int tile_index = 0, tile_count = 0;
    if (!o->tile.empty()) {
        std::tie(tile_index, tile_count) = parse_part("--tile", o->tile);
        if (tile_count > o->bake.size)
            throw InputError("--tile " + o->tile + ": more bands than the maps' " +
                             std::to_string(o->bake.size) + " rows");
        if (o->merge_tiles > 0) throw InputError("--tile and --merge-tiles exclude each other");
    }
    for (const std::string& input : {o->high, o->low})
        if (!fs::is_regular_file(input)) throw InputError(input + ": file not found");
    const Scene high = load_mesh(o->high, "high-poly");
    const Scene low = load_mesh(o->low, "low-poly");
    Scene cage;
    if (!o->cage.empty()) {
        if (!fs::is_regular_file(o->cage)) throw InputError(o->cage + ": file not found");
        cage = load_mesh(o->cage, "cage");
        o->bake.cage = &cage;
    }
    std::error_code ec;
    fs::create_directories(o->out, ec);
    if (!fs::is_directory(o->out)) throw InputError(o->out + ": cannot create the output folder");
    const fs::path dir(o->out);
    std::vector<std::string> inputs = high.inputs;
    inputs.insert(inputs.end(), low.inputs.begin(), low.inputs.end());
    if (o->bake.cage) inputs.insert(inputs.end(), cage.inputs.begin(), cage.inputs.end());
    std::vector<std::string> outputs;
    if (tile_count > 0)
        outputs.push_back(bake_part_path(o->out, tile_index, tile_count));
    else
        for (const char* name : {"normal.png", "normal_object.png", "normal.exr",
                                 "normal_object.exr", "height.exr", "height.png", "mask.png",
                                 "bake.json", "scene.json", "low_baked.gltf", "low_baked.bin"})
            outputs.push_back((dir / name).string());
    check_not_inputs(inputs, outputs);
    for (const std::string& out : outputs) check_output_path(out);
    // What a band's texels depend on: its inputs and the tracing options (not --padding,
    // --bits, --exr or --write-gltf, which only the finishing step uses).
    const auto absolute = [](const std::string& p) {
        return p.empty() ? p : fs::absolute(p).lexically_normal().string();
    };
    char reach[80];
    std::snprintf(reach, sizeof reach, "%.9g/%.9g", o->bake.front, o->bake.back);
    const std::string key = absolute(o->high) + "|" + absolute(o->low) + "|" + absolute(o->cage) +
                            "|size " + std::to_string(o->bake.size) + "|samples " +
                            std::to_string(o->bake.samples) + "|uv " +
                            std::to_string(o->bake.uv_set) + "|reach " + reach + "|" +
                            o->ray_normals + "|y " + o->y + "|v" + RELIEF_VERSION;

    if (!o->quiet)
        std::fprintf(stderr, "relief bake: %zu high-poly triangles onto %zu low-poly ones\n",
                     high.triangle_count(), low.triangle_count());
    // The bar starts with the rays, after HIGH's BVH is built, so that its ETA holds.
    std::unique_ptr<Progress> progress;
    std::once_flag started;
    const auto trace = [&] {
        return bake_maps(high, low, o->bake, o->low, [&](double f) {
            std::call_once(started,
                           [&] { progress = std::make_unique<Progress>("bake", o->quiet); });
            progress->update(f);
        });
    };
    if (tile_count > 0) {
        std::tie(o->bake.row_begin, o->bake.row_end) =
            tile_rows(tile_index, tile_count, o->bake.size);
        o->bake.finish = false;
        const BakeResult band = trace();
        if (progress) progress->finish();
        const std::string part = bake_part_path(o->out, tile_index, tile_count);
        write_bake_part(band, tile_index, tile_count, key, part);
        if (!o->quiet)
            std::printf("baked band %s (rows %d-%d): %zu rays, %.2f s -> %s\n", o->tile.c_str(),
                        o->bake.row_begin, o->bake.row_end - 1, band.rays, band.seconds,
                        part.c_str());
        return 0;
    }
    BakeResult r;
    if (o->merge_tiles > 0) {
        r = read_bake_parts(o->out, o->merge_tiles, o->bake.size, key);
        finish_bake(r, o->bake);
    } else {
        r = trace();
    }
    if (progress) progress->finish();

    // Every map, sidecar and copy is replaced together, once all are written: a failed
    // write leaves the older bake whole.
    OutputGroup written;
    const int n = r.size;
    const size_t texels = size_t(n) * size_t(n);
    std::vector<float> encoded(texels * 3);
    for (size_t i = 0; i < texels * 3; ++i) encoded[i] = 0.5f * r.normal_tangent[i] + 0.5f;
    write_unorm_image((dir / "normal.png").string(), n, n, {"R", "G", "B"}, encoded.data(),
                      o->bits);
    if (o->exr)
        write_float_image((dir / "normal.exr").string(), n, n, {"R", "G", "B"}, encoded.data());
    for (size_t i = 0; i < texels * 3; ++i) encoded[i] = 0.5f * r.normal_object[i] + 0.5f;
    write_unorm_image((dir / "normal_object.png").string(), n, n, {"R", "G", "B"}, encoded.data(),
                      o->bits);
    if (o->exr)
        write_float_image((dir / "normal_object.exr").string(), n, n, {"R", "G", "B"},
                          encoded.data());
    float scale = 0.0f, midlevel = 0.0f;
    height_scale(r, scale, midlevel);
    std::vector<float> height(texels);
    for (size_t i = 0; i < texels; ++i)
        height[i] = std::clamp(r.distance[i] / scale + midlevel, 0.0f, 1.0f);
    write_float_image((dir / "height.exr").string(), n, n, {"Y"}, height.data());
    write_unorm_image((dir / "height.png").string(), n, n, {"Y"}, height.data(), 16);
    // The mask: white where every sample hit HIGH, red where LOW's samples missed it,
    // black outside LOW's uv islands (partial coverage in between).
    std::vector<float> mask(texels * 3);
    for (size_t i = 0; i < texels; ++i) {
        const float c = r.coverage[i], h = r.hit[i];
        mask[i * 3 + 0] = c;
        mask[i * 3 + 1] = c * h;
        mask[i * 3 + 2] = c * h;
    }
    write_unorm_image((dir / "mask.png").string(), n, n, {"R", "G", "B"}, mask.data(), 8);

    const std::string high_abs = fs::absolute(o->high).lexically_normal().string();
    const std::string low_abs = fs::absolute(o->low).lexically_normal().string();
    nlohmann::json info = {
        {"high", high_abs},
        {"low", low_abs},
        {"size", n},
        {"samples", o->bake.samples},
        {"uv", o->bake.uv_set},
        {"y", o->y},
        {"ray_normals", o->ray_normals},
        {"cage", o->cage.empty() ? "" : fs::absolute(o->cage).lexically_normal().string()},
        {"front", r.front},
        {"back", r.back},
        {"height", {{"scale", scale}, {"midlevel", midlevel}}},
        {"texels_covered", r.texels_covered},
        {"rays", r.rays},
        {"misses", r.misses},
        {"overlap_fraction", r.overlap_fraction},
        {"seconds", r.seconds},
        {"bvh_seconds", r.build_seconds}};
    write_text_atomically((dir / "bake.json").string(), info.dump(2) + "\n");
    // A scene that renders LOW with the maps, HIGH as the reference of `relief compare`.
    const nlohmann::json scene = {
        {"version", 1},
        {"comment", "Written by relief bake: " + low_abs + " with the maps of " + high_abs},
        {"render", {{"width", 640}, {"height", 480}, {"spp", 64}, {"camera", "framing"}}},
        {"lights",
         {{{"type", "sun"}, {"direction", {-0.5, -0.6, -0.6}}, {"irradiance", 3.0}},
          {{"type", "environment"}, {"radiance", 0.3}}}},
        {"materials",
         {{"baked",
           {{"bsdf",
             {{"type", "gltf_pbr"},
              {"base_color", {0.8, 0.8, 0.8}},
              {"metallic", 0.0},
              {"roughness", 0.5}}},
            {"detail",
             {{{"type", "normal_map"},
               {"texture", {{"texture", "normal.png"}, {"uv", o->bake.uv_set}}},
               {"y", o->y}},
              {{"type", "displacement"},
               {"height", {{"texture", "height.exr"}, {"uv", o->bake.uv_set}}},
               {"scale", scale},
               {"midlevel", midlevel}}}}}}}},
        {"objects", {{{"gltf", low_abs}, {"material", "baked"}, {"reference", high_abs}}}}};
    write_text_atomically((dir / "scene.json").string(), scene.dump(2) + "\n");

    if (o->write_gltf) {
        if (o->y == "dx")
            std::fprintf(stderr,
                         "relief bake: warning: --write-gltf with --y dx: glTF's "
                         "normalTexture is +Y up; the copy's normals will look inverted\n");
        GltfWriteMaterial material;
        material.name = "baked";
        material.normal_texture = "normal.png";
        material.normal_tex_coord = o->bake.uv_set;
        write_gltf(low.meshes, (dir / "low_baked.gltf").string(), &material);
    }
    written.commit();
    if (r.overlap_fraction > 0.001)
        std::fprintf(stderr,
                     "relief bake: warning: %.1f%% of the samples fall where LOW's uv "
                     "triangles overlap; the first triangle's bake is kept there\n",
                     100.0 * r.overlap_fraction);
    if (!o->quiet) {
        std::printf(
            "baked %s onto %s: %d x %d, %zu texels covered, %zu rays, %zu misses (%.2f%%), "
            "%.2f s (BVH %.2f s), %.1f Mrays/s\n",
            o->high.c_str(), o->low.c_str(), n, n, r.texels_covered, r.rays, r.misses,
            r.rays ? 100.0 * double(r.misses) / double(r.rays) : 0.0, r.seconds, r.build_seconds,
            r.seconds > 0 ? double(r.rays) / r.seconds / 1e6 : 0.0);
        std::printf("height: scale %.6g, midlevel %.6g (search %.4g out, %.4g in)\n", scale,
                    midlevel, r.front, r.back);
        std::printf(
            "wrote %s/{normal,normal_object,mask,height}.png, height.exr, bake.json, "
            "scene.json\n",
            o->out.c_str());
    }
    return 0;
}

}  // namespace

Runner add_bake_command(CLI::App& app) {
    auto o = std::make_shared<BakeCliOptions>();
    CLI::App* cmd = app.add_subcommand(
        "bake",
        "Bake a high-poly mesh into tangent- and object-space normal, height and coverage maps "
        "on a low-poly mesh's uvs, in the frame Relief renders with");
    add_asset_root_option(cmd);
    cmd->add_option("high", o->high, "High-poly mesh (.gltf/.glb): the detail")->required();
    cmd->add_option("low", o->low, "Low-poly mesh (.gltf/.glb) with uvs: the maps' layout")
        ->required();
    cmd->add_option("-o,--output", o->out, "Output folder (created)")->required();
    cmd->add_option("--size", o->bake.size, "Map width and height in texels")
        ->check(CLI::Range(8, 16384));
    cmd->add_option("--samples", o->bake.samples, "Samples per texel axis (n x n rays a texel)")
        ->check(CLI::Range(1, 4));
    cmd->add_option("--uv", o->bake.uv_set, "LOW's uv set (TEXCOORD_n) the maps follow")
        ->check(CLI::Range(0, kMaxUvSets - 1));
    cmd->add_option("--front", o->bake.front,
                    "Search distance outwards from LOW, world units (default 2% of LOW's "
                    "bounding-box diagonal, or 1.05 x as far as HIGH's bounds reach out of "
                    "LOW's)")
        ->check(CLI::Range(0.0, 1e9));
    cmd->add_option("--back", o->bake.back,
                    "Search distance inwards from LOW, world units (default: --front)")
        ->check(CLI::Range(0.0, 1e9));
    cmd->add_option("--cage", o->cage,
                    "A cage mesh (.gltf/.glb with LOW's topology, enclosing HIGH): rays start "
                    "on it and pass through LOW (--back still reaches beyond)");
    cmd->add_option("--ray-normals", o->ray_normals,
                    "Ray directions: averaged (welded vertex normals: hard edges do not split "
                    "the projection) or smooth (the mesh's own normals)")
        ->check(CLI::IsMember({"averaged", "smooth"}));
    cmd->add_option("--y", o->y, "Tangent-space green: gl (+Y up, glTF) or dx (+Y down)")
        ->check(CLI::IsMember({"gl", "dx"}));
    cmd->add_option("--padding", o->bake.padding, "Dilation across island borders, in texels")
        ->check(CLI::Range(0, 1024));
    cmd->add_option("--bits", o->bits, "Bits per channel of the PNG normal maps: 8 or 16")
        ->check(CLI::IsMember({8, 16}));
    cmd->add_flag("--exr", o->exr,
                  "Also write the normal maps as float EXR (normal.exr, normal_object.exr; RGB = "
                  "0.5 n + 0.5 as in the PNGs)");
    cmd->add_flag("--write-gltf", o->write_gltf,
                  "Also write low_baked.gltf (+ .bin): LOW's meshes with normal.png as their "
                  "normalTexture");
    cmd->add_option("--tile", o->tile,
                    "I/N: bake only band I of N bands of texel rows into DIR/bake-part-I-of-N.exr "
                    "(no maps); --merge-tiles N then finishes the maps from every band");
    cmd->add_option("--merge-tiles", o->merge_tiles,
                    "N: trace nothing; finish the maps from the N bands that --tile I/N wrote "
                    "into DIR (the same command otherwise), exactly as one process bakes them")
        ->check(CLI::Range(1, 16384));
    cmd->add_option("--threads", o->threads, "Worker threads (0 = all cores)")
        ->check(CLI::Range(0, 1024));
    cmd->add_flag("-q,--quiet", o->quiet, "No progress and no summary");
    return [o]() {
        tbb::task_arena arena(resolve_threads(o->threads, o->quiet));
        return arena.execute([&] { return run_bake(o); });
    };
}

}  // namespace relief::tools
