// renderer/util/lookups.h: per-thread counts and sampled times of texture and height lookups,
// for `relief bench` (lookups per path vertex and what they cost). A thread-local increment
// per lookup; one lookup in kTimedEvery is timed with the steady clock (about 20 ns, so less
// than half a nanosecond per lookup) and stands for the kTimedEvery around it. render() adds
// each tile's share to its RenderStats.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>

namespace relief {

struct LookupCounts {
    uint64_t texture = 0;     ///< TextureStore lookups (not the ones a hit repeats)
    uint64_t height = 0;      ///< HeightSource evaluations (eval, height, height_bilinear)
    uint64_t texture_ns = 0;  ///< their estimated time, from the timed ones
    uint64_t height_ns = 0;
};

/// This thread's counts since it started.
inline thread_local LookupCounts t_lookups;

inline constexpr uint64_t kTimedEvery = 64;

/// What two reads of the steady clock in a row measure (the clock's own cost, which a timed
/// lookup's duration includes): the least of a few hundred tries, once per process.
inline int64_t clock_overhead_ns() {
    static const int64_t overhead = [] {
        int64_t least = INT64_MAX;
        for (int i = 0; i < 256; ++i) {
            const auto a = std::chrono::steady_clock::now();
            const auto b = std::chrono::steady_clock::now();
            least = std::min<int64_t>(
                least, std::chrono::duration_cast<std::chrono::nanoseconds>(b - a).count());
        }
        return least;
    }();
    return overhead;
}

/// Runs `lookup` (which returns its value), counting it in `count` and, for one call in
/// kTimedEvery, adding kTimedEvery times its duration (less the clock's own) to `ns`.
template <typename Lookup>
inline auto counted_lookup(uint64_t& count, uint64_t& ns, Lookup&& lookup) {
    if (++count % kTimedEvery != 0) return lookup();
    const int64_t overhead = clock_overhead_ns();
    const auto start = std::chrono::steady_clock::now();
    const auto value = lookup();
    const int64_t elapsed = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                std::chrono::steady_clock::now() - start)
                                .count();
    ns += kTimedEvery * uint64_t(std::max<int64_t>(elapsed - overhead, 0));
    return value;
}

}  // namespace relief
