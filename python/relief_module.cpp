// python/relief_module.cpp: `import relief` (pybind11). The same pipeline as `relief render` and
// `relief compare` (tools/render_options.cpp, renderer/compare), with NumPy arrays and dicts
// instead of files:
//   relief.render(scene, **overrides) -> {"beauty": HxWx4, "normal": HxWx3, ...} (float32)
//   relief.compare(scene, out_dir, **options) -> {"rows": [...], "means": {...}, ...}
//   relief.plugins() -> [{"name", "kind", "summary", "origin", "params": [...]}, ...]
//   relief.load_plugins(path) -> loads a plugin library, or every *.so of a folder
// `scene` is a scene file or glTF path, or a dict in the scene format (relative paths in it are
// resolved against the working directory). Bad input raises ValueError with Relief's message.
#include <dlfcn.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <filesystem>
#include <fstream>

#include "renderer/accel/accel.h"
#include "renderer/compare/compare.h"
#include "renderer/film/film.h"
#include "renderer/integrators/render.h"
#include "renderer/scene/load.h"
#include "renderer/shading/plugin.h"
#include "renderer/shading/plugin_library.h"
#include "renderer/util/error.h"
#include "tools/render_options.h"

namespace py = pybind11;

namespace relief {

namespace {

/// A Python value as JSON (dicts, lists, strings, numbers, bools, None).
nlohmann::json to_json(const py::handle& v) {
    if (v.is_none()) return nullptr;
    if (py::isinstance<py::bool_>(v)) return v.cast<bool>();
    if (py::isinstance<py::int_>(v)) return v.cast<long long>();
    if (py::isinstance<py::float_>(v)) return v.cast<double>();
    if (py::isinstance<py::str>(v)) return v.cast<std::string>();
    if (py::isinstance<py::dict>(v)) {
        nlohmann::json o = nlohmann::json::object();
        for (const auto& [key, value] : v.cast<py::dict>())
            o[py::str(key).cast<std::string>()] = to_json(value);
        return o;
    }
    if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v)) {
        nlohmann::json a = nlohmann::json::array();
        for (const auto& item : v) a.push_back(to_json(item));
        return a;
    }
    if (py::hasattr(v, "tolist")) return to_json(v.attr("tolist")());  // NumPy values
    throw InputError("cannot put a Python " + py::str(v.get_type()).cast<std::string>() +
                     " into a scene");
}

py::object to_python(const nlohmann::json& j) {
    switch (j.type()) {
        case nlohmann::json::value_t::null:
            return py::none();
        case nlohmann::json::value_t::boolean:
            return py::bool_(j.get<bool>());
        case nlohmann::json::value_t::number_integer:
        case nlohmann::json::value_t::number_unsigned:
            return py::int_(j.get<long long>());
        case nlohmann::json::value_t::number_float:
            return py::float_(j.get<double>());
        case nlohmann::json::value_t::string:
            return py::str(j.get<std::string>());
        case nlohmann::json::value_t::array: {
            py::list l;
            for (const auto& e : j) l.append(to_python(e));
            return l;
        }
        default: {
            py::dict d;
            for (const auto& [k, e] : j.items()) d[py::str(k)] = to_python(e);
            return d;
        }
    }
}

/// The scene a Python caller names: a path, or a dict in the scene format.
Scene scene_of(const py::object& scene) {
    if (py::isinstance<py::dict>(scene)) {
        const std::string text = to_json(scene).dump();
        const std::string here = (std::filesystem::current_path() / "<dict>.json").string();
        return load_scene_text(text, here);
    }
    if (py::isinstance<py::str>(scene) || py::hasattr(scene, "__fspath__"))
        return load_scene(py::str(scene).cast<std::string>());
    throw InputError("scene: expected a file name or a dict in the scene format");
}

/// Keyword overrides as `relief render`'s options (the same names, with _ for -).
tools::RenderCliOptions render_overrides(const py::kwargs& kw, const std::string& source) {
    tools::RenderCliOptions o;
    o.scene = source;
    o.quiet = true;
    for (const auto& [key, value] : kw) {
        const std::string k = py::str(key);
        if (k == "spp")
            o.spp = value.cast<int>();
        else if (k == "width")
            o.width = value.cast<int>();
        else if (k == "height")
            o.height = value.cast<int>();
        else if (k == "seed")
            o.seed = value.cast<uint32_t>();
        else if (k == "max_depth")
            o.max_depth = value.cast<int>();
        else if (k == "threads")
            o.threads = value.cast<int>();
        else if (k == "camera")
            o.camera = py::str(value).cast<std::string>();
        else if (k == "integrator")
            o.integrator = value.cast<std::string>();
        else if (k == "detail")
            o.detail = value.cast<std::string>();
        else if (k == "filter")
            o.filter = value.cast<std::string>();
        else if (k == "sampler")
            o.sampler = value.cast<std::string>();
        else if (k == "normal_policy")
            o.normal_policy = value.cast<std::string>();
        else if (k == "texture_filter")
            o.texture_filter = value.cast<std::string>();
        else if (k == "background")
            o.background = value.cast<std::string>();
        else if (k == "exposure")
            o.exposure = value.cast<float>();
        else
            throw InputError("render: unknown option \"" + k +
                             "\"; expected spp, width, height, seed, max_depth, threads, camera, "
                             "integrator, detail, filter, sampler, normal_policy, "
                             "texture_filter, background, exposure");
    }
    const auto one_of = [](const std::optional<std::string>& v, const char* what,
                           std::vector<std::string> names) {
        if (v && std::find(names.begin(), names.end(), *v) == names.end())
            throw InputError(std::string("render: ") + what + " \"" + *v + "\"; expected one of " +
                             join_names(names));
    };
    one_of(o.integrator, "integrator", {"path", "raster", "aov"});
    one_of(o.filter, "filter", {"box", "gaussian"});
    one_of(o.sampler, "sampler", {"sobol", "independent"});
    one_of(o.normal_policy, "normal_policy", normal_policy_names());
    one_of(o.texture_filter, "texture_filter", texture_filter_names());
    one_of(o.background, "background", background_names());
    if ((o.spp && *o.spp < 1) || (o.width && *o.width < 1) || (o.height && *o.height < 1) ||
        (o.max_depth && *o.max_depth < 0))
        throw InputError("render: spp, width and height must be at least 1, max_depth at least 0");
    return o;
}

py::dict render_py(const py::object& scene_arg, const py::kwargs& kw) {
    Scene scene = scene_of(scene_arg);
    const tools::RenderCliOptions o = render_overrides(kw, scene.source);
    tools::apply_render_options(o, scene.settings);
    RenderStats stats;
    Film film(1, 1);
    {
        py::gil_scoped_release release;
        stats.displacement = tools::prepare_detail(scene);
        Accel accel(scene);
        RenderOptions ro;
        ro.threads = tools::resolve_threads(o.threads, true);
        film = render(scene, accel, scene.settings, ro, stats);
    }
    py::dict out;
    const size_t w = size_t(film.width()), h = size_t(film.height());
    const size_t nc = size_t(film.channel_count());
    const std::vector<float>& px = film.pixels();
    size_t first = 0;
    for (const Layer& layer : Film::layers()) {
        const size_t n = layer.channels.size();
        py::array_t<float> a({h, w, n});
        auto m = a.mutable_unchecked<3>();
        for (size_t y = 0; y < h; ++y)
            for (size_t x = 0; x < w; ++x)
                for (size_t c = 0; c < n; ++c) m(y, x, c) = px[(y * w + x) * nc + first + c];
        out[py::str(layer.name.empty() ? "beauty" : layer.name)] = a;
        first += n;
    }
    py::dict info;
    info["seconds"] = stats.seconds;
    info["samples"] = stats.samples;
    info["rays"] = stats.rays + stats.shadow_rays;
    info["camera"] = stats.camera;
    info["displacement"] = stats.displacement;
    info["metadata"] = tools::render_metadata(scene, stats);
    out["info"] = info;
    return out;
}

py::dict compare_py(const py::object& scene_arg, const std::string& out_dir, const py::kwargs& kw) {
    CompareOptions o;
    if (py::isinstance<py::dict>(scene_arg)) {
        // compare reads a file: the dict goes to one in the output folder.
        std::filesystem::create_directories(out_dir);
        o.scene = (std::filesystem::path(out_dir) / "scene.json").string();
        std::ofstream(o.scene) << to_json(scene_arg).dump(1);
    } else {
        o.scene = py::str(scene_arg).cast<std::string>();
    }
    o.out_dir = out_dir;
    o.quiet = true;
    for (const auto& [key, value] : kw) {
        const std::string k = py::str(key);
        if (k == "modes")
            o.modes = value.cast<std::vector<std::string>>();
        else if (k == "reference")
            o.reference = value.cast<std::string>();
        else if (k == "reference_mesh")
            o.reference_mesh = value.cast<std::string>();
        else if (k == "elevations")
            o.elevations = value.cast<std::vector<float>>();
        else if (k == "azimuths")
            o.azimuths = value.cast<std::vector<float>>();
        else if (k == "camera")
            o.camera = value.cast<std::string>();
        else if (k == "spp")
            o.spp = value.cast<int>();
        else if (k == "width")
            o.width = value.cast<int>();
        else if (k == "height")
            o.height = value.cast<int>();
        else if (k == "seed")
            o.seed = value.cast<uint32_t>();
        else if (k == "band_width")
            o.band_width = value.cast<float>();
        else if (k == "threads")
            o.threads = value.cast<int>();
        else
            throw InputError("compare: unknown option \"" + k +
                             "\"; expected modes, reference, reference_mesh, elevations, "
                             "azimuths, camera, spp, width, height, seed, band_width, threads");
    }
    CompareResult r;
    {
        py::gil_scoped_release release;
        r = run_compare(o);
    }
    py::list rows;
    py::dict means;
    for (const MetricRow& row : r.rows) {
        py::dict d;
        d["mode"] = row.mode;
        d["camera"] = row.camera;
        d["elevation"] = row.elevation;
        d["azimuth"] = row.azimuth;
        d["region"] = row.region;
        d["metric"] = row.metric;
        d["value"] = row.value;
        rows.append(d);
    }
    for (const std::string& mode : r.modes) {
        py::dict regions;
        for (const char* region : {"all", "interior", "silhouette"}) {
            py::dict metrics;
            for (const MetricRow& row : r.rows)
                if (row.mode == mode && row.region == region && !metrics.contains(row.metric))
                    metrics[py::str(row.metric)] = r.mean(mode, region, row.metric);
            regions[region] = metrics;
        }
        means[py::str(mode)] = regions;
    }
    py::dict out;
    out["rows"] = rows;
    out["means"] = means;
    out["modes"] = r.modes;
    out["reference"] = r.reference_label();
    out["reference_converged"] = r.reference_check.converged;
    out["report"] = (std::filesystem::path(out_dir) / "report.html").string();
    out["seconds"] = r.seconds;
    return out;
}

py::list plugins_py() {
    py::list out;
    const PluginRegistry& registry = PluginRegistry::instance();
    for (const PluginInfo& info : registry.list()) {
        py::dict d;
        d["name"] = info.name;
        d["kind"] = info.kind == PluginKind::Bsdf ? "bsdf" : "detail";
        d["summary"] = info.summary;
        d["origin"] = registry.origin(info.name);
        d["detail_mode"] = info.detail_mode;
        py::list params;
        for (const ParamSpec& p : info.params) {
            py::dict q;
            q["name"] = p.name;
            q["type"] = param_type_name(p.type);
            q["default"] = to_python(p.default_value);
            q["min"] = p.min;
            q["max"] = p.max;
            q["enum"] = p.enum_values;
            q["doc"] = p.doc;
            params.append(q);
        }
        d["params"] = params;
        out.append(d);
    }
    return out;
}

void load_plugins_py(const std::string& path) {
    if (std::filesystem::is_directory(path))
        load_plugin_folder(path);
    else
        load_plugin_library(path);
}

}  // namespace

}  // namespace relief

PYBIND11_MODULE(relief, m) {
    m.doc() = "Relief: a path tracer for comparing surface-detail techniques";
    m.attr("__version__") = RELIEF_VERSION;
    // Plugin libraries resolve their references to Relief against the program that loads them:
    // here this module, which Python opened with RTLD_LOCAL. Reopened RTLD_GLOBAL, its symbols
    // are there for them.
    Dl_info self;
    if (dladdr(reinterpret_cast<void*>(&relief::load_plugins_py), &self) && self.dli_fname)
        dlopen(self.dli_fname, RTLD_NOW | RTLD_NOLOAD | RTLD_GLOBAL);
    // Relief's InputError (bad input: files, JSON paths, values) as ValueError.
    py::register_exception<relief::InputError>(m, "InputError", PyExc_ValueError);
    m.def("render", &relief::render_py, py::arg("scene"),
          "Renders a scene (a file name, or a dict in the scene format) with `relief render`'s "
          "options as keywords (spp, width, height, seed, max_depth, threads, camera, "
          "integrator, detail, filter, sampler, normal_policy, texture_filter, exposure). "
          "Returns a dict of float32 arrays, height x width x channels: beauty (RGBA) and "
          "every AOV layer of the EXR, and `info`.");
    m.def("compare", &relief::compare_py, py::arg("scene"), py::arg("out_dir"),
          "Runs `relief compare` into out_dir (keywords: modes, reference, reference_mesh, "
          "elevations, azimuths, camera, spp, width, height, seed, band_width, threads) and "
          "returns its metrics: every row, and per mode the mean over cameras by region.");
    m.def("plugins", &relief::plugins_py,
          "Every plugin, built in or loaded, with its schema and where it came from.");
    m.def("load_plugins", &relief::load_plugins_py, py::arg("path"),
          "Loads a plugin library, or every *.so of a folder (RELIEF_PLUGIN_PATH is read at "
          "import).");
    relief::load_plugin_path_from_environment();
}
