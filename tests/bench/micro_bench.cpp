// tests/bench/micro_bench.cpp: Google Benchmark timings of the path tracer's per-vertex pieces
// (sampler, camera samples, BSDFs, light sampling, shading-point construction, raw Embree queries),
// to find where the shading overhead that `relief bench` reports goes. Not a test: run
//   build/tests/relief_micro_bench
#include <benchmark/benchmark.h>

#include <glm/gtc/matrix_transform.hpp>

#include "renderer/accel/accel.h"
#include "renderer/integrators/camera_ray.h"
#include "renderer/integrators/lights.h"
#include "renderer/integrators/surface.h"
#include "renderer/math/sampler.h"
#include "renderer/scene/mikktspace.h"
#include "renderer/scene/shapes.h"
#include "renderer/shading/plugin.h"
#include "tests/common/tangent_meshes.h"

namespace relief {
namespace {

void BM_SobolGet2d(benchmark::State& state) {
    uint32_t i = 0;
    for (auto _ : state) {
        PixelSampler s(SamplerKind::Sobol, 1, i & 511, i >> 9, i & 15, 16);
        benchmark::DoNotOptimize(s.get_2d());
        ++i;
    }
}
BENCHMARK(BM_SobolGet2d);

void BM_IndependentGet2d(benchmark::State& state) {
    uint32_t i = 0;
    for (auto _ : state) {
        PixelSampler s(SamplerKind::Independent, 1, i & 511, i >> 9, i & 15, 16);
        benchmark::DoNotOptimize(s.get_2d());
        ++i;
    }
}
BENCHMARK(BM_IndependentGet2d);

/// The 16 camera samples of one pixel (sampler, Gaussian filter offset, camera ray), started
/// one at a time (start_camera_sample, as render.cpp's loop without packets does) or all at once
/// (start_camera_samples, the packet path): time per pixel. Pixel i of a 512 x 512 image.
template <bool kAtOnce>
void camera_samples(benchmark::State& state) {
    Camera camera;
    camera.camera_to_world =
        glm::inverse(glm::lookAt(vec3(0, 2, 5), vec3(0, 0.5f, 0), vec3(0, 1, 0)));
    camera.yfov = glm::radians(40.0f);
    const PinholeCamera pinhole(camera, 512, 512);
    const PixelFilter filter(FilterKind::Gaussian, 1.5f);
    constexpr int N = PixelSampler::kBatch;
    PixelSampler samplers[N];
    CameraRay rays[N];
    uint32_t i = 0;
    for (auto _ : state) {
        const int x = int(i % 512u), y = int((i / 512u) % 512u);
        const uint32_t key = PixelSampler::pixel_key(1, uint32_t(x), uint32_t(y));
        if constexpr (kAtOnce) {
            start_camera_samples(pinhole, filter, SamplerKind::Sobol, key, x, y, 0, N, N, samplers,
                                 rays);
        } else {
            for (int s = 0; s < N; ++s)
                rays[s] = start_camera_sample(pinhole, filter, SamplerKind::Sobol, key, x, y,
                                              uint32_t(s), N, samplers[s]);
        }
        benchmark::DoNotOptimize(rays);
        benchmark::DoNotOptimize(samplers);
        benchmark::ClobberMemory();
        ++i;
    }
}
void BM_CameraSamplesOneByOne(benchmark::State& state) { camera_samples<false>(state); }
void BM_CameraSamplesAtOnce(benchmark::State& state) { camera_samples<true>(state); }
BENCHMARK(BM_CameraSamplesOneByOne);
BENCHMARK(BM_CameraSamplesAtOnce);

std::shared_ptr<const BsdfPlugin> make_bsdf(const std::string& name, const nlohmann::json& params,
                                            TextureStore& textures) {
    ProblemList problems;
    return std::dynamic_pointer_cast<const BsdfPlugin>(
        create_plugin(name, PluginKind::Bsdf, params, "bench", "bsdf", "", textures, problems));
}

/// setup + eval + pdf + sample, the BSDF work of one path vertex with one light sample.
void bsdf_vertex(benchmark::State& state, const std::string& name, const nlohmann::json& params) {
    TextureStore textures;
    const auto bsdf = make_bsdf(name, params, textures);
    ShadingPoint sp;
    sp.textures = &textures;
    uint32_t i = 0;
    for (auto _ : state) {
        PixelSampler s(SamplerKind::Independent, 2, i, 0, 0, 1);
        BsdfInstance b;
        bsdf->setup(sp, b);
        const vec3 wo = glm::normalize(vec3(0.3f, 0.1f, 0.9f));
        const vec3 wi = glm::normalize(vec3(-0.2f, 0.4f, 0.8f));
        benchmark::DoNotOptimize(bsdf->eval(b, wo, wi));
        benchmark::DoNotOptimize(bsdf->pdf(b, wo, wi));
        benchmark::DoNotOptimize(bsdf->sample(b, wo, s.get_1d(), s.get_2d()));
        ++i;
    }
}
void BM_DiffuseVertex(benchmark::State& state) { bsdf_vertex(state, "diffuse", {}); }
void BM_GltfPbrVertex(benchmark::State& state) {
    bsdf_vertex(state, "gltf_pbr", {{"metallic", 0.0}, {"roughness", 0.4}});
}
BENCHMARK(BM_DiffuseVertex);
BENCHMARK(BM_GltfPbrVertex);

/// A 2M-triangle floor and a sphere, like scenes/bench/dense.json.
Scene bench_scene(int floor_resolution) {
    Scene scene;
    scene.textures = std::make_shared<TextureStore>();
    Material m;
    m.bsdf = make_bsdf("diffuse", {}, *scene.textures);
    scene.materials.push_back(m);
    scene.meshes.push_back(make_plane(8.0f, floor_resolution));
    Mesh sphere = make_uv_sphere(1.0f, 64);
    transform_mesh(sphere,
                   mat4(vec4(1, 0, 0, 0), vec4(0, 1, 0, 0), vec4(0, 0, 1, 0), vec4(0, 1, 0, 1)));
    scene.meshes.push_back(sphere);
    Light sun;
    sun.type = LightType::Directional;
    sun.direction = glm::normalize(vec3(-1, -1, -1));
    Light env;
    env.type = LightType::Environment;
    scene.lights = {sun, env};
    return scene;
}

/// Random rays from above the floor towards it (incoherent, like bounce rays).
Ray random_ray(uint32_t i) {
    PixelSampler s(SamplerKind::Independent, 3, i, 0, 0, 1);
    Ray r;
    r.origin = vec3(8.0f * s.get_1d() - 4.0f, 0.5f + 2.0f * s.get_1d(), 8.0f * s.get_1d() - 4.0f);
    r.dir = glm::normalize(vec3(s.get_1d() - 0.5f, -1.0f, s.get_1d() - 0.5f));
    return r;
}

void BM_EmbreeIntersect(benchmark::State& state) {
    const Scene scene = bench_scene(int(state.range(0)));
    const Accel accel(scene);
    uint32_t i = 0;
    Hit hit;
    for (auto _ : state) benchmark::DoNotOptimize(accel.intersect(random_ray(i++), hit));
}
BENCHMARK(BM_EmbreeIntersect)->Arg(1)->Arg(1000);

/// 16 rays through one pixel of a 512-pixel-wide view of the floor from (0, 2, 5): the camera
/// rays of one pixel's samples. Group `i` is pixel (i mod 512, i / 512 mod 512).
void pixel_rays(uint32_t i, Ray* rays) {
    const float px = float(i % 512u), py = float((i / 512u) % 512u);
    for (int k = 0; k < 16; ++k) {
        const float x = (px + (float(k % 4) + 0.5f) / 4.0f) / 512.0f - 0.5f;
        const float y = (py + (float(k / 4) + 0.5f) / 4.0f) / 512.0f - 0.5f;
        rays[k].origin = vec3(0.0f, 2.0f, 5.0f);
        rays[k].dir = glm::normalize(vec3(0.73f * x, -0.29f - 0.69f * y, -0.96f + 0.2f * y));
    }
}

/// The 16 camera rays of one pixel, one Embree query each (time per 16 rays).
void BM_PixelRaysOneByOne(benchmark::State& state) {
    const Scene scene = bench_scene(int(state.range(0)));
    const Accel accel(scene);
    uint32_t i = 0;
    Ray rays[16];
    Hit hit;
    for (auto _ : state) {
        pixel_rays(i++, rays);
        for (const Ray& r : rays) benchmark::DoNotOptimize(accel.intersect(r, hit));
    }
}
BENCHMARK(BM_PixelRaysOneByOne)->Arg(1)->Arg(1000);

/// The same 16 rays as one packet query (Accel::intersect_coherent).
void BM_PixelRaysAsPacket(benchmark::State& state) {
    const Scene scene = bench_scene(int(state.range(0)));
    const Accel accel(scene);
    uint32_t i = 0;
    Ray rays[16];
    const uint32_t keys[16] = {};
    Hit hits[16];
    bool found[16];
    for (auto _ : state) {
        pixel_rays(i++, rays);
        accel.intersect_coherent(rays, keys, 16, hits, found);
        benchmark::DoNotOptimize(found);
    }
}
BENCHMARK(BM_PixelRaysAsPacket)->Arg(1)->Arg(1000);

void BM_MakeShadingPoint(benchmark::State& state) {
    const Scene scene = bench_scene(int(state.range(0)));
    const Accel accel(scene);
    std::vector<std::pair<Ray, Hit>> hits;
    for (uint32_t i = 0; hits.size() < 4096; ++i) {
        Hit hit;
        const Ray r = random_ray(i);
        if (accel.intersect(r, hit)) hits.emplace_back(r, hit);
    }
    size_t i = 0;
    for (auto _ : state) {
        ShadingPoint sp;
        const auto& [ray, hit] = hits[i++ & 4095];
        make_shading_point(scene, ray, nullptr, hit, NormalPolicy::Bend, sp);
        benchmark::DoNotOptimize(sp.frame);
    }
}
BENCHMARK(BM_MakeShadingPoint)->Arg(1)->Arg(1000);

void BM_LightSample(benchmark::State& state) {
    const Scene scene = bench_scene(1);
    const LightSet lights(scene);
    uint32_t i = 0;
    for (auto _ : state) {
        PixelSampler s(SamplerKind::Independent, 4, i++, 0, 0, 1);
        LightSample ls;
        benchmark::DoNotOptimize(lights.sample(i & 1, vec3(0.0f), s.get_1d(), s.get_2d(), ls));
    }
}
BENCHMARK(BM_LightSample);

// MikkTSpace tangents of a welded bumpy grid with a mirrored half (tests/common), per mesh.
void BM_MikktspaceTangents(benchmark::State& state) {
    const test::TangentMesh mesh = test::make_large_grid(int(state.range(0)));
    for (auto _ : state) benchmark::DoNotOptimize(mikktspace_tangents(mesh.input()));
    state.counters["triangles"] = double(mesh.triangle_count());
}
BENCHMARK(BM_MikktspaceTangents)->Arg(10000)->Arg(1000000)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace relief

BENCHMARK_MAIN();
