// renderer/shading/plugin_docs.h: human-readable plugin reference generated from the schemas.
#pragma once

#include <string>

namespace relief {

/// Plain-text listing for `relief plugins`.
std::string plugins_text();
/// Markdown reference; docs/plugins.md is exactly this (a test keeps them in sync).
std::string plugins_markdown();

}  // namespace relief
