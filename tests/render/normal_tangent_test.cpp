// tests/render/normal_tangent_test.cpp: the Khronos NormalTangentTest and NormalTangentMirrorTest,
// measured. Each model is a grid of cell pairs: in each pair one cell is real geometry (a
// bump) and its neighbour is a flat quad whose normal map was baked from that geometry. A
// renderer that gets the tangent frame right shows the same normals in both cells of a pair.
//
// The test renders the `normal` layer from the front with a distant camera (almost orthographic),
// finds the cells as connected regions of coverage, pairs them left to right within each row,
// and compares the normals of the two cells of a pair pixel by pixel (after the pair's offset)
// on the cells' interior (a 12% border is left out: the bump's rim and the quad's edge). The
// threshold on the mean angle per pair is set from measurement (see the figures in
// docs/normal-mapping.md): correct frames stay far below it, each known fault goes far above.
//
// Known faults, each shown to fail: the green channel flipped (`y: dx`) and the supplied tangents
// ignored in favour of a derivative frame without handedness (`frame: unsigned`, the
// NormalTangentMirrorTest failure). Per-face tangents (`frame: face`) cannot show here: the
// mapped cells are flat quads, where the face frame is the vertex frame (measured: the same
// 1.3-2.0 degrees); tests/render/normal_map_test.cpp catches them on a curved mesh.
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <numeric>

#include "renderer/scene/load.h"
#include "tests/render/render_fixture.h"

namespace relief::test {
namespace {

namespace fs = std::filesystem;

std::string model(const std::string& name) {
    return std::string(RELIEF_SHARED_DIR) + "/data/gltf/" + name + "/glTF/" + name + ".gltf";
}

struct Box {
    int x0, y0, x1, y1;  // inclusive
    int w() const { return x1 - x0 + 1; }
    int h() const { return y1 - y0 + 1; }
};

/// Connected regions (4-neighbour) of covered pixels, roughly square and cell sized.
std::vector<Box> find_cells(const Film& film) {
    const int w = film.width(), h = film.height();
    std::vector<int> label(size_t(w) * h, -1);
    std::vector<Box> boxes;
    std::vector<int> areas;
    const int alpha = film_channel("A");
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            if (label[size_t(y) * w + x] >= 0 || film.at(x, y, alpha) < 0.999f) continue;
            Box b{x, y, x, y};
            int area = 0;
            std::vector<std::pair<int, int>> stack{{x, y}};
            label[size_t(y) * w + x] = int(boxes.size());
            while (!stack.empty()) {
                auto [px, py] = stack.back();
                stack.pop_back();
                ++area;
                b = {std::min(b.x0, px), std::min(b.y0, py), std::max(b.x1, px),
                     std::max(b.y1, py)};
                const int nx[4] = {px + 1, px - 1, px, px}, ny[4] = {py, py, py + 1, py - 1};
                for (int k = 0; k < 4; ++k) {
                    if (nx[k] < 0 || ny[k] < 0 || nx[k] >= w || ny[k] >= h) continue;
                    int& l = label[size_t(ny[k]) * w + nx[k]];
                    if (l >= 0 || film.at(nx[k], ny[k], alpha) < 0.999f) continue;
                    l = int(boxes.size());
                    stack.push_back({nx[k], ny[k]});
                }
            }
            boxes.push_back(b);
            areas.push_back(area);
        }
    std::vector<Box> cells;
    for (size_t i = 0; i < boxes.size(); ++i) {
        const float aspect = float(boxes[i].w()) / float(boxes[i].h());
        if (aspect > 0.8f && aspect < 1.25f && boxes[i].w() > w / 30) cells.push_back(boxes[i]);
    }
    return cells;
}

struct PairStats {
    double mean_angle;  // degrees
    Box a, b;
};

/// Pairs the cells left to right in each row and measures the normal difference per pair.
std::vector<PairStats> compare_pairs(const Film& film, std::vector<Box> cells) {
    std::sort(cells.begin(), cells.end(),
              [](const Box& p, const Box& q) { return p.y0 + p.y1 < q.y0 + q.y1; });
    std::vector<std::vector<Box>> rows;
    for (const Box& c : cells) {
        if (rows.empty() ||
            std::abs((c.y0 + c.y1) - (rows.back()[0].y0 + rows.back()[0].y1)) > rows.back()[0].h())
            rows.emplace_back();
        rows.back().push_back(c);
    }
    const int nx = film_channel("normal.X"), ny = film_channel("normal.Y"),
              nz = film_channel("normal.Z");
    const auto normal = [&](int x, int y) {
        return glm::normalize(vec3(film.at(x, y, nx), film.at(x, y, ny), film.at(x, y, nz)));
    };
    std::vector<PairStats> out;
    for (auto& row : rows) {
        std::sort(row.begin(), row.end(), [](const Box& p, const Box& q) { return p.x0 < q.x0; });
        for (size_t i = 0; i + 1 < row.size(); i += 2) {
            const Box& a = row[i];
            const Box& b = row[i + 1];
            const int size = std::min({a.w(), a.h(), b.w(), b.h()});
            const int margin = int(0.12f * float(size));
            double sum = 0.0;
            int n = 0;
            for (int y = margin; y < size - margin; ++y)
                for (int x = margin; x < size - margin; ++x) {
                    const float c =
                        glm::dot(normal(a.x0 + x, a.y0 + y), normal(b.x0 + x, b.y0 + y));
                    sum += glm::degrees(std::acos(std::clamp(double(c), -1.0, 1.0)));
                    ++n;
                }
            out.push_back({n ? sum / n : 180.0, a, b});
        }
    }
    return out;
}

/// Replaces every material's normal map by one with extra parameters (a known fault).
void override_normal_maps(Scene& scene, const std::string& image, const nlohmann::json& extra) {
    for (Material& m : scene.materials) {
        if (m.detail.empty()) continue;
        nlohmann::json params = extra;
        params["texture"] = {{"texture", image}};
        m.detail = {make_detail(scene, "normal_map", params)};
    }
}

/// The `normal` layer of the model from the front (or the back) with a distant, narrow camera
/// (nearly orthographic, so the two cells of a pair are seen alike).
Film render_normals(const std::string& name, bool back, const nlohmann::json& extra = {}) {
    Scene scene = load_scene(model(name));
    if (!extra.empty()) {
        const std::string image =
            fs::path(model(name)).parent_path().string() + "/NormalTangentTest_Normal.png";
        override_normal_maps(scene, image, extra);
    }
    scene.cameras = {
        look_at(vec3(0.0f, -0.12f, back ? -60.0f : 60.0f), vec3(0.0f, -0.12f, 0.0f), 2.9f)};
    scene.settings.width = scene.settings.height = 600;
    scene.settings.spp = 4;
    scene.settings.integrator = IntegratorKind::Aov;
    scene.settings.filter = FilterKind::Box;
    scene.settings.camera = "";
    return render_scene(scene);
}

/// Mean angle per cell pair (degrees), worst first, for the model rendered with `extra` normal
/// map parameters (empty: as the file says).
std::vector<PairStats> measure(const std::string& name, const nlohmann::json& extra) {
    const Film film = render_normals(name, false, extra);
    const std::vector<Box> cells = find_cells(film);
    // NormalTangentTest has 3 x 5 pairs; the mirror test adds a mirrored column: 4 x 5 pairs.
    const size_t expected = name == "NormalTangentTest" ? 30 : 40;
    EXPECT_EQ(cells.size(), expected) << name << ": cells found in the coverage";
    std::vector<PairStats> pairs = compare_pairs(film, cells);
    std::sort(pairs.begin(), pairs.end(),
              [](const PairStats& p, const PairStats& q) { return p.mean_angle > q.mean_angle; });
    return pairs;
}

/// A correct frame: every pair's mean angle below this (degrees). The geometry cells are
/// low-poly bumps with interpolated normals, the maps were baked from a smoother source, so
/// the two cells never agree exactly; measured 1.1-2.0 degrees, see docs/normal-mapping.md.
constexpr double kPairThreshold = 4.0;

class NormalTangentModels : public testing::TestWithParam<const char*> {};

TEST_P(NormalTangentModels, MappedCellsMatchTheirGeometryNeighbours) {
    if (!fs::is_regular_file(model(GetParam())))
        GTEST_SKIP() << "shared glTF sample model not found: " << model(GetParam());
    const std::vector<PairStats> pairs = measure(GetParam(), {});
    ASSERT_EQ(pairs.size(), std::string(GetParam()) == "NormalTangentTest" ? 15u : 20u);
    double total = 0.0;
    for (const PairStats& p : pairs) total += p.mean_angle;
    std::cout << GetParam() << ": mean angle per pair, worst " << pairs.front().mean_angle
              << ", average " << total / pairs.size() << " degrees\n";
    for (const PairStats& p : pairs)
        EXPECT_LT(p.mean_angle, kPairThreshold)
            << "cells at x " << p.a.x0 << " and " << p.b.x0 << ", y " << p.a.y0;
}

// The back side (doubleSided: "the back-face MUST have its normals reversed"): seen from behind,
// every normal-mapped cell (the right cell of each pair seen from the front) shows exactly the
// negated front normals at the mirrored pixel, so the maps turn into bowls like the geometry.
// (The geometry cells are not compared: the camera's slight perspective sees their relief
// from two sides.)
TEST_P(NormalTangentModels, BackSideReversesTheMappedNormals) {
    if (!fs::is_regular_file(model(GetParam())))
        GTEST_SKIP() << "shared glTF sample model not found: " << model(GetParam());
    const Film front = render_normals(GetParam(), false);
    const Film back = render_normals(GetParam(), true);
    const std::vector<PairStats> pairs = compare_pairs(front, find_cells(front));
    ASSERT_FALSE(pairs.empty());
    const int nx = film_channel("normal.X"), ny = film_channel("normal.Y"),
              nz = film_channel("normal.Z");
    const auto normal = [&](const Film& f, int x, int y) {
        return glm::normalize(vec3(f.at(x, y, nx), f.at(x, y, ny), f.at(x, y, nz)));
    };
    double worst = 0.0, sum = 0.0;
    int count = 0;
    for (const PairStats& p : pairs) {
        const Box& b = p.b;
        const int margin = int(0.12f * float(b.w()));
        for (int y = b.y0 + margin; y <= b.y1 - margin; ++y)
            for (int x = b.x0 + margin; x <= b.x1 - margin; ++x) {
                const vec3 n = normal(front, x, y), m = normal(back, back.width() - 1 - x, y);
                const double c = glm::dot(n, -m);
                const double angle = glm::degrees(std::acos(std::clamp(c, -1.0, 1.0)));
                worst = std::max(worst, angle);
                sum += angle;
                ++count;
            }
    }
    // Pixel samples differ between the two views (the sample pattern is not mirrored), so
    // single pixels on steep parts of a map differ by a few degrees; the mean is the measure.
    std::cout << GetParam() << ": mapped cells, front normal vs reversed back normal, mean "
              << sum / count << ", worst pixel " << worst << " degrees\n";
    // (Measured 0.25 degrees; a back face left unreversed would be 180 degrees off.)
    EXPECT_LT(sum / count, 1.0);
}

/// The known faults: each makes some pairs disagree by far more than the threshold.
TEST_P(NormalTangentModels, KnownFaultsAreCaught) {
    if (!fs::is_regular_file(model(GetParam())))
        GTEST_SKIP() << "shared glTF sample model not found: " << model(GetParam());
    const bool mirror = std::string(GetParam()) == "NormalTangentMirrorTest";
    std::vector<std::pair<std::string, nlohmann::json>> faults = {
        {"flipped green", {{"y", "dx"}}},
    };
    // Without mirrored cells the handedness cannot matter; the mirror test is the one for it.
    if (mirror) faults.push_back({"supplied tangents ignored", {{"frame", "unsigned"}}});
    for (const auto& [fault, params] : faults) {
        const std::vector<PairStats> pairs = measure(GetParam(), params);
        ASSERT_FALSE(pairs.empty());
        int failing = 0;
        for (const PairStats& p : pairs) failing += p.mean_angle >= kPairThreshold;
        std::cout << GetParam() << " with " << fault << ": worst pair " << pairs.front().mean_angle
                  << " degrees, " << failing << " of " << pairs.size()
                  << " pairs over the threshold\n";
        EXPECT_GT(pairs.front().mean_angle, 2.0 * kPairThreshold) << fault;
    }
}

INSTANTIATE_TEST_SUITE_P(Khronos, NormalTangentModels,
                         testing::Values("NormalTangentTest", "NormalTangentMirrorTest"));

}  // namespace
}  // namespace relief::test
