// tools/cmd_schema.cpp: `relief schema` - the JSON Schema of the scene format, with every plugin
// registered now (built in, and loaded from plugin libraries), for editors.
#include <cstdio>

#include "renderer/scene/scene_schema.h"
#include "tools/commands.h"

namespace relief::tools {

Runner add_schema_command(CLI::App& app) {
    app.add_subcommand("schema",
                       "Print the JSON Schema of scene files (with every plugin, loaded ones "
                       "too): relief schema > relief-scene.schema.json");
    return []() {
        const std::string text = scene_json_schema().dump(1) + "\n";
        std::fwrite(text.data(), 1, text.size(), stdout);
        return 0;
    };
}

}  // namespace relief::tools
