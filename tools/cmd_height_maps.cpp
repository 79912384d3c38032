// tools/cmd_height_maps.cpp: `relief height2normal` and `relief normal2height` - conversion
// between height maps and tangent-space normal maps in stated units (docs/height-maps.md).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "renderer/film/film.h"
#include "renderer/film/height_maps.h"
#include "renderer/film/image_diff.h"
#include "renderer/util/atomic_file.h"
#include "renderer/util/error.h"
#include "renderer/util/progress.h"
#include "tools/commands.h"

namespace relief::tools {

namespace {

/// Largest accepted image: per side, and in texels (the integration holds ~60 bytes a texel).
constexpr int kMaxSide = 32768;
constexpr long long kMaxTexels = 1LL << 26;
/// Images at least this large report progress.
constexpr long long kProgressTexels = 1LL << 22;

/// The options both directions share.
struct UnitOptions {
    std::optional<double> depth, strength;
    std::vector<double> extent;
    std::string wrap = "repeat", y = "gl";
    bool quiet = false;
};

void add_unit_options(CLI::App* cmd, UnitOptions& o, const char* depth_help) {
    CLI::Option* depth = cmd->add_option("--depth", o.depth, depth_help);
    CLI::Option* extent =
        cmd->add_option("--extent", o.extent,
                        "World size Lu,Lv the whole texture spans (default 1,1 with --depth)")
            ->delimiter(',')
            ->expected(2);
    cmd->add_option("--strength", o.strength,
                    "Unitless strength S instead of units: the slope that a height difference "
                    "of 1 between the two neighbours of a texel gives (S = D / (2 pitch))")
        ->excludes(depth)
        ->excludes(extent);
    cmd->add_option("--wrap", o.wrap, "Beyond the border: repeat (tiling) or clamp")
        ->check(CLI::IsMember({"repeat", "clamp"}));
    cmd->add_option("--y", o.y, "Normal map green: gl (+Y up the image, glTF) or dx (down)")
        ->check(CLI::IsMember({"gl", "dx"}));
    cmd->add_flag("-q,--quiet", o.quiet, "No progress and no report");
}

/// Reads IN and checks its size and values.
ImageData read_checked(const std::string& path) {
    ImageData img = read_image(path, kMaxSide, kMaxTexels);  // the size from the header
    const size_t nc = img.channels.size();
    for (size_t t = 0; t < img.pixels.size(); ++t)
        if (!std::isfinite(img.pixels[t]))
            throw InputError(path + ": channel " + img.channels[t % nc] + " at pixel (" +
                             std::to_string((t / nc) % size_t(img.width)) + ", " +
                             std::to_string((t / nc) / size_t(img.width)) +
                             ") is not a finite number (NaN or infinity)");
    return img;
}

/// "png", "exr", ... in lower case.
std::string extension_of(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    if (!ext.empty()) ext.erase(0, 1);
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return ext;
}

/// How an output is written, from its extension: float, or unsigned integers. InputError for
/// formats the tools do not write (checked before any work is done).
enum class OutputKind { Float, Unorm };
OutputKind output_kind(const std::string& path) {
    const std::string ext = extension_of(path);
    if (ext == "exr" || ext == "hdr" || ext == "pfm") return OutputKind::Float;
    if (ext == "png" || ext == "tif" || ext == "tiff") return OutputKind::Unorm;
    if (ext == "jpg" || ext == "jpeg")
        throw InputError(path +
                         ": JPEG is lossy: its 8x8 blocks and halved chroma bend the vectors of a "
                         "normal map and step a height map; write .png or .tif (8 or 16 bit) or "
                         ".exr (float)");
    throw InputError(path + ": unsupported output format \"" + ext +
                     "\"; use .png or .tif (8 or 16 bit) or .exr (float)");
}

/// Writes float pixels: EXR (and HDR formats) as float, PNG/TIFF quantised to `bits`.
void write_output(const std::string& path, int w, int h, const std::vector<std::string>& channels,
                  const std::vector<float>& pixels, int bits) {
    switch (output_kind(path)) {
        case OutputKind::Float:
            write_float_image(path, w, h, channels, pixels.data());
            break;
        case OutputKind::Unorm:
            write_unorm_image(path, w, h, channels, pixels.data(), bits);
            break;
    }
}

/// A progress reporter for large images (nullptr otherwise).
std::unique_ptr<Progress> make_progress(const char* label, const ImageData& img, bool quiet) {
    if (quiet || (long long)img.width * img.height < kProgressTexels) return nullptr;
    return std::make_unique<Progress>(label, false);
}

std::function<void(double)> report_to(Progress* progress) {
    if (!progress) return {};
    return [progress](double f) { progress->update(f); };
}

}  // namespace

Runner add_height2normal_command(CLI::App& app) {
    struct Options : UnitOptions {
        std::string input, output, filter = "central", channel;
        int bits = 8;
    };
    auto o = std::make_shared<Options>();
    CLI::App* cmd = app.add_subcommand(
        "height2normal",
        "Convert a height map (h in [0,1], relief depth D) to a tangent-space normal map");
    cmd->add_option("input", o->input, "Height map (PNG, JPEG, EXR, TIFF, ...)")->required();
    cmd->add_option("-o,--output", o->output, "Normal map: .png, .tif (8/16 bit) or .exr (float)")
        ->required();
    add_unit_options(cmd, *o, "Relief depth D in world units (height 1 stands D above 0)");
    cmd->add_option("--filter", o->filter,
                    "Slope filter, each normalised to slope 1 on a unit ramp: central, sobel, "
                    "scharr")
        ->check(CLI::IsMember({"central", "sobel", "scharr"}));
    cmd->add_option("--channel", o->channel,
                    "Height channel: an index from 0, or luminance (default: luminance for "
                    "RGB, the grey channel otherwise)");
    cmd->add_option("--bits", o->bits, "Bits per channel of PNG/TIFF output")
        ->check(CLI::IsMember({8, 16}));
    return [o]() {
        check_not_input(o->input, o->output);
        check_output_path(o->output);
        output_kind(o->output);
        if (!o->depth && !o->strength)
            throw InputError(
                "height2normal needs the relief's units: --depth D [--extent Lu,Lv] (world "
                "units) or --strength S");
        if (o->depth && !(*o->depth >= 0.0 && std::isfinite(*o->depth)))
            throw InputError("--depth must be a finite number >= 0");
        if (o->strength && !(*o->strength >= 0.0 && std::isfinite(*o->strength)))
            throw InputError("--strength must be a finite number >= 0");
        if (!o->extent.empty() && !(o->extent[0] > 0.0 && o->extent[1] > 0.0 &&
                                    std::isfinite(o->extent[0]) && std::isfinite(o->extent[1])))
            throw InputError("--extent must be two finite numbers > 0");
        const ImageData img = read_checked(o->input);
        const size_t nc = img.channels.size();
        // The height channel, or the Rec.709 luminance of the first three (raw values).
        std::vector<float> heights(size_t(img.width) * img.height);
        std::string source;
        const bool luminance = o->channel == "luminance" || (o->channel.empty() && nc >= 3);
        if (luminance && nc >= 3) {
            source =
                "luminance of " + img.channels[0] + "," + img.channels[1] + "," + img.channels[2];
            for (size_t t = 0; t < heights.size(); ++t) {
                const float* p = &img.pixels[t * nc];
                heights[t] = 0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2];
            }
        } else {
            int index = 0;
            if (!o->channel.empty() && !luminance) {
                size_t used = 0;
                try {
                    index = std::stoi(o->channel, &used);
                } catch (const std::exception&) {
                    used = 0;
                }
                if (used != o->channel.size())
                    throw InputError("--channel \"" + o->channel +
                                     "\": expected a channel index or luminance");
            }
            if (index < 0 || size_t(index) >= nc)
                throw InputError(o->input + ": has " + std::to_string(nc) + " channel" +
                                 (nc == 1 ? "" : "s") + " (" + join_names(img.channels) +
                                 "); --channel " + o->channel + " is not one of 0.." +
                                 std::to_string(nc - 1));
            source = "channel " + std::to_string(index) + " (" + img.channels[index] + ")";
            for (size_t t = 0; t < heights.size(); ++t) heights[t] = img.pixels[t * nc + index];
        }

        HeightToNormalParams p;
        p.filter = parse_slope_filter(o->filter);
        p.wrap = parse_height_wrap(o->wrap);
        p.y = parse_normal_y(o->y);
        char units[512];
        if (o->strength) {
            p.scale = HeightScale::from_strength(*o->strength);
            std::snprintf(units, sizeof units,
                          "strength %g (unitless: slope per unit height difference across two "
                          "texels; equals D / (2 pitch))",
                          *o->strength);
        } else {
            const double lu = o->extent.empty() ? 1.0 : o->extent[0];
            const double lv = o->extent.empty() ? 1.0 : o->extent[1];
            p.scale = HeightScale::from_units(*o->depth, lu, lv, img.width, img.height);
            std::snprintf(units, sizeof units,
                          "depth D %g over extent %g x %g%s world units; pitch %g x %g; "
                          "D/pitch %g x %g (strength %g x %g)",
                          *o->depth, lu, lv, o->extent.empty() ? " (default)" : "", lu / img.width,
                          lv / img.height, p.scale.per_texel_u, p.scale.per_texel_v,
                          0.5 * p.scale.per_texel_u, 0.5 * p.scale.per_texel_v);
        }
        // Beyond this the normals' arithmetic overflows into NaN (every normal is horizontal
        // long before: a slope of 1e15 is 1e-15 radians from it).
        if (!(p.scale.per_texel_u <= 1e15 && p.scale.per_texel_v <= 1e15))
            throw InputError(o->input + ": " + units +
                             ": the height difference per texel is beyond 1e15 (every normal "
                             "would be horizontal, and the arithmetic overflows)");
        if (!o->quiet)
            std::printf(
                "height2normal: %s, %d x %d, height from %s\n  %s\n  filter %s, wrap %s, "
                "y %s\n",
                o->input.c_str(), img.width, img.height, source.c_str(), units, o->filter.c_str(),
                o->wrap.c_str(), o->y.c_str());
        std::fflush(stdout);  // the report before the progress lines on stderr
        auto progress = make_progress("height2normal", img, o->quiet);
        p.progress = report_to(progress.get());
        std::vector<float> rgb = height_to_normal(heights.data(), img.width, img.height, p);
        if (progress) progress->finish();
        for (float& c : rgb) c = 0.5f * c + 0.5f;  // rgb = 0.5 n + 0.5 in every format
        write_output(o->output, img.width, img.height, {"R", "G", "B"}, rgb, o->bits);
        if (!o->quiet) std::printf("wrote %s\n", o->output.c_str());
        return 0;
    };
}

Runner add_normal2height_command(CLI::App& app) {
    struct Options : UnitOptions {
        std::string input, output;
    };
    auto o = std::make_shared<Options>();
    CLI::App* cmd = app.add_subcommand(
        "normal2height",
        "Integrate a tangent-space normal map into a height map (least-squares Poisson solve)");
    cmd->add_option("input", o->input,
                    "Normal map, rgb = 0.5 n + 0.5 (RGB, or RG with z "
                    "reconstructed)")
        ->required();
    cmd->add_option("-o,--output", o->output, "Height map: .exr (float) or .png (16 bit)")
        ->required();
    add_unit_options(cmd, *o,
                     "Relief depth D in world units: the output is in units of D (else it is "
                     "normalised to [0,1] and the matching depth is reported)");
    return [o]() {
        check_not_input(o->input, o->output);
        check_output_path(o->output);
        if (o->depth && !(*o->depth > 0.0 && std::isfinite(*o->depth)))
            throw InputError("--depth must be a finite number > 0");
        if (o->strength && !(*o->strength > 0.0 && std::isfinite(*o->strength)))
            throw InputError("--strength must be a finite number > 0");
        if (!o->extent.empty() && !(o->extent[0] > 0.0 && o->extent[1] > 0.0 &&
                                    std::isfinite(o->extent[0]) && std::isfinite(o->extent[1])))
            throw InputError("--extent must be two finite numbers > 0");
        const std::string ext = extension_of(o->output);
        if (ext != "exr" && ext != "png")
            throw InputError(o->output + ": normal2height writes .exr (float) or .png (16 bit)");
        const ImageData img = read_checked(o->input);
        const size_t nc = img.channels.size();
        if (nc < 2)
            throw InputError(o->input + ": has " + std::to_string(nc) + " channel (" +
                             join_names(img.channels) +
                             "); a normal map needs RGB (or RG with z reconstructed)");
        std::vector<float> normals(size_t(img.width) * img.height * 3);
        for (size_t t = 0; t < normals.size() / 3; ++t) {
            const float* c = &img.pixels[t * nc];
            // rgb = 0.5 n + 0.5 lies in [0, 1]; far outside it (a float map's 3e38) the solve
            // overflowed into NaN. A little slack for a float map's rounding.
            for (size_t k = 0; k < std::min<size_t>(nc, 3); ++k)
                if (!(c[k] >= -0.01f && c[k] <= 1.01f))
                    throw InputError(o->input + ": channel " + img.channels[k] + " at pixel (" +
                                     std::to_string(t % size_t(img.width)) + ", " +
                                     std::to_string(t / size_t(img.width)) + ") is " +
                                     std::to_string(c[k]) +
                                     ", outside [0, 1]: a normal map stores 0.5 n + 0.5");
            const float x = 2.0f * c[0] - 1.0f, y = 2.0f * c[1] - 1.0f;
            normals[t * 3 + 0] = x;
            normals[t * 3 + 1] = y;
            normals[t * 3 + 2] =
                nc >= 3 ? 2.0f * c[2] - 1.0f : std::sqrt(std::max(0.0f, 1.0f - x * x - y * y));
        }

        NormalToHeightParams p;
        p.wrap = parse_height_wrap(o->wrap);
        p.y = parse_normal_y(o->y);
        // Units of the integrated height: D when the depth is known; with only an extent,
        // world units (D = 1); with a strength, the height map's own units; with nothing, texel
        // pitches (extent W x H). Without a depth the result is normalised to [0, 1].
        const double lu = o->extent.empty() ? (o->depth ? 1.0 : double(img.width)) : o->extent[0];
        const double lv = o->extent.empty() ? (o->depth ? 1.0 : double(img.height)) : o->extent[1];
        const bool normalise = !o->depth && !o->strength;
        p.scale = o->strength ? HeightScale::from_strength(*o->strength)
                              : HeightScale::from_units(o->depth.value_or(1.0), lu, lv, img.width,
                                                        img.height);
        auto progress = make_progress("normal2height", img, o->quiet);
        p.progress = report_to(progress.get());
        HeightField field = normal_to_height(normals.data(), img.width, img.height, p);
        if (progress) progress->finish();
        const std::string unit_name = o->extent.empty() ? "texel pitches" : "world units";
        if (normalise && field.range > 0.0)
            for (float& h : field.heights) h = float(h / field.range);
        if (!o->quiet) {
            std::printf(
                "normal2height: %s, %d x %d, wrap %s (%s), y %s\n", o->input.c_str(), img.width,
                img.height, o->wrap.c_str(),
                o->wrap == "repeat" ? "periodic FFT Poisson solve" : "Neumann DCT Poisson solve",
                o->y.c_str());
            if (o->depth)
                std::printf(
                    "  depth D %g over extent %g x %g%s world units: heights in units "
                    "of D, 0 .. %.6g (world 0 .. %.6g above the lowest texel)\n",
                    *o->depth, lu, lv, o->extent.empty() ? " (default)" : "", field.range,
                    field.range * *o->depth);
            else if (o->strength)
                std::printf("  strength %g: heights in the map's units, 0 .. %.6g\n", *o->strength,
                            field.range);
            else
                std::printf(
                    "  no depth given: normalised to [0,1]; this corresponds to depth "
                    "D = %.6g %s (extent %g x %g)\n",
                    field.range, unit_name.c_str(), lu, lv);
            std::printf("  integrability residual (RMS per texel edge, height units): %.3g\n",
                        normalise && field.range > 0.0 ? field.residual_rms / field.range
                                                       : field.residual_rms);
            if (ext == "png" && !normalise && field.range > 1.0)
                std::printf("  warning: heights above 1 are clamped in PNG; use .exr\n");
        }
        write_output(o->output, img.width, img.height, {"Y"}, field.heights, 16);
        if (!o->quiet) std::printf("wrote %s\n", o->output.c_str());
        return 0;
    };
}

}  // namespace relief::tools
