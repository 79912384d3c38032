// renderer/compare/report.h: the self-contained HTML report of a comparison (no network, no
// external files: images are embedded, plots are inline SVG, the viewer is a few lines of
// script).
#pragma once

#include <string>

namespace relief {

struct CompareResult;

/// Writes report.html for a finished comparison (images are read from its output folder).
/// Written to a temporary file and renamed.
void write_report(const CompareResult& result, const std::string& path);

/// Standard base64 (RFC 4648, with padding) of bytes, for data: URIs.
std::string base64_encode(const std::string& bytes);

}  // namespace relief
