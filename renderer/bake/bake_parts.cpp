// renderer/bake/bake_parts.cpp
#include "renderer/bake/bake_parts.h"

#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "renderer/integrators/render.h"
#include "renderer/util/atomic_file.h"
#include "renderer/util/error.h"

namespace relief {

namespace {

const std::vector<std::string>& part_channels() {
    static const std::vector<std::string> kChannels = {"normal.X", "normal.Y", "normal.Z",
                                                       "object.X", "object.Y", "object.Z",
                                                       "distance", "coverage", "hit"};
    return kChannels;
}

std::string number(double v) {
    char text[40];
    std::snprintf(text, sizeof text, "%.17g", v);
    return text;
}

}  // namespace

std::string bake_part_path(const std::string& dir, int index, int count) {
    return (std::filesystem::path(dir) /
            ("bake-part-" + std::to_string(index) + "-of-" + std::to_string(count) + ".exr"))
        .string();
}

void write_bake_part(const BakeResult& band, int index, int count, const std::string& key,
                     const std::string& path) {
    const auto [y0, y1] = tile_rows(index, count, band.size);
    const int n = band.size, nc = int(part_channels().size());
    OIIO::ImageSpec spec(n, y1 - y0, nc, OIIO::TypeDesc::FLOAT);
    spec.channelnames = part_channels();
    spec.alpha_channel = -1;
    spec.full_width = n;
    spec.full_height = n;
    spec.y = y0;
    spec.attribute("compression", "zip");
    spec.attribute("relief:bake_tile", std::to_string(index) + "/" + std::to_string(count));
    spec.attribute("relief:bake_key", key);
    spec.attribute("relief:bake_rays", number(double(band.rays)));
    spec.attribute("relief:bake_misses", number(double(band.misses)));
    spec.attribute("relief:bake_samples_on_low", number(double(band.samples_on_low)));
    spec.attribute("relief:bake_overlaps", number(double(band.overlaps)));
    spec.attribute("relief:bake_distance_min", number(band.distance_min));
    spec.attribute("relief:bake_distance_max", number(band.distance_max));
    spec.attribute("relief:bake_front", number(band.front));
    spec.attribute("relief:bake_back", number(band.back));
    spec.attribute("relief:bake_seconds", number(band.seconds));
    spec.attribute("relief:bake_bvh_seconds", number(band.build_seconds));
    std::vector<float> px(size_t(n) * size_t(y1 - y0) * size_t(nc));
    for (int y = y0; y < y1; ++y)
        for (int x = 0; x < n; ++x) {
            const size_t t = size_t(y) * size_t(n) + size_t(x);
            float* p = &px[(size_t(y - y0) * size_t(n) + size_t(x)) * size_t(nc)];
            for (int c = 0; c < 3; ++c) p[c] = band.normal_tangent[t * 3 + size_t(c)];
            for (int c = 0; c < 3; ++c) p[3 + c] = band.normal_object[t * 3 + size_t(c)];
            p[6] = band.distance[t];
            p[7] = band.coverage[t];
            p[8] = band.hit[t];
        }
    write_atomically(path, [&](const std::string& tmp) {
        auto out = OIIO::ImageOutput::create(path);
        if (!out || !out->open(tmp, spec) || !out->write_image(OIIO::TypeDesc::FLOAT, px.data()) ||
            !out->close())
            throw std::runtime_error("cannot write " + path + ": " +
                                     (out ? out->geterror() : OIIO::geterror()));
    });
}

BakeResult read_bake_parts(const std::string& dir, int count, int size, const std::string& key) {
    std::vector<std::string> missing;
    for (int i = 0; i < count; ++i)
        if (!std::filesystem::exists(bake_part_path(dir, i, count)))
            missing.push_back(std::to_string(i) + "/" + std::to_string(count));
    if (!missing.empty())
        throw InputError(dir + ": bake bands missing: " + join_names(missing) +
                         " (bake them with relief bake --tile I/" + std::to_string(count) + ")");
    BakeResult r;
    allocate_maps(r, size);
    float d_min = INFINITY, d_max = -INFINITY;
    for (int i = 0; i < count; ++i) {
        const std::string file = bake_part_path(dir, i, count);
        auto in = OIIO::ImageInput::open(file);
        if (!in) throw InputError(file + ": cannot read it as an EXR (" + OIIO::geterror() + ")");
        const OIIO::ImageSpec& spec = in->spec();
        const auto [y0, y1] = tile_rows(i, count, size);
        if (spec.get_string_attribute("relief:bake_key") != key)
            throw InputError(file +
                             ": a band of another bake (other inputs or options than "
                             "this command's); bake it again with --tile " +
                             std::to_string(i) + "/" + std::to_string(count));
        if (spec.full_width != size || spec.full_height != size || spec.width != size ||
            spec.y != y0 || spec.height != y1 - y0 ||
            spec.get_string_attribute("relief:bake_tile") !=
                std::to_string(i) + "/" + std::to_string(count))
            throw InputError(file + ": not band " + std::to_string(i) + "/" +
                             std::to_string(count) + " of a " + std::to_string(size) + " x " +
                             std::to_string(size) + " bake");
        std::vector<int> place;
        for (const std::string& c : part_channels()) {
            const int at = spec.channelindex(c);
            if (at < 0) throw InputError(file + ": it has no channel " + c);
            place.push_back(at);
        }
        std::vector<float> px(size_t(spec.width) * size_t(spec.height) * size_t(spec.nchannels));
        if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, px.data()))
            throw InputError(file + ": cannot read its texels (" + in->geterror() + ")");
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x < size; ++x) {
                const size_t t = size_t(y) * size_t(size) + size_t(x);
                const float* p =
                    &px[(size_t(y - y0) * size_t(size) + size_t(x)) * size_t(spec.nchannels)];
                for (int c = 0; c < 3; ++c)
                    r.normal_tangent[t * 3 + size_t(c)] = p[place[size_t(c)]];
                for (int c = 0; c < 3; ++c)
                    r.normal_object[t * 3 + size_t(c)] = p[place[3 + size_t(c)]];
                r.distance[t] = p[place[6]];
                r.coverage[t] = p[place[7]];
                r.hit[t] = p[place[8]];
            }
        const auto get = [&](const char* name) {
            return std::strtod(spec.get_string_attribute(name, "0").c_str(), nullptr);
        };
        const size_t rays = size_t(get("relief:bake_rays")),
                     misses = size_t(get("relief:bake_misses"));
        r.rays += rays;
        r.misses += misses;
        r.samples_on_low += size_t(get("relief:bake_samples_on_low"));
        r.overlaps += size_t(get("relief:bake_overlaps"));
        if (rays > misses) {  // a band without a hit has no distance range
            d_min = std::min(d_min, float(get("relief:bake_distance_min")));
            d_max = std::max(d_max, float(get("relief:bake_distance_max")));
        }
        r.front = float(get("relief:bake_front"));
        r.back = float(get("relief:bake_back"));
        r.seconds += get("relief:bake_seconds");
        r.build_seconds += get("relief:bake_bvh_seconds");
    }
    r.distance_min = d_min <= d_max ? d_min : 0.0f;
    r.distance_max = d_min <= d_max ? d_max : 0.0f;
    return r;
}

}  // namespace relief
