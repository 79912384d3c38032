// tools/cmd_merge.cpp: `relief merge -o OUT.exr BAND.exr...` - joins the bands that
// `relief render --tile I/N` wrote into the whole image, pixel for pixel what one process
// renders (every pixel is computed from the seed and the pixel alone).
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>

#include "renderer/film/film.h"
#include "renderer/util/atomic_file.h"
#include "renderer/util/error.h"
#include "tools/commands.h"

namespace relief::tools {

namespace {

/// One band as read: its header, its rows and their pixels in the file's own per-channel
/// formats (half and float bytes, copied as they are: no conversion can change a value).
struct Band {
    std::string file;
    OIIO::ImageSpec spec;
    std::vector<unsigned char> pixels;
};

Band read_band(const std::string& file) {
    auto in = OIIO::ImageInput::open(file);
    if (!in) {
        const std::string why = OIIO::geterror();
        throw InputError(file + ": cannot read it as an EXR (" + why + ")");
    }
    Band b;
    b.file = file;
    b.spec = in->spec();
    if (b.spec.get_string_attribute("relief:tile").empty())
        throw InputError(file + ": not a band of relief render --tile (no relief:tile)");
    b.pixels.resize(b.spec.image_bytes(/*native=*/true));
    if (!in->read_image(0, 0, 0, b.spec.nchannels, OIIO::TypeDesc::UNKNOWN, b.pixels.data()))
        throw InputError(file + ": cannot read its pixels (" + in->geterror() + ")");
    return b;
}

/// The header attributes every band of one render shares (all relief:* but the tile's own
/// time and number).
std::map<std::string, std::string> shared_attributes(const OIIO::ImageSpec& spec) {
    std::map<std::string, std::string> out;
    for (const OIIO::ParamValue& p : spec.extra_attribs) {
        const std::string name = p.name().string();
        if (name.rfind("relief:", 0) != 0 || name == "relief:tile" ||
            name == "relief:render_seconds" || name == "relief:bvh_bytes")
            continue;
        out[name] = spec.get_string_attribute(name);
    }
    return out;
}

}  // namespace

Runner add_merge_command(CLI::App& app) {
    struct Options {
        std::vector<std::string> bands;
        std::string out;
    };
    auto o = std::make_shared<Options>();
    CLI::App* cmd = app.add_subcommand(
        "merge",
        "Join the bands of relief render --tile I/N into the whole image (an EXR with "
        "the same pixels, layers and header as one render)");
    cmd->add_option("bands", o->bands, "The bands' EXRs (any order)")->required();
    cmd->add_option("-o,--output", o->out, "The whole image (.exr)")->required();
    return [o]() {
        if (std::filesystem::path(o->out).extension() != ".exr")
            throw InputError(o->out + ": the output must be an .exr file");
        check_output_path(o->out);
        std::vector<Band> bands;
        for (const std::string& f : o->bands) bands.push_back(read_band(f));
        const Band& first = bands.front();
        const int width = first.spec.full_width, height = first.spec.full_height;
        const auto attributes = shared_attributes(first.spec);
        const int count = std::atoi(first.spec.get_string_attribute("relief:tile").c_str() +
                                    first.spec.get_string_attribute("relief:tile").find('/') + 1);
        std::vector<int> covered(size_t(height), -1);
        double seconds = 0.0;
        std::set<std::string> tiles;
        for (size_t k = 0; k < bands.size(); ++k) {
            const Band& b = bands[k];
            const std::string tile = b.spec.get_string_attribute("relief:tile");
            if (b.spec.full_width != width || b.spec.full_height != height ||
                b.spec.channelnames != first.spec.channelnames ||
                b.spec.channelformats != first.spec.channelformats ||
                b.spec.format != first.spec.format)
                throw InputError(b.file + ": its image (" + std::to_string(b.spec.full_width) +
                                 "x" + std::to_string(b.spec.full_height) +
                                 ", its layers) differs from " + first.file + "'s");
            for (const auto& [name, value] : shared_attributes(b.spec))
                if (attributes.count(name) == 0 || attributes.at(name) != value)
                    throw InputError(b.file + ": " + name + " is \"" + value + "\" but " +
                                     first.file + " says \"" +
                                     (attributes.count(name) ? attributes.at(name) : "") +
                                     "\": the bands come from different renders");
            if (!tiles.insert(tile).second)
                throw InputError(b.file + ": band " + tile + " is given twice");
            for (int y = b.spec.y; y < b.spec.y + b.spec.height; ++y) {
                if (y < 0 || y >= height || covered[size_t(y)] >= 0)
                    throw InputError(
                        b.file + ": row " + std::to_string(y) +
                        (y < 0 || y >= height
                             ? " lies outside the image"
                             : " is in " + bands[size_t(covered[size_t(y)])].file + " too"));
                covered[size_t(y)] = int(k);
            }
            seconds += std::atof(b.spec.get_string_attribute("relief:render_seconds", "0").c_str());
        }
        std::vector<std::string> missing;
        for (int i = 0; i < count; ++i)
            if (!tiles.count(std::to_string(i) + "/" + std::to_string(count)))
                missing.push_back(std::to_string(i) + "/" + std::to_string(count));
        if (!missing.empty() || std::count(covered.begin(), covered.end(), -1) > 0)
            throw InputError(o->out + ": bands missing: " + join_names(missing) +
                             " (render them with relief render --tile)");

        OIIO::ImageSpec spec = first.spec;
        spec.y = 0;
        spec.height = height;
        spec.erase_attribute("relief:tile");
        char text[32];
        std::snprintf(text, sizeof text, "%.3f", seconds);
        spec.attribute("relief:render_seconds", text);
        const size_t row = size_t(width) * spec.pixel_bytes(/*native=*/true);
        std::vector<unsigned char> pixels(size_t(height) * row);
        for (const Band& b : bands)
            std::copy(b.pixels.begin(), b.pixels.end(), pixels.begin() + size_t(b.spec.y) * row);
        write_atomically(o->out, [&](const std::string& tmp) {
            auto out = OIIO::ImageOutput::create(o->out);
            if (!out || !out->open(tmp, spec) ||
                !out->write_image(OIIO::TypeDesc::UNKNOWN, pixels.data()) || !out->close())
                throw std::runtime_error("cannot write " + o->out + ": " +
                                         (out ? out->geterror() : OIIO::geterror()));
        });
        std::printf("relief merge: %zu bands -> %s (%dx%d, %.3f s of rendering)\n", bands.size(),
                    o->out.c_str(), width, height, seconds);
        return 0;
    };
}

}  // namespace relief::tools
