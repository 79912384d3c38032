// renderer/bake/bake_parts.h: the bands of a bake split across processes (`relief bake --tile
// I/N`), written before dilation, and their merge into the BakeResult one process traces.
#pragma once

#include <string>

#include "renderer/bake/bake.h"

namespace relief {

/// The file of band `index` of `count` in the output folder `dir`.
std::string bake_part_path(const std::string& dir, int index, int count);

/// Writes the traced, unfinished band (BakeOptions::finish off) as a float EXR of its rows:
/// the channels of every map before dilation, with its counts and the bake's `key` (what
/// makes the bake: its inputs and options) in the header. Temporary file and rename.
void write_bake_part(const BakeResult& band, int index, int count, const std::string& key,
                     const std::string& path);

/// Reads bands 0 to count-1 of the bake of `key` from `dir` into one result, unfinished
/// (finish_bake is the caller's): exactly what one process traces. Throws InputError naming
/// the missing bands (all of them), or a band of another bake (its key differs) or size.
BakeResult read_bake_parts(const std::string& dir, int count, int size, const std::string& key);

}  // namespace relief
