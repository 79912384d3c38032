// renderer/compare/compare.cpp: running the units of a comparison and measuring them.
#include "renderer/compare/compare.h"

#include <OpenImageIO/imageio.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "renderer/accel/accel.h"
#include "renderer/compare/flip.h"
#include "renderer/compare/lock.h"
#include "renderer/compare/metrics.h"
#include "renderer/compare/pictures.h"
#include "renderer/compare/report.h"
#include "renderer/compare/ssim.h"
#include "renderer/film/film.h"
#include "renderer/film/image_diff.h"
#include "renderer/integrators/render.h"
#include "renderer/scene/detail_mode.h"
#include "renderer/scene/displace.h"
#include "renderer/scene/load.h"
#include "renderer/scene/mesh_reference.h"
#include "renderer/shading/plugin.h"
#include "renderer/util/atomic_file.h"
#include "renderer/util/error.h"
#include "renderer/util/image_end.h"

namespace relief {

namespace fs = std::filesystem;

const CompareUnit* CompareResult::unit(const std::string& mode, const std::string& camera) const {
    for (const CompareUnit& u : units)
        if (u.mode == mode && u.camera.name == camera) return &u;
    return nullptr;
}

double CompareResult::mean(const std::string& mode, const std::string& region,
                           const std::string& metric) const {
    double s = 0.0;
    int n = 0;
    for (const MetricRow& r : rows)
        if (r.mode == mode && r.region == region && r.metric == metric) {
            s += r.value;
            ++n;
        }
    return n ? s / n : std::nan("");
}

std::optional<double> CompareResult::value(const std::string& mode, const std::string& camera,
                                           const std::string& region,
                                           const std::string& metric) const {
    for (const MetricRow& r : rows)
        if (r.mode == mode && r.camera == camera && r.region == region && r.metric == metric)
            return r.value;
    return std::nullopt;
}

std::string ReferenceCheck::summary() const {
    if (!done) return "not measured";
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "%s at %s: half as many micro-edges per pixel change the image by relMSE "
                  "%.3g, another seed by %.3g (Monte Carlo noise); %zu pixels change coverage",
                  converged ? "converged" : "NOT converged", camera.c_str(), coarse_relmse,
                  seed_relmse, coarse_differing_pixels);
    return buf;
}

bool metric_higher_is_better(const std::string& metric) {
    const MetricInfo* m = find_compare_metric(metric);
    return m && m->higher_is_better;
}

namespace {

/// FNV-1a, 64 bits: a fingerprint of what makes a unit's image, to recognise finished units.
std::string fingerprint(const std::string& text) {
    uint64_t h = 1469598103934665603ull;
    for (unsigned char c : text) {
        h ^= c;
        h *= 1099511628211ull;
    }
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", (unsigned long long)h);
    return buf;
}

std::string read_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

/// The string attributes of an EXR header, or empty when it cannot be read.
std::map<std::string, std::string> read_header(const std::string& path) {
    std::map<std::string, std::string> out;
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) return out;
    auto in = OIIO::ImageInput::open(path);
    if (!in) {
        (void)OIIO::geterror();
        return out;
    }
    for (const OIIO::ParamValue& p : in->spec().extra_attribs)
        if (p.type() == OIIO::TypeDesc::STRING) out[p.name().string()] = p.get_string();
    in->close();
    return out;
}

/// What a unit renders changes between builds of one version too (a new sampler, a new
/// reference tessellation): bump this then, so that resumed runs redo their units instead of
/// mixing images of two renderers. 2: Sobol' in reversed bit order, texel-resolving references;
/// 3: displacement welds seams within a tolerance; 4: footprints that shrink with spp, Cycles'
/// bend.
constexpr int kRenderRevision = 4;

std::string unit_key(const std::string& scene_text, const RenderSettings& s,
                     const std::string& mode, const SweepCamera& cam) {
    std::ostringstream k;
    k << RELIEF_VERSION << '.' << kRenderRevision << '|' << fingerprint(scene_text) << '|' << mode
      << '|' << s.width << 'x' << s.height << '|' << s.spp << '|' << s.seed << '|' << s.max_depth
      << '|' << int(s.integrator) << '|' << int(s.filter) << '|' << s.filter_radius << '|'
      << s.sobol << '|' << int(s.normal_policy) << '|' << int(s.texture_filter) << '|'
      << cam.camera.yfov;
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) k << ',' << cam.camera.camera_to_world[c][r];
    return fingerprint(k.str());
}

/// A file name part that is safe on every file system.
std::string safe(const std::string& s) {
    std::string o;
    for (char c : s) o += (std::isalnum((unsigned char)c) || c == '-' || c == '.') ? c : '_';
    return o;
}

struct LoadedRender {
    int width = 0, height = 0;
    FloatImage rgb;  ///< linear beauty
    std::vector<float> coverage;
    std::vector<vec3> normal;
};

LoadedRender load_render(const std::string& path) {
    const ImageData img = read_image(path);
    LoadedRender r;
    r.width = img.width;
    r.height = img.height;
    const int nc = int(img.channels.size());
    auto index = [&](const char* name) {
        const int i = img.channel_index(name);
        if (i < 0) throw InputError(path + ": has no channel " + name);
        return i;
    };
    const int R = index("R"), G = index("G"), B = index("B"), A = index("A");
    const int nx = index("normal.X"), ny = index("normal.Y"), nz = index("normal.Z");
    r.rgb = FloatImage(img.width, img.height, 3);
    r.coverage.resize(r.rgb.pixels());
    r.normal.resize(r.rgb.pixels());
    for (size_t p = 0; p < r.rgb.pixels(); ++p) {
        const float* px = &img.pixels[p * nc];
        r.rgb.data[p * 3 + 0] = px[R];
        r.rgb.data[p * 3 + 1] = px[G];
        r.rgb.data[p * 3 + 2] = px[B];
        r.coverage[p] = px[A];
        r.normal[p] = vec3(px[nx], px[ny], px[nz]);
    }
    return r;
}

}  // namespace

std::string check_compare_unit(const std::string& exr, const std::string& png) {
    try {
        const LoadedRender r = load_render(exr);
        if (r.width <= 0 || r.height <= 0) return exr + ": has no pixels";
    } catch (const std::exception& e) {
        return e.what();
    }
    std::error_code ec;
    if (!fs::is_regular_file(png, ec)) return png + ": missing";
    if (image_cut_off(png, "png")) return png + ": cut off (no IEND chunk at its end)";
    return "";
}

namespace {

/// The metrics of one test render against the reference render of the same camera.
std::vector<MetricRow> measure(const LoadedRender& ref, const LoadedRender& test, float exposure,
                               float band_width, const std::string& heatmap_path,
                               const std::string& silhouette_path) {
    if (ref.width != test.width || ref.height != test.height)
        throw InputError(heatmap_path + ": the test and reference renders differ in size");
    const FloatImage lin_r = display_linear(ref.rgb, exposure),
                     lin_t = display_linear(test.rgb, exposure);
    const FloatImage srgb_r = display_srgb(ref.rgb, exposure),
                     srgb_t = display_srgb(test.rgb, exposure);
    const FloatImage ssim = ssim_map(srgb_r, srgb_t);
    const FloatImage flip = flip_ldr(lin_r, lin_t);
    const FloatImage hdr_flip = flip_hdr(ref.rgb, test.rgb);
    const SilhouetteAnalysis sil =
        analyse_silhouettes(ref.coverage, test.coverage, ref.width, ref.height, band_width);
    write_heatmap(heatmap_path, flip, 1.0f, "FLIP");
    write_silhouette_picture(silhouette_path, sil);

    std::vector<MetricRow> rows;
    auto region_rows = [&](const std::string& region, auto&& in_region) {
        double se = 0.0, rel = 0.0, se_display = 0.0, s_ssim = 0.0, s_flip = 0.0, s_hdr = 0.0,
               s_angle = 0.0;
        size_t n = 0, n_angle = 0;
        for (size_t p = 0; p < ref.rgb.pixels(); ++p) {
            if (!in_region(p)) continue;
            ++n;
            for (int c = 0; c < 3; ++c) {
                const double r = ref.rgb.data[p * 3 + c], t = test.rgb.data[p * 3 + c];
                se += (t - r) * (t - r);
                rel += relmse_term(t, r);
                const double dr = srgb_r.data[p * 3 + c], dt = srgb_t.data[p * 3 + c];
                se_display += (dt - dr) * (dt - dr);
            }
            s_ssim += ssim.data[p];
            s_flip += flip.data[p];
            s_hdr += hdr_flip.data[p];
            if (ref.coverage[p] > 0.5f && test.coverage[p] > 0.5f) {
                const float lr = glm::length(ref.normal[p]), lt = glm::length(test.normal[p]);
                if (lr > 0.0f && lt > 0.0f) {
                    const float d = std::clamp(glm::dot(ref.normal[p], test.normal[p]) / (lr * lt),
                                               -1.0f, 1.0f);
                    s_angle += double(glm::degrees(std::acos(d)));
                    ++n_angle;
                }
            }
        }
        rows.push_back({"", "", 0, 0, region, "pixels", double(n)});
        if (n == 0) return;
        const double values = 3.0 * double(n);
        const double rmse_display = std::sqrt(se_display / values);
        rows.push_back({"", "", 0, 0, region, "rmse", std::sqrt(se / values)});
        rows.push_back({"", "", 0, 0, region, "relmse", rel / values});
        rows.push_back({"", "", 0, 0, region, "psnr",
                        rmse_display > 0.0 ? 20.0 * std::log10(1.0 / rmse_display) : 100.0});
        rows.push_back({"", "", 0, 0, region, "ssim", s_ssim / double(n)});
        rows.push_back({"", "", 0, 0, region, "flip", s_flip / double(n)});
        rows.push_back({"", "", 0, 0, region, "hdr_flip", s_hdr / double(n)});
        if (n_angle > 0)
            rows.push_back({"", "", 0, 0, region, "normal_angle", s_angle / double(n_angle)});
    };
    region_rows("all", [](size_t) { return true; });
    region_rows("interior", [&](size_t p) { return sil.interior.v[p] != 0; });
    region_rows("silhouette", [&](size_t p) { return sil.band.v[p] != 0; });
    rows.push_back({"", "", 0, 0, "silhouette", "iou", sil.iou});
    rows.push_back({"", "", 0, 0, "silhouette", "differing_pixels", double(sil.differing_pixels)});
    rows.push_back({"", "", 0, 0, "silhouette", "max_distance", sil.max_distance});
    rows.push_back({"", "", 0, 0, "silhouette", "mean_distance", sil.mean_distance});
    return rows;
}

/// What the reference's tessellation says about its convergence (docs/displacement.md: at least one
/// micro-triangle per height texel over the visible area; 1 px where the height is procedural).
void convergence_verdict(const DisplacementStats& d, CompareUnit& u) {
    if (d.meshes == 0) {
        u.converged = false;
        u.convergence = "not displaced: the reference mode built no displaced geometry";
        return;
    }
    char buf[96];
    u.converged = d.unconverged_edges == 0;
    std::snprintf(buf, sizeof buf, "; longest micro-edge on screen %.2f px; levels %d-%d",
                  double(d.max_micro_edge_pixels), d.min_level, d.max_level);
    u.convergence = d.convergence() + buf;
}

std::string csv_number(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

void write_metrics(const CompareResult& r) {
    const fs::path dir(r.options.out_dir);
    std::string csv = "mode,camera,elevation,azimuth,region,metric,value\n";
    for (const MetricRow& m : r.rows)
        csv += m.mode + "," + m.camera + "," + csv_number(m.elevation) + "," +
               csv_number(m.azimuth) + "," + m.region + "," + m.metric + "," + csv_number(m.value) +
               "\n";
    write_text_atomically((dir / "metrics.csv").string(), csv);

    nlohmann::json j;
    j["schema"] = "relief-compare/1";
    j["scene"] = r.scene_source;
    j["reference"] = r.options.reference;
    if (!r.reference_meshes.empty()) j["reference_meshes"] = r.reference_meshes;
    j["modes"] = r.modes;
    j["settings"] = {{"width", r.width},
                     {"height", r.height},
                     {"spp", r.spp},
                     {"seed", r.seed},
                     {"exposure", r.exposure},
                     {"band_width_px", r.options.band_width},
                     {"relmse_epsilon", kCompareRelMseEpsilon},
                     {"flip_pixels_per_degree", FlipParameters{}.pixels_per_degree}};
    for (const SweepCamera& c : r.cameras)
        j["cameras"].push_back(
            {{"name", c.name}, {"elevation", c.elevation}, {"azimuth", c.azimuth}});
    if (r.reference_check.done) {
        const ReferenceCheck& c = r.reference_check;
        j["reference_check"] = {
            {"camera", c.camera},           {"coarse_relmse", c.coarse_relmse},
            {"seed_relmse", c.seed_relmse}, {"coarse_differing_pixels", c.coarse_differing_pixels},
            {"converged", c.converged},     {"summary", c.summary()}};
    }
    for (const CompareUnit& u : r.units) {
        nlohmann::json ju = {{"mode", u.mode},
                             {"camera", u.camera.name},
                             {"exr", u.exr},
                             {"png", u.png},
                             {"render_seconds", u.render_seconds},
                             {"build_seconds", u.build_seconds},
                             {"resumed", u.resumed}};
        if (!u.heatmap.empty()) ju["heatmap"] = u.heatmap;
        if (!u.silhouette.empty()) ju["silhouettes"] = u.silhouette;
        if (!u.displacement.empty()) ju["displacement"] = u.displacement;
        if (!u.convergence.empty()) {
            ju["converged"] = u.converged;
            ju["convergence"] = u.convergence;
        }
        j["units"].push_back(ju);
    }
    j["rows"] = nlohmann::json::array();
    for (const MetricRow& m : r.rows)
        j["rows"].push_back({{"mode", m.mode},
                             {"camera", m.camera},
                             {"elevation", m.elevation},
                             {"azimuth", m.azimuth},
                             {"region", m.region},
                             {"metric", m.metric},
                             {"value", m.value}});
    write_text_atomically((dir / "metrics.json").string(), j.dump(1) + "\n");
}

}  // namespace

namespace {

/// What the planning stage decides, for the rendering stage: the scene loaded once, the
/// settings every unit starts from, the high-poly reference if any, and the reference check.
struct ComparePlan {
    Scene base;
    RenderSettings settings;
    std::string scene_text;  ///< the scene file's text, part of every unit's resume key
    bool mesh_reference = false;
    std::string mesh_reference_key;   ///< the reference meshes' files, sizes and times
    std::vector<CompareUnit> checks;  ///< the reference check's renders (coarse, reseed)
    size_t check_cam = 0;             ///< the camera they use
};

/// The resume key of a unit (its EXR's relief:compare_key): what its render depends on.
std::string plan_unit_key(const ComparePlan& plan, const CompareOptions& o, const CompareUnit& u,
                          const std::string& variant) {
    RenderSettings s = plan.settings;
    if (variant == "reseed") s.seed = plan.settings.seed + 1;
    return unit_key(plan.scene_text, s,
                    u.mode + variant +
                        (u.mode == o.reference
                             ? "@" + csv_number(o.reference_oversample) + plan.mesh_reference_key
                             : ""),
                    u.camera);
}

/// The key of a whole run: its units' keys and the measuring settings. The shards of one job
/// array share it (CompareLock).
std::string plan_run_key(const ComparePlan& plan, const CompareResult& result) {
    // Appended piece by piece: GCC 12 misreads "|" + std::string as an overlapping copy.
    std::string all = csv_number(result.options.band_width);
    for (const CompareUnit& u : result.units) {
        all += '|';
        all += plan_unit_key(plan, result.options, u, "");
    }
    for (size_t k = 0; k < plan.checks.size(); ++k) {
        all += '|';
        all += plan_unit_key(plan, result.options, plan.checks[k], k == 0 ? "coarse" : "reseed");
    }
    return fingerprint(all);
}

/// The planning stage: validates the options, loads the scene (and any reference mesh), makes
/// the camera sweep and the units (result.modes, cameras, units, image settings).
ComparePlan plan_compare(CompareResult& result) {
    const CompareOptions o = result.options;
    // The scene once, for its settings and the orbit.
    Scene base = load_scene(o.scene);
    result.scene_source = base.source;
    if (!o.reference_mesh.empty()) {
        if (!base.mesh_references.empty())
            throw InputError("--reference-mesh: " + o.scene +
                             " already names the reference of its objects (`reference`)");
        if (!fs::is_regular_file(o.reference_mesh))
            throw InputError("--reference-mesh: " + o.reference_mesh + ": file not found");
        std::vector<uint32_t> every(base.meshes.size());
        for (size_t i = 0; i < every.size(); ++i) every[i] = uint32_t(i);
        add_mesh_reference(base, o.reference_mesh, mat4(1.0f), every);
    }
    // With high-poly meshes as the truth, the reference render swaps them in; what the
    // reference mode would displace elsewhere in the scene is displaced as usual.
    const bool mesh_reference = !base.mesh_references.empty();
    std::string mesh_reference_key;
    for (const MeshReference& ref : base.mesh_references) {
        result.reference_meshes.push_back(ref.source);
        std::error_code size_ec;
        mesh_reference_key +=
            "|" + ref.source + ":" + std::to_string(fs::file_size(ref.source, size_ec)) + ":" +
            std::to_string(fs::last_write_time(ref.source, size_ec).time_since_epoch().count());
    }
    // A high-poly mesh is the truth itself: its renders are the reference "mesh", and every
    // mode, true displacement of the baked height included, is measured against them.
    const std::string ref_mode = mesh_reference ? "mesh" : o.reference;
    result.options.reference = ref_mode;

    // Validate the modes.
    const std::vector<std::string>& known = detail_modes();
    auto check_mode = [&](const std::string& variant, const char* what) {
        const std::string m = parse_detail_variant(variant).mode;
        if (std::find(known.begin(), known.end(), m) == known.end()) {
            std::string list;
            for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
            throw InputError(std::string(what) + ": unknown mode \"" + m + "\" (modes: " + list +
                             ")");
        }
    };
    if (!mesh_reference) check_mode(ref_mode, "--reference");
    std::set<std::string> seen;
    for (const std::string& m : o.modes) {
        check_mode(m, "--modes");
        if (m != ref_mode && seen.insert(m).second) result.modes.push_back(m);
    }
    if (result.modes.empty())
        throw InputError("--modes: nothing to compare with the reference mode " + ref_mode);
    if (!(o.reference_oversample >= 1.0f && o.reference_oversample <= 16.0f))
        throw InputError("--reference-oversample must be in [1, 16]");
    if (o.elevations.empty() || o.azimuths.empty())
        throw InputError("--elevations and --azimuths need at least one angle each");

    RenderSettings settings = base.settings;
    if (o.spp) settings.spp = *o.spp;
    if (o.width) settings.width = *o.width;
    if (o.height) settings.height = *o.height;
    if (o.seed) settings.seed = *o.seed;
    settings.camera = o.camera;
    // As `relief render`: the film keeps its channels in float; refuse what cannot fit.
    constexpr long long kMaxPixels = 8192LL * 8192LL;
    if (settings.spp < 1 || settings.width < 1 || settings.height < 1 ||
        (long long)settings.width * settings.height > kMaxPixels)
        throw InputError(o.scene + ": --spp must be positive and the image between 1 and " +
                         std::to_string(kMaxPixels) + " pixels (got " +
                         std::to_string(settings.width) + "x" + std::to_string(settings.height) +
                         ")");
    const Camera base_camera = select_camera(base, settings);
    result.cameras = make_sweep(orbit_of(base_camera, base), o.elevations, o.azimuths);
    result.width = settings.width;
    result.height = settings.height;
    result.spp = settings.spp;
    result.seed = settings.seed;
    result.exposure = settings.exposure;
    const std::string scene_text = read_file(o.scene);
    // A displacement reference needs a height to displace: checked on the materials before
    // anything is created or rendered (render_units checks the built geometry again).
    if (ref_mode == "displacement" && !mesh_reference) {
        Scene probe;
        probe.materials = base.materials;
        probe.settings = base.settings;
        probe.textures = base.textures;
        apply_detail_mode(probe, "displacement");
        bool displaces = false;
        for (const Material& m : probe.materials)
            for (const auto& d : m.detail)
                displaces = displaces || std::string(d->mode()) == "displacement";
        if (!displaces)
            throw InputError(o.scene +
                             ": --reference displacement: no material has a height source to "
                             "displace, so the reference would be the base mesh; give the "
                             "materials a height (bump_map, parallax or displacement) or choose "
                             "another --reference");
    }

    const fs::path dir(o.out_dir);
    std::error_code ec;
    for (const char* sub : {"renders", "heatmaps", "silhouettes"}) {
        fs::create_directories(dir / sub, ec);
        if (ec) throw InputError(o.out_dir + ": cannot create the output folder: " + ec.message());
    }

    // The units: the reference first, then every mode, each over every camera.
    std::vector<std::string> render_modes{ref_mode};
    render_modes.insert(render_modes.end(), result.modes.begin(), result.modes.end());
    for (const std::string& mode : render_modes)
        for (const SweepCamera& cam : result.cameras) {
            CompareUnit u;
            u.mode = mode;
            u.camera = cam;
            const std::string stem = safe(mode) + "/" + safe(cam.name);
            u.exr = "renders/" + stem + ".exr";
            u.png = "renders/" + stem + ".png";
            if (mode != ref_mode) {
                u.heatmap = "heatmaps/" + safe(mode) + "_" + safe(cam.name) + ".png";
                u.silhouette = "silhouettes/" + safe(mode) + "_" + safe(cam.name) + ".png";
            }
            result.units.push_back(u);
        }

    // The reference check renders two more images of the reference at the most grazing
    // camera: one tessellated for half the resolution (micro-edges of about 2 px) and one
    // with another seed. Converged means that coarsening the tessellation changes the image
    // less than Monte Carlo noise does.
    const bool check_reference = ref_mode == "displacement" && !mesh_reference;
    size_t check_cam = 0;
    for (size_t c = 0; c < result.cameras.size(); ++c)
        if (std::abs(result.cameras[c].elevation) < std::abs(result.cameras[check_cam].elevation))
            check_cam = c;
    std::vector<CompareUnit> checks;
    if (check_reference)
        for (const char* variant : {"coarse", "reseed"}) {
            CompareUnit u = result.units[check_cam];
            u.exr =
                "renders/" + safe(ref_mode) + "/" + safe(u.camera.name) + "_" + variant + ".exr";
            u.png = u.exr.substr(0, u.exr.size() - 4) + ".png";
            u.convergence.clear();
            checks.push_back(u);
        }
    return ComparePlan{std::move(base),    settings,          scene_text, mesh_reference,
                       mesh_reference_key, std::move(checks), check_cam};
}

}  // namespace

double estimated_unit_cost(const std::string& mode, bool reference, float oversample,
                           float coverage) {
    // Render and geometry seconds per unit, relative to none, averaged over brick_plane,
    // brick_cube, golf_ball and column at 256 x 256, 16 spp (docs/compare.md).
    static const std::map<std::string, double> kCost = {
        {"none", 1.0}, {"normal", 1.15}, {"bump", 1.15}, {"parallax", 3.5}, {"pom", 4.3},
    };
    const std::string base = parse_detail_variant(mode).mode;
    const auto it = kCost.find(base);
    // True displacement and a high-poly mesh: rendering, and the tessellation and BVH, which
    // grow with the square of the oversampling (9.7 times none at the reference's 2).
    const float o = reference ? oversample : 1.0f;
    const double factor = it != kCost.end() ? it->second : 2.5 + 1.8 * double(o) * double(o);
    return factor * (0.25 + 0.75 * double(std::clamp(coverage, 0.0f, 1.0f)));
}

float box_coverage(const Camera& camera, int width, int height, vec3 lo, vec3 hi) {
    const mat4 to_ndc = exr_camera_matrices(camera, width, height).world_to_ndc;
    vec2 a(kInfinity), b(-kInfinity);
    for (int k = 0; k < 8; ++k) {
        const vec3 p((k & 1) ? hi.x : lo.x, (k & 2) ? hi.y : lo.y, (k & 4) ? hi.z : lo.z);
        const vec4 q = to_ndc * vec4(p, 1.0f);
        if (q.w <= 1e-6f) return 1.0f;  // behind the camera: assume the view is full
        const vec2 ndc(q.x / q.w, q.y / q.w);
        a = glm::min(a, ndc);
        b = glm::max(b, ndc);
    }
    const vec2 clipped_a = glm::clamp(a, vec2(0.0f), vec2(1.0f));
    const vec2 clipped_b = glm::clamp(b, vec2(0.0f), vec2(1.0f));
    return std::max(0.0f, clipped_b.x - clipped_a.x) * std::max(0.0f, clipped_b.y - clipped_a.y);
}

std::vector<int> assign_shards(const std::vector<double>& costs, int shard_count) {
    std::vector<size_t> order(costs.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return costs[a] > costs[b]; });
    std::vector<double> load(size_t(std::max(shard_count, 1)), 0.0);
    std::vector<int> shard(costs.size(), 0);
    for (size_t i : order) {
        const size_t least = size_t(std::min_element(load.begin(), load.end()) - load.begin());
        shard[i] = int(least);
        load[least] += costs[i];
    }
    return shard;
}

namespace {

/// The rendering stage: every unit not already complete (resumed by its key), this shard's
/// only when sharded; then the reference check's renders.
void render_units(ComparePlan& plan, CompareResult& result,
                  const std::function<void(const std::string&)>& say) {
    const CompareOptions& o = result.options;
    const std::string& ref_mode = o.reference;
    const Scene& base = plan.base;
    const RenderSettings& settings = plan.settings;
    const bool mesh_reference = plan.mesh_reference;
    std::vector<CompareUnit>& checks = plan.checks;
    const size_t n_units = result.units.size();
    const fs::path dir(o.out_dir);
    std::error_code ec;
    const size_t n_work = n_units + checks.size();
    Scene mode_scene;
    std::string mode_scene_mode;
    // A reference without displaced geometry would make every number meaningless.
    auto require_displaced = [&](const CompareUnit& u) {
        if (u.mode == "displacement" && !mesh_reference &&
            u.convergence.rfind("not displaced", 0) == 0)
            throw InputError(o.scene +
                             ": --reference displacement: no material has a height "
                             "source to displace (see the notes above), so the reference would "
                             "be the base mesh; give the materials a height (bump_map, parallax "
                             "or displacement) or choose another --reference");
    };
    const bool sharded = o.shard_count > 1;
    if (o.shard_count < 1 || o.shard_index < 0 || o.shard_index >= o.shard_count)
        throw InputError("--shard: expected I/N with 0 <= I < N");
    if (sharded && o.merge_only) throw InputError("--shard and --merge-only exclude each other");
    const bool listing = o.missing_shards_of > 0;
    if (listing && (sharded || o.merge_only))
        throw InputError("--missing-shards excludes --shard and --merge-only");
    std::vector<std::string> missing;
    std::set<int> unfinished;
    // Work items go to shards by their estimated cost (the same in every shard of a job).
    vec3 lo, hi;
    base.bounds(lo, hi);
    const auto coverage = [&](const CompareUnit& u) {
        return box_coverage(u.camera.camera, settings.width, settings.height, lo, hi);
    };
    std::vector<double> costs;
    for (const CompareUnit& u : result.units)
        costs.push_back(
            estimated_unit_cost(u.mode, u.mode == ref_mode, o.reference_oversample, coverage(u)));
    for (size_t k = 0; k < checks.size(); ++k)  // the coarse check, then the reseeded one
        costs.push_back(estimated_unit_cost(checks[k].mode, true,
                                            (k == 0 ? 0.5f : 1.0f) * o.reference_oversample,
                                            coverage(checks[k])));
    const std::vector<int> shard_of =
        assign_shards(costs, sharded ? o.shard_count : std::max(1, o.missing_shards_of));
    auto render_unit = [&](CompareUnit& u, size_t index, const std::string& variant) {
        if (sharded && shard_of[index] != o.shard_index) return;
        fs::create_directories(dir / fs::path(u.exr).parent_path(), ec);
        const std::string exr = (dir / u.exr).string(), png = (dir / u.png).string();
        RenderSettings unit_settings = settings;
        if (variant == "reseed") unit_settings.seed = settings.seed + 1;
        const std::string key = plan_unit_key(plan, o, u, variant);
        const auto header = read_header(exr);
        const auto found = header.find("relief:compare_key");
        // A unit whose header is whole but whose pixels are cut off (a write killed on a file
        // system that does not order its writes) is rendered again, not reused.
        std::string damage;
        if (found != header.end() && found->second == key) {
            damage = check_compare_unit(exr, png);
            if (!damage.empty())
                say("warning: " + u.exr + " is damaged (" + damage + "); rendering it again");
        }
        if (found != header.end() && found->second == key && damage.empty()) {
            u.resumed = true;
            auto get = [&](const char* k) {
                const auto it = header.find(k);
                return it == header.end() ? std::string() : it->second;
            };
            u.render_seconds = std::atof(get("relief:render_seconds").c_str());
            u.build_seconds = std::atof(get("relief:build_seconds").c_str());
            u.displacement = get("relief:displacement");
            u.convergence = get("relief:compare_convergence");
            u.converged = get("relief:compare_converged") != "no";
            say("resumed " + u.mode + " " + u.camera.name + variant + " (" + u.exr + ")");
            ++result.resumed;
            if (o.progress) o.progress(double(index + 1) / double(n_work));
            return;
        }
        if (o.merge_only || listing) {
            missing.push_back(u.exr);
            if (listing) unfinished.insert(shard_of[index]);
            return;
        }
        ++result.rendered;
        // The scene is loaded once (textures, tangents) and its detail converted once per
        // mode; each unit renders a copy (plugins are shared, immutable).
        if (mode_scene_mode != u.mode) {
            mode_scene = base;
            // The rest of the scene around a high-poly reference is displaced as the truth.
            const std::string detail =
                mesh_reference && u.mode == ref_mode ? "displacement" : u.mode;
            for (const std::string& note : apply_detail_mode(mode_scene, detail))
                say("note: " + u.mode + ": " + note);
            mode_scene_mode = u.mode;
        }
        Scene scene = mode_scene;
        const bool reference = u.mode == ref_mode;
        const size_t reference_triangles = reference ? use_mesh_references(scene) : 0;
        scene.mesh_references.clear();
        scene.settings = unit_settings;
        apply_variant_settings(parse_detail_variant(u.mode), scene.settings);
        scene.settings.detail = u.mode;
        scene.settings.camera = u.camera.name;
        scene.cameras.push_back(u.camera.camera);
        // Tessellating for a K times larger image makes the micro-edges 1/K px on screen, and
        // the reference also dices every visible height texel (docs/displacement.md's converged);
        // the check's coarse variant halves both.
        const float tess = !reference            ? 1.0f
                           : variant == "coarse" ? 0.5f * o.reference_oversample
                                                 : o.reference_oversample;
        const float texel_density = !reference ? 0.0f : variant == "coarse" ? 0.5f : 1.0f;
        const DisplacementStats d = displace_scene(
            scene, u.camera.camera, std::max(1, int(std::lround(settings.width * tess))),
            std::max(1, int(std::lround(settings.height * tess))), texel_density);
        u.displacement = d.summary();
        if (u.mode == ref_mode && variant.empty()) {
            if (mesh_reference) {
                u.converged = true;
                u.convergence = "the high-poly mesh: " + join_names(result.reference_meshes) +
                                " (" + std::to_string(reference_triangles) + " triangles)";
            } else if (u.mode == "displacement") {
                convergence_verdict(d, u);
            } else {
                u.converged = false;
                u.convergence =
                    "not checked: the reference mode " + u.mode + " is not true displacement";
            }
        }
        Accel accel(scene);
        RenderOptions ro;
        ro.threads = o.threads;
        ro.progress = [&](double f) {
            if (o.progress) o.progress((double(index) + f) / double(n_work));
        };
        RenderStats stats;
        Film film = render(scene, accel, scene.settings, ro, stats);
        // As the EXR header records them, so that a resumed run reports the same numbers.
        u.render_seconds = std::atof(csv_number(stats.seconds).c_str());
        u.build_seconds = std::atof(csv_number(d.seconds + stats.build_seconds).c_str());
        std::map<std::string, std::string> meta{
            {"relief:scene", scene.source},
            {"relief:detail", u.mode},
            {"relief:camera", u.camera.name},
            {"relief:compare_key", key},
            {"relief:render_seconds", csv_number(u.render_seconds)},
            {"relief:build_seconds", csv_number(u.build_seconds)},
        };
        if (!variant.empty()) meta["relief:compare_variant"] = variant;
        if (!u.displacement.empty()) meta["relief:displacement"] = u.displacement;
        if (!u.convergence.empty()) {
            meta["relief:compare_convergence"] = u.convergence;
            meta["relief:compare_converged"] = u.converged ? "yes" : "no";
        }
        // The PNG first: the EXR, with its key, marks the unit complete.
        write_png_preview(film, png, settings.exposure);
        write_exr(film, exr, settings.half_float, meta);
        for (const std::string& e : scene.textures->take_errors())
            say("warning: texture read failed: " + e);
        say("rendered " + u.mode + " " + u.camera.name + (variant.empty() ? "" : " " + variant) +
            " in " + csv_number(stats.seconds) + " s" +
            (u.displacement.empty() ? "" : " (" + u.displacement + ")"));
    };
    for (size_t i = 0; i < n_units; ++i) {
        render_unit(result.units[i], i, "");
        if (result.units[i].mode == ref_mode) require_displaced(result.units[i]);
    }
    for (size_t k = 0; k < checks.size(); ++k)
        render_unit(checks[k], n_units + k, k == 0 ? "coarse" : "reseed");
    if (listing) {
        result.missing_shards.assign(unfinished.begin(), unfinished.end());
        return;
    }
    if (!missing.empty())
        throw InputError(o.out_dir + ": --merge-only: " + std::to_string(missing.size()) + " of " +
                         std::to_string(n_work) + " units are not rendered (first: " +
                         missing.front() + "); run the missing shards, or drop --merge-only");
}

/// The measuring stage: every mode x camera against the reference render of that camera (in
/// parallel), the reference check's verdict, and the time rows; into result.rows.
void measure_units(CompareResult& result, const std::vector<CompareUnit>& checks, size_t check_cam,
                   float exposure, const std::function<void(const std::string&)>& say) {
    const CompareOptions& o = result.options;
    const std::string& ref_mode = o.reference;
    const fs::path dir(o.out_dir);
    const size_t n_units = result.units.size();
    std::vector<std::vector<MetricRow>> per_unit(n_units);
    const size_t n_cams = result.cameras.size();
    std::vector<LoadedRender> refs(n_cams);
    std::vector<std::string> errors(n_units);
    const int threads = o.threads > 0 ? o.threads : tbb::this_task_arena::max_concurrency();
    tbb::task_arena arena(threads);
    arena.execute([&] {
        tbb::parallel_for(size_t(0), n_cams, [&](size_t c) {
            try {
                refs[c] = load_render((dir / result.units[c].exr).string());
            } catch (const std::exception& e) {
                errors[c] = e.what();
            }
        });
    });
    for (const std::string& e : errors)
        if (!e.empty()) throw InputError(e);
    if (checks.size() == 2) {
        const LoadedRender coarse = load_render((dir / checks[0].exr).string());
        const LoadedRender reseed = load_render((dir / checks[1].exr).string());
        const LoadedRender& fine = refs[check_cam];
        auto relmse = [&](const LoadedRender& a) {
            double s = 0.0;
            for (size_t k = 0; k < fine.rgb.data.size(); ++k) {
                const double r = fine.rgb.data[k], t = a.rgb.data[k];
                s += relmse_term(t, r);
            }
            return s / double(fine.rgb.data.size());
        };
        ReferenceCheck& c = result.reference_check;
        c.done = true;
        c.camera = result.cameras[check_cam].name;
        c.coarse_relmse = relmse(coarse);
        c.seed_relmse = relmse(reseed);
        for (size_t k = 0; k < fine.coverage.size(); ++k)
            c.coarse_differing_pixels += (fine.coverage[k] > 0.5f) != (coarse.coverage[k] > 0.5f);
        c.converged = c.coarse_relmse <= c.seed_relmse;
        const SweepCamera& cam = result.cameras[check_cam];
        for (const auto& [name, v] :
             {std::pair<const char*, double>{"coarse_relmse", c.coarse_relmse},
              {"seed_relmse", c.seed_relmse},
              {"coarse_differing_pixels", double(c.coarse_differing_pixels)}})
            result.rows.push_back({ref_mode, cam.name, cam.elevation, cam.azimuth, "all", name, v});
        say("reference check: " + c.summary());
    }
    arena.execute([&] {
        tbb::parallel_for(n_cams, n_units, [&](size_t i) {
            const CompareUnit& u = result.units[i];
            try {
                const LoadedRender test = load_render((dir / u.exr).string());
                per_unit[i] = measure(refs[i % n_cams], test, exposure, o.band_width,
                                      (dir / u.heatmap).string(), (dir / u.silhouette).string());
            } catch (const std::exception& e) {
                errors[i] = e.what();
            }
        });
    });
    for (const std::string& e : errors)
        if (!e.empty()) throw InputError(e);
    for (size_t i = 0; i < n_cams; ++i) {
        const CompareUnit& u = result.units[i];
        result.rows.push_back({u.mode, u.camera.name, u.camera.elevation, u.camera.azimuth, "all",
                               "render_seconds", u.render_seconds});
        result.rows.push_back({u.mode, u.camera.name, u.camera.elevation, u.camera.azimuth, "all",
                               "build_seconds", u.build_seconds});
    }
    for (size_t i = n_cams; i < n_units; ++i) {
        const CompareUnit& u = result.units[i];
        for (MetricRow row : per_unit[i]) {
            row.mode = u.mode;
            row.camera = u.camera.name;
            row.elevation = u.camera.elevation;
            row.azimuth = u.camera.azimuth;
            result.rows.push_back(row);
        }
        result.rows.push_back({u.mode, u.camera.name, u.camera.elevation, u.camera.azimuth, "all",
                               "render_seconds", u.render_seconds});
        result.rows.push_back({u.mode, u.camera.name, u.camera.elevation, u.camera.azimuth, "all",
                               "build_seconds", u.build_seconds});
    }
}

}  // namespace

std::string CompareResult::reference_label() const {
    if (reference_meshes.empty()) return options.reference;
    std::string names;
    for (const std::string& m : reference_meshes)
        names += (names.empty() ? "" : ", ") + fs::path(m).filename().string();
    return "high-poly mesh " + names;
}

CompareResult run_compare(const CompareOptions& o) {
    const auto t0 = std::chrono::steady_clock::now();
    auto say = [&](const std::string& s) {
        if (o.log) o.log(s);
    };
    CompareResult result;
    result.options = o;

    const fs::path dir(o.out_dir);
    ComparePlan plan = plan_compare(result);
    // One run (or the shards of one job) per folder at a time.
    const CompareLock lock(o.out_dir, plan_run_key(plan, result));
    render_units(plan, result, say);
    const bool sharded = o.shard_count > 1;
    if (sharded || o.missing_shards_of > 0) {
        result.seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        return result;
    }

    measure_units(result, plan.checks, plan.check_cam, plan.settings.exposure, say);
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    write_metrics(result);
    write_report(result, (dir / "report.html").string());
    result.measured = true;
    return result;
}

}  // namespace relief
