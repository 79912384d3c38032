// renderer/film/film_parts.cpp
#include "renderer/film/film_parts.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <memory>
#include <set>

#include "renderer/util/atomic_file.h"
#include "renderer/util/error.h"

namespace relief {

namespace {

constexpr int kWords = 4;  ///< 32-bit words of a 128-bit sum
constexpr double kChunkBytes = 256e6;

/// The channel names of a sample part, in its file's order.
std::vector<std::string> sum_channel_names() {
    std::vector<std::string> names = {"samples", "hits"};
    for (const std::string& c : Film::channel_names())
        for (int w = 0; w < kWords; ++w) names.push_back("sums." + c + "." + std::to_string(w));
    return names;
}

void put_sums(const PixelSums& s, uint32_t* out) {
    out[0] = s.samples;
    out[1] = s.hits;
    for (int c = 0; c < PixelSums::kChannels; ++c) {
        const uint128 u = static_cast<uint128>(s.sum[c]);
        for (int w = 0; w < kWords; ++w) out[2 + c * kWords + w] = uint32_t(u >> (32 * w));
    }
}

void add_sums(const uint32_t* in, PixelSums& s) {
    PixelSums part;
    part.samples = in[0];
    part.hits = in[1];
    for (int c = 0; c < PixelSums::kChannels; ++c) {
        uint128 u = 0;
        for (int w = 0; w < kWords; ++w)
            u |= static_cast<uint128>(in[2 + c * kWords + w]) << (32 * w);
        part.sum[c] = static_cast<int128>(u);
    }
    s.add(part);
}

/// One part as its header describes it.
struct Part {
    std::string file;
    OIIO::ImageSpec spec;
    std::string tile;                      ///< relief:tile, "" when the part has every row
    int sample_begin = 0, sample_end = 0;  ///< relief:samples; 0, 0 for a band of all samples
    /// For each of the file's channels, its place in the film's order (or sum_channel_names'):
    /// OpenEXR keeps channels sorted by name, not in the order they were written.
    std::vector<int> place;
    bool is_samples() const { return sample_end > 0; }
    int row_begin() const { return spec.y; }
    int row_end() const { return spec.y + spec.height; }
};

Part read_header(const std::string& file) {
    auto in = OIIO::ImageInput::open(file);
    if (!in) {
        const std::string why = OIIO::geterror();
        throw InputError(file + ": cannot read it as an EXR (" + why + ")");
    }
    Part p;
    p.file = file;
    p.spec = in->spec();
    p.tile = p.spec.get_string_attribute("relief:tile");
    const std::string samples = p.spec.get_string_attribute("relief:samples");
    if (p.tile.empty() && samples.empty())
        throw InputError(file +
                         ": not a part of relief render --tile or --spp-range (no relief:tile "
                         "or relief:samples in its header)");
    if (!samples.empty()) {
        char colon = 0, rest = 0;
        if (std::sscanf(samples.c_str(), "%d%c%d%c", &p.sample_begin, &colon, &p.sample_end,
                        &rest) != 3 ||
            colon != ':' || p.sample_begin < 0 || p.sample_end <= p.sample_begin)
            throw InputError(file + ": relief:samples \"" + samples + "\" is not A:B");
    }
    const std::vector<std::string> names =
        p.is_samples() ? sum_channel_names() : Film::channel_names();
    std::vector<bool> found(names.size(), false);
    for (const std::string& c : p.spec.channelnames) {
        const auto at = std::find(names.begin(), names.end(), c);
        if (at == names.end() || found[size_t(at - names.begin())])
            throw InputError(file + ": channel \"" + c + "\" is not one of " +
                             (p.is_samples() ? "a part of samples" : "relief render's image"));
        found[size_t(at - names.begin())] = true;
        p.place.push_back(int(at - names.begin()));
    }
    if (p.place.size() != names.size())
        throw InputError(file + ": it lacks channels of " +
                         (p.is_samples() ? std::string("a part of samples")
                                         : std::string("relief render's image")));
    return p;
}

/// The header attributes every part of one render shares (relief:* but what is the part's
/// own: its band, its samples, its time and its BVH's size).
std::map<std::string, std::string> shared_attributes(const OIIO::ImageSpec& spec) {
    std::map<std::string, std::string> out;
    for (const OIIO::ParamValue& p : spec.extra_attribs) {
        const std::string name = p.name().string();
        if (name.rfind("relief:", 0) != 0 || name == "relief:tile" || name == "relief:samples" ||
            name == "relief:render_seconds" || name == "relief:bvh_bytes")
            continue;
        out[name] = spec.get_string_attribute(name);
    }
    return out;
}

std::string rows_text(int begin, int end) {
    return "rows " + std::to_string(begin) + "-" + std::to_string(end - 1);
}

/// The parts that cover one band of rows: one band of every sample, or the sample parts.
struct Group {
    int row_begin = 0, row_end = 0;
    std::vector<const Part*> parts;  ///< sample parts sorted by their first sample
};

/// Reads rows [y0, y1) of every part of `g` and gives their resolved film (summed for sample
/// parts; the band's own values otherwise).
Film read_rows(const Group& g, int width, int height, int y0, int y1, bool opaque) {
    Film film(width, height, RowRange{y0, y1});
    const size_t pixels = size_t(width) * size_t(y1 - y0);
    const Part& first = *g.parts.front();
    if (!first.is_samples()) {
        const int nc = film.channel_count();
        std::vector<float> values(pixels * size_t(nc));
        auto in = OIIO::ImageInput::open(first.file);
        if (!in ||
            !in->read_scanlines(0, 0, y0, y1, 0, 0, nc, OIIO::TypeDesc::FLOAT, values.data()))
            throw InputError(first.file + ": cannot read " + rows_text(y0, y1) + " (" +
                             (in ? in->geterror() : OIIO::geterror()) + ")");
        float* px = film.pixels().data();
        for (size_t i = 0; i < pixels; ++i)
            for (int c = 0; c < nc; ++c)
                px[i * size_t(nc) + size_t(first.place[size_t(c)])] = values[i * size_t(nc) + c];
        return film;
    }
    std::vector<PixelSums> sums(pixels);
    const int nc = 2 + PixelSums::kChannels * kWords;
    std::vector<uint32_t> words(pixels * size_t(nc));
    std::vector<uint32_t> ordered(static_cast<size_t>(nc));
    for (const Part* p : g.parts) {
        auto in = OIIO::ImageInput::open(p->file);
        if (!in ||
            !in->read_scanlines(0, 0, y0, y1, 0, 0, nc, OIIO::TypeDesc::UINT32, words.data()))
            throw InputError(p->file + ": cannot read " + rows_text(y0, y1) + " (" +
                             (in ? in->geterror() : OIIO::geterror()) + ")");
        for (size_t i = 0; i < pixels; ++i) {
            for (int c = 0; c < nc; ++c)
                ordered[size_t(p->place[size_t(c)])] = words[i * size_t(nc) + c];
            add_sums(ordered.data(), sums[i]);
        }
    }
    for (int y = y0; y < y1; ++y)
        for (int x = 0; x < width; ++x) film.set(x, y, sums[size_t(y - y0) * width + x]);
    if (opaque) film.make_opaque();
    return film;
}

}  // namespace

void write_sample_part(const Film& film, const std::string& path,
                       const std::map<std::string, std::string>& metadata,
                       const ExrCameraMatrices* camera) {
    if (!film.keeps_sums()) throw std::logic_error("write_sample_part: the film keeps no sums");
    const std::vector<std::string> names = sum_channel_names();
    const int nc = int(names.size());
    OIIO::ImageSpec spec(film.width(), film.rows(), nc, OIIO::TypeDesc::UINT32);
    spec.channelnames = names;
    spec.alpha_channel = -1;
    spec.z_channel = -1;
    spec.full_width = film.width();
    spec.full_height = film.height();
    spec.y = film.row_begin();
    spec.attribute("compression", "zip");
    for (const auto& [key, value] : metadata) spec.attribute(key, value);
    if (camera) {
        spec.attribute("worldToCamera", OIIO::TypeMatrix44, &camera->world_to_camera[0][0]);
        spec.attribute("worldToNDC", OIIO::TypeMatrix44, &camera->world_to_ndc[0][0]);
    }
    std::vector<uint32_t> words(size_t(film.width()) * size_t(film.rows()) * size_t(nc));
    for (int y = film.row_begin(); y < film.row_end(); ++y)
        for (int x = 0; x < film.width(); ++x)
            put_sums(film.sums(x, y),
                     &words[(size_t(y - film.row_begin()) * film.width() + x) * size_t(nc)]);
    write_atomically(path, [&](const std::string& tmp) {
        auto out = OIIO::ImageOutput::create(path);
        if (!out || !out->open(tmp, spec) ||
            !out->write_image(OIIO::TypeDesc::UINT32, words.data()) || !out->close())
            throw std::runtime_error("cannot write " + path + ": " +
                                     (out ? out->geterror() : OIIO::geterror()) +
                                     " (is the disk full, or a file size limit reached?)");
    });
}

MergeSummary merge_parts(const std::vector<std::string>& files, const std::string& out) {
    if (files.empty()) throw InputError(out + ": no parts to merge");
    std::vector<Part> parts;
    for (const std::string& f : files) parts.push_back(read_header(f));
    const Part& first = parts.front();
    const int width = first.spec.full_width, height = first.spec.full_height;
    const auto attributes = shared_attributes(first.spec);
    const int spp = std::atoi(first.spec.get_string_attribute("relief:spp", "0").c_str());
    MergeSummary summary;
    summary.parts = parts.size();
    summary.width = width;
    summary.height = height;

    // Every part belongs to the same render, and is given once.
    std::set<std::pair<std::string, std::string>> seen;
    for (const Part& p : parts) {
        if (p.spec.full_width != width || p.spec.full_height != height)
            throw InputError(p.file + ": its image is " + std::to_string(p.spec.full_width) + "x" +
                             std::to_string(p.spec.full_height) + " but " + first.file + "'s is " +
                             std::to_string(width) + "x" + std::to_string(height));
        for (const auto& [name, value] : shared_attributes(p.spec))
            if (attributes.count(name) == 0 || attributes.at(name) != value)
                throw InputError(p.file + ": " + name + " is \"" + value + "\" but " + first.file +
                                 " says \"" + (attributes.count(name) ? attributes.at(name) : "") +
                                 "\": the parts come from different renders");
        if (attributes.size() != shared_attributes(p.spec).size())
            throw InputError(p.file + ": its header lacks attributes " + first.file +
                             " has: the parts come from different renders");
        if (p.row_begin() < 0 || p.row_end() > height || p.spec.height < 1)
            throw InputError(p.file + ": its " + rows_text(p.row_begin(), p.row_end()) +
                             " lie outside the image");
        const std::string what =
            p.is_samples() ? std::to_string(p.sample_begin) + ":" + std::to_string(p.sample_end)
                           : "";
        if (p.is_samples() && p.sample_end > spp)
            throw InputError(p.file + ": samples " + what + " lie beyond relief:spp " +
                             std::to_string(spp));
        if (!seen.insert({rows_text(p.row_begin(), p.row_end()), what}).second)
            throw InputError(p.file + ": " +
                             (p.tile.empty()
                                  ? std::string("samples ") + what
                                  : "band " + p.tile + (what.empty() ? "" : ", samples " + what)) +
                             " is given twice");
        summary.render_seconds +=
            std::atof(p.spec.get_string_attribute("relief:render_seconds", "0").c_str());
    }

    // Group the parts by their rows; the groups must cover every row once, and a group's
    // sample parts every sample once.
    std::map<std::pair<int, int>, Group> groups;
    for (const Part& p : parts) {
        Group& g = groups[{p.row_begin(), p.row_end()}];
        g.row_begin = p.row_begin();
        g.row_end = p.row_end();
        g.parts.push_back(&p);
    }
    std::vector<int> covered(size_t(height), -1);
    for (auto& [rows, g] : groups) {
        std::sort(g.parts.begin(), g.parts.end(),
                  [](const Part* a, const Part* b) { return a->sample_begin < b->sample_begin; });
        for (int y = g.row_begin; y < g.row_end; ++y) {
            if (covered[size_t(y)] >= 0)
                throw InputError(g.parts.front()->file + ": row " + std::to_string(y) + " is in " +
                                 parts[size_t(covered[size_t(y)])].file + " too");
            covered[size_t(y)] = int(g.parts.front() - parts.data());
        }
        const bool samples = g.parts.front()->is_samples();
        int next = 0;
        for (const Part* p : g.parts) {
            if (p->is_samples() != samples)
                throw InputError(p->file + ": its " + rows_text(g.row_begin, g.row_end) +
                                 " are in " + g.parts.front()->file + " too");
            if (!samples) continue;
            if (p->sample_begin < next)
                throw InputError(p->file + ": samples " + std::to_string(p->sample_begin) + ":" +
                                 std::to_string(p->sample_end) + " overlap another part's");
            if (p->sample_begin > next)
                throw InputError(out + ": samples " + std::to_string(next) + ":" +
                                 std::to_string(p->sample_begin) + " of " +
                                 rows_text(g.row_begin, g.row_end) +
                                 " are missing (render them with relief render --spp-range)");
            next = p->sample_end;
        }
        if (samples && next < spp)
            throw InputError(out + ": samples " + std::to_string(next) + ":" + std::to_string(spp) +
                             " of " + rows_text(g.row_begin, g.row_end) +
                             " are missing (render them with relief render --spp-range)");
    }
    if (std::count(covered.begin(), covered.end(), -1) > 0) {
        // Name the missing bands when the parts are bands of one split.
        std::vector<std::string> missing;
        const size_t slash = first.tile.find('/');
        if (slash != std::string::npos) {
            const std::string count = first.tile.substr(slash + 1);
            std::set<std::string> tiles;
            for (const Part& p : parts) tiles.insert(p.tile);
            for (int i = 0; i < std::atoi(count.c_str()); ++i)
                if (!tiles.count(std::to_string(i) + "/" + count))
                    missing.push_back(std::to_string(i) + "/" + count);
        }
        const int y = int(std::find(covered.begin(), covered.end(), -1) - covered.begin());
        throw InputError(out +
                         (missing.empty() ? ": row " + std::to_string(y) + " is in no part"
                                          : ": bands missing: " + join_names(missing)) +
                         " (render them with relief render --tile)");
    }

    // The pixel types: one render decides them from the whole image's values (and its bands
    // are written in float, so that no value is lost before that), here each chunk of rows
    // decides for itself and a channel is float when any chunk has it float.
    const bool half = first.spec.get_string_attribute("relief:half", "1") != "0";
    const bool opaque = first.spec.get_string_attribute("relief:background") == "black";
    constexpr int nc = PixelSums::kChannels;
    std::vector<bool> full(size_t(nc), false);
    const auto chunk_rows = [&](const Group& g) {
        const double per_row =
            double(width) * (g.parts.front()->is_samples()
                                 ? sizeof(PixelSums) + (2 + nc * kWords) * 4.0 + nc * 4.0
                                 : nc * 4.0);
        return std::max(1, int(kChunkBytes / per_row));
    };
    for (const auto& [rows, g] : groups)
        for (int y = g.row_begin; y < g.row_end; y += chunk_rows(g)) {
            const Film f =
                read_rows(g, width, height, y, std::min(y + chunk_rows(g), g.row_end), opaque);
            const std::vector<bool> f_full = exr_float_channels(f, half);
            for (int c = 0; c < nc; ++c) full[size_t(c)] = full[size_t(c)] || f_full[size_t(c)];
        }

    std::map<std::string, std::string> metadata = attributes;
    char seconds[32];
    std::snprintf(seconds, sizeof seconds, "%.3f", summary.render_seconds);
    metadata["relief:render_seconds"] = seconds;
    const std::string software = first.spec.get_string_attribute("Software");
    if (!software.empty()) metadata["Software"] = software;
    ExrCameraMatrices matrices;
    const OIIO::ParamValue* to_camera =
        first.spec.find_attribute("worldToCamera", OIIO::TypeMatrix44);
    const OIIO::ParamValue* to_ndc = first.spec.find_attribute("worldToNDC", OIIO::TypeMatrix44);
    if (to_camera && to_ndc) {
        std::memcpy(&matrices.world_to_camera[0][0], to_camera->data(), sizeof(mat4));
        std::memcpy(&matrices.world_to_ndc[0][0], to_ndc->data(), sizeof(mat4));
    }
    write_atomically(out, [&](const std::string& tmp) {
        ExrWriter writer(tmp, out, width, height, full, metadata,
                         to_camera && to_ndc ? &matrices : nullptr);
        for (const auto& [rows, g] : groups)
            for (int y = g.row_begin; y < g.row_end; y += chunk_rows(g))
                writer.write(
                    read_rows(g, width, height, y, std::min(y + chunk_rows(g), g.row_end), opaque));
        writer.close();
    });
    return summary;
}

}  // namespace relief
