// renderer/film/film_parts.h: the parts of one image rendered apart - bands of rows
// (`relief render --tile I/N`) and ranges of samples (`--spp-range A:B`) - and their merge
// into the image one process renders, pixel value for pixel value.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "renderer/film/film.h"

namespace relief {

/// Writes a film that keeps its sums (a part of the samples) as an EXR of those exact sums:
/// the unsigned 32-bit channels `samples` and `hits`, and four words per film channel,
/// `sums.<channel>.0` (lowest) to `.3`, of its 128-bit fixed-point sum. The header holds
/// `metadata` (with relief:samples "A:B" and relief:half) and the camera's matrices; the data
/// window is the film's rows. Through a temporary file and a rename.
void write_sample_part(const Film& film, const std::string& path,
                       const std::map<std::string, std::string>& metadata,
                       const ExrCameraMatrices* camera);

/// What merge_parts did.
struct MergeSummary {
    size_t parts = 0;
    int width = 0, height = 0;
    double render_seconds = 0.0;  ///< the parts' relief:render_seconds, summed
};

/// Merges the parts into `out` (an EXR, through a temporary file): bands of rows are copied,
/// the sample parts of one band are summed exactly and resolved, and the result is written
/// band by band, holding at most about 256 MB of sums at a time. The pixel values, the
/// channels' pixel types and the header's relief:* attributes are those of one render of the
/// whole image (in memory: see exr_float_channels). Throws InputError naming the file for a
/// file that is not a part, parts of different renders (their relief:* attributes differ), a
/// part given twice or overlapping another, and rows or samples no part covers.
MergeSummary merge_parts(const std::vector<std::string>& files, const std::string& out);

}  // namespace relief
