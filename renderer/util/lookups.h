// renderer/util/lookups.h: per-thread counts of texture and height lookups, for `relief bench`
// (lookups per path vertex). A thread-local increment per lookup; render() adds each tile's
// share to its RenderStats.
#pragma once

#include <cstdint>

namespace relief {

struct LookupCounts {
    uint64_t texture = 0;  ///< TextureStore::sample calls
    uint64_t height = 0;   ///< HeightSource evaluations (eval, height, height_bilinear)
};

/// This thread's counts since it started.
inline thread_local LookupCounts t_lookups;

}  // namespace relief
