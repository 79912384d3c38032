// tools/cmd_plugins.cpp: `relief plugins` - every plugin with its parameters.
#include <cstdio>

#include "renderer/shading/plugin_docs.h"
#include "tools/commands.h"

namespace relief::tools {

Runner add_plugins_command(CLI::App& app) {
    auto markdown = std::make_shared<bool>(false);
    CLI::App* cmd =
        app.add_subcommand("plugins", "List every plugin with its parameters, defaults and ranges");
    cmd->add_flag("--markdown", *markdown, "Print the Markdown reference (docs/plugins.md)");
    return [markdown]() {
        const std::string text = *markdown ? plugins_markdown() : plugins_text();
        std::fwrite(text.data(), 1, text.size(), stdout);
        return 0;
    };
}

}  // namespace relief::tools
