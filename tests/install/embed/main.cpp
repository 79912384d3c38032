// tests/install/embed/main.cpp: Relief linked into another program through the installed
// package. Loads a scene, renders it and prints the mean of the beauty image and the built-in
// plugins the registry holds (the archive of built-in plugins is linked whole, so they
// registered themselves).
#include <cstdio>

#include "renderer/accel/accel.h"
#include "renderer/integrators/render.h"
#include "renderer/scene/load.h"
#include "renderer/shading/plugin.h"

int main(int argc, char** argv) {
    if (argc < 2) return 2;
    for (const auto& info : relief::PluginRegistry::instance().list())
        std::printf("plugin %s\n", info.name.c_str());
    relief::Scene scene = relief::load_scene(argv[1]);
    scene.settings.width = 16;
    scene.settings.height = 12;
    scene.settings.spp = 2;
    relief::Accel accel(scene);
    relief::RenderStats stats;
    const relief::Film film = relief::render(scene, accel, scene.settings, {}, stats);
    double sum = 0.0;
    for (int y = 0; y < film.height(); ++y)
        for (int x = 0; x < film.width(); ++x) sum += film.at(x, y, 1);  // beauty's green
    std::printf("mean %.6f\n", sum / double(film.width() * film.height()));
    return 0;
}
