// tests/plugin_libraries/clash.cpp: a plugin library whose plugin is named like a built-in one.
#include "renderer/shading/plugin_sdk.h"

namespace {

using namespace relief;

class Clash final : public DetailPlugin {
  public:
    explicit Clash(const Params&) {}
    static PluginInfo info() {
        PluginInfo info;
        info.name = "normal_map";
        info.kind = PluginKind::Detail;
        info.summary = "Takes a built-in plugin's name";
        return info;
    }
    void apply(ShadingPoint&) const override {}
    const char* mode() const override { return "normal"; }
};

RELIEF_REGISTER_PLUGIN(Clash);

}  // namespace
