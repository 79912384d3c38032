// renderer/math/sampler.h: deterministic per-pixel sample generation.
//
// Every sample value is a pure function of (seed, pixel, sample index, dimension), so images
// are bit-identical whatever the thread count or tile order. Two generators:
//  - "independent": hashed uniform random numbers;
//  - "sobol" (default): a padded 2D low-discrepancy sequence. Each dimension pair draws the
//    first two dimensions of Sobol' (van der Corput and Sobol' dimension 2, a (0,2)-sequence)
//    with Owen scrambling by hashing (Laine and Karras 2011; Burley, "Practical Hash-based
//    Owen Scrambling", JCGT 9(4), 2020) and a per-pair shuffled sample index.
#pragma once

#include "renderer/math/math.h"

namespace relief {

/// 32-bit integer hash (Wang-style "lowbias32", Chris Wellons' hash prospector).
inline uint32_t hash_u32(uint32_t x) {
    x ^= x >> 16;
    x *= 0x7feb352dU;
    x ^= x >> 15;
    x *= 0x846ca68bU;
    x ^= x >> 16;
    return x;
}
inline uint32_t hash_combine(uint32_t a, uint32_t b) {
    return hash_u32(a ^ (hash_u32(b) + 0x9e3779b9U));
}
inline float u32_to_unit_float(uint32_t v) {
    return std::min(float(v >> 8) * 0x1p-24f, 0x1.fffffep-1f);
}

inline uint32_t reverse_bits(uint32_t v) {
    v = ((v >> 1) & 0x55555555U) | ((v & 0x55555555U) << 1);
    v = ((v >> 2) & 0x33333333U) | ((v & 0x33333333U) << 2);
    v = ((v >> 4) & 0x0F0F0F0FU) | ((v & 0x0F0F0F0FU) << 4);
    return __builtin_bswap32(v);  // the byte order, in one instruction
}

/// Sobol' dimension 2 (the one after van der Corput) in reversed bit order, the order the
/// sampler scrambles in: direction numbers v_1 = 1, v_j = v_{j-1} ^ v_{j-1} << 1 (the bit
/// reversal of the usual 1 << 31, v ^ v >> 1).
/// `mask` bounds the index (index & ~mask == 0): the loop runs over its bits, as many for every
/// sample of a render, so that the loop's end is predicted; stopping at the index's highest set
/// bit instead would mispredict, the scrambled indices being random.
inline uint32_t sobol_dim2_reversed(uint32_t index, uint32_t mask = 0xFFFFFFFFU) {
    uint32_t v = 1U, r = 0;
    // Branch-free over the bits, for the same reason.
    for (; mask; mask >>= 1, index >>= 1, v ^= v << 1) r ^= v & (0U - (index & 1U));
    return r;
}

/// Nested uniform scrambling of a reversed-bit value (Laine-Karras permutation).
inline uint32_t laine_karras_permutation(uint32_t x, uint32_t seed) {
    x += seed;
    x ^= x * 0x6c50b47cU;
    x ^= x * 0xb82f1e52U;
    x ^= x * 0xc7afe638U;
    x ^= x * 0x8d22f6e6U;
    return x;
}

enum class SamplerKind { Sobol, Independent };

/// The sample stream of one pixel sample. Cheap to construct; no allocation.
class PixelSampler {
  public:
    PixelSampler() = default;
    /// Sample `index` of `count` samples of pixel (px, py).
    PixelSampler(SamplerKind kind, uint32_t seed, uint32_t px, uint32_t py, uint32_t index,
                 uint32_t count)
        : PixelSampler(kind, pixel_key(seed, px, py), index, count) {}
    /// The same from the pixel's pixel_key(), computed once for all of its samples.
    PixelSampler(SamplerKind kind, uint32_t pixel_key, uint32_t index, uint32_t count)
        : m_kind(kind),
          m_key(pixel_key),
          m_index_reversed(reverse_bits(index)),
          m_index_mask(index_mask(count)),
          m_sample_key(hash_combine(m_key, index)) {}
    static uint32_t pixel_key(uint32_t seed, uint32_t px, uint32_t py) {
        return hash_combine(hash_combine(seed, px), py);
    }

    float get_1d() {
        const uint32_t d = m_dimension++;
        return u32_to_unit_float(hash_u32(m_sample_key ^ (d * 0x68bc21ebU + 0x2f0f3a4bU)));
    }

    /// The next two dimensions. start_batch draws the first pair for a packet at once.
    vec2 get_2d() {
        const uint32_t d = m_dimension;
        m_dimension += 2;
        if (m_kind == SamplerKind::Independent) {
            const glm::uvec2 h = independent_bits(m_sample_key, d);
            return vec2(u32_to_unit_float(h.x), u32_to_unit_float(h.y));
        }
        const PairSeeds seeds = pair_seeds(m_key, d);
        // Shuffle the index per dimension pair so that pairs are independent (padding; Burley
        // 2020): a nested uniform scramble of the index read as a base-2 fraction, i.e. the
        // permutation applied to the bit-reversed index (reversed once, when the sampler is
        // made) and reversed back. Output bit i then depends on index bits i..31, so the low k
        // bits are a permutation of the index's low k bits: the pixel's 2^k samples map onto
        // the sequence's first 2^k points (the higher bits would only pick another aligned
        // block, a digital shift the Owen scrambles below absorb), each pair is a (0, k, 2)-net,
        // and the Sobol' loop below runs over k bits only. (The permutation on the index itself
        // would be the other way round: its bit 0 is index bit 0 plus a seed bit, which would
        // give every pair the same lowest shuffled bit up to a flip, the same van der Corput
        // half for the same samples.)
        const uint32_t shuffled =
            reverse_bits(laine_karras_permutation(m_index_reversed, seeds.pair)) & m_index_mask;
        // Both coordinates are made and Owen-scrambled in reversed bit order (there the
        // permutation is a nested uniform scramble) and reversed once at the end: van der
        // Corput reversed is the index itself, Sobol' dimension 2 reversed has reversed
        // direction numbers.
        const uint32_t x = reverse_bits(laine_karras_permutation(shuffled, seeds.x));
        const uint32_t y = reverse_bits(
            laine_karras_permutation(sobol_dim2_reversed(shuffled, m_index_mask), seeds.y));
        return vec2(u32_to_unit_float(x), u32_to_unit_float(y));
    }

    /// The most samples start_batch starts in one call: a packet's worth.
    static constexpr int kBatch = 16;

    /// Starts samples first, ..., first + count - 1 (0 <= count <= kBatch) of the pixel with
    /// key `pixel_key` and draws each one's first 2D value: the same samplers and values, bit
    /// for bit, as constructing each and calling get_2d() once. Writes out[0, count) and
    /// u[0, count). Lane by lane in loops of a fixed width, which the compiler turns into
    /// vector code: 16 samples cost about 110 ns against 174 ns one by one (GCC 12, AVX-512).
    /// Its values are lane_bits', which the CameraSamples test holds to get_2d's.
    static void start_batch(SamplerKind kind, uint32_t pixel_key, uint32_t first, int count,
                            uint32_t spp, PixelSampler* out, vec2* u) {
        constexpr int W = kBatch;
        uint32_t index[W], reversed[W], sample_key[W], bx[W], by[W];
        for (int i = 0; i < W; ++i) {
            index[i] = first + uint32_t(i);
            reversed[i] = reverse_bits(index[i]);
            sample_key[i] = hash_combine(pixel_key, index[i]);
        }
        const uint32_t mask = index_mask(spp);
        // get_2d's dimension pair: the first one.
        lane_bits(kind, pixel_key, mask, 0, reversed, sample_key, bx, by);
        for (int i = 0; i < count && i < W; ++i) {
            PixelSampler& s = out[i];
            s.m_kind = kind;
            s.m_key = pixel_key;
            s.m_index_reversed = reversed[i];
            s.m_index_mask = mask;
            s.m_sample_key = sample_key[i];
            s.m_dimension = 2;
            u[i] = vec2(u32_to_unit_float(bx[i]), u32_to_unit_float(by[i]));
        }
    }

    /// get_2d's values at the live lanes of a packet (lanes [0, count), count <= kBatch) after
    /// they have drawn or skipped `ahead` dimensions, without moving the samplers: the same
    /// values, bit for bit, computed for all lanes at once in loops of a fixed width (vector
    /// code), the dimension pair's seeds once. The live samplers must be samples of one pixel,
    /// started together (start_batch) and standing at the same dimension, as a packet's paths
    /// are from vertex to vertex; `first_live` is one of them. Writes ux and uy at every lane
    /// (at a lane that is not live, some value).
    static void peek_2d_lanes(const PixelSampler* s, int count, int first_live, uint32_t ahead,
                              float* ux, float* uy) {
        constexpr int W = kBatch;
        const PixelSampler& ref = s[first_live];
        uint32_t reversed[W], sample_key[W], bx[W], by[W];
        for (int i = 0; i < W; ++i) {
            const PixelSampler& si = s[i < count ? i : first_live];
            reversed[i] = si.m_index_reversed;
            sample_key[i] = si.m_sample_key;
        }
        lane_bits(ref.m_kind, ref.m_key, ref.m_index_mask, ref.m_dimension + ahead, reversed,
                  sample_key, bx, by);
        for (int i = 0; i < W; ++i) {
            ux[i] = u32_to_unit_float(bx[i]);
            uy[i] = u32_to_unit_float(by[i]);
        }
    }

    /// Passes over `n` dimensions without computing them (a value the caller would not use):
    /// the dimensions after them stay where they were, and with them the image.
    void skip(uint32_t n) { m_dimension += n; }

    uint32_t key() const { return m_sample_key; }

  private:
    /// get_2d's two values as 32-bit words for kBatch samples of one pixel at dimension d
    /// (`reversed`: the samples' bit-reversed indices, `sample_key` their keys): its hashes
    /// and seeds lane by lane, the seeds once, its Sobol' loop over index bits turned inside
    /// out (bit by bit over all lanes: the mask bounds every shuffled index).
    static void lane_bits(SamplerKind kind, uint32_t pixel_key, uint32_t mask, uint32_t d,
                          const uint32_t* __restrict reversed,
                          const uint32_t* __restrict sample_key, uint32_t* __restrict bx,
                          uint32_t* __restrict by) {
        constexpr int W = kBatch;
        if (kind == SamplerKind::Independent) {
            for (int i = 0; i < W; ++i) {
                const glm::uvec2 h = independent_bits(sample_key[i], d);
                bx[i] = h.x;
                by[i] = h.y;
            }
            return;
        }
        const PairSeeds seeds = pair_seeds(pixel_key, d);
        uint32_t shuffled[W], sobol[W];
        for (int i = 0; i < W; ++i) {
            shuffled[i] = reverse_bits(laine_karras_permutation(reversed[i], seeds.pair)) & mask;
            sobol[i] = 0;
        }
        uint32_t v = 1U;
        for (int bit = 0; bit < 32 && (mask >> bit) != 0; ++bit, v ^= v << 1)
            for (int i = 0; i < W; ++i) sobol[i] ^= v & (0U - ((shuffled[i] >> bit) & 1U));
        for (int i = 0; i < W; ++i) {
            bx[i] = reverse_bits(laine_karras_permutation(shuffled[i], seeds.x));
            by[i] = reverse_bits(laine_karras_permutation(sobol[i], seeds.y));
        }
    }

    /// The independent sampler's two values at dimension pair d, as 32-bit hashes.
    static glm::uvec2 independent_bits(uint32_t sample_key, uint32_t d) {
        const uint32_t h = hash_u32(sample_key ^ (d * 0x02e5be93U + 7));
        return {h, hash_u32(h ^ 0xa511e9b3U)};
    }

    /// The Sobol' sampler's seeds for dimension pair d of a pixel: the index shuffle's and the
    /// two coordinates' scrambles.
    struct PairSeeds {
        uint32_t pair, x, y;
    };
    static PairSeeds pair_seeds(uint32_t pixel_key, uint32_t d) {
        const uint32_t pair = hash_u32(pixel_key ^ (d * 0x9e3779b9U + 0x632be5abU));
        const uint32_t x = hash_u32(pair ^ 0x5bd1e995U);
        return {pair, x, x * 0x2c1b3c6dU + 0x297a2d39U};
    }

    /// 2^k - 1 for the smallest 2^k >= count (0 for one sample).
    static uint32_t index_mask(uint32_t count) {
        return count <= 1 ? 0U : 0xFFFFFFFFU >> __builtin_clz(count - 1);
    }

    SamplerKind m_kind = SamplerKind::Sobol;
    uint32_t m_key = 0;
    uint32_t m_index_reversed = 0;  ///< the sample index, bit-reversed once for get_2d's shuffle
    uint32_t m_index_mask = 0;
    uint32_t m_sample_key = 0;  ///< hash of (pixel, index): the seed of 1D and independent values
    uint32_t m_dimension = 0;
};

}  // namespace relief
