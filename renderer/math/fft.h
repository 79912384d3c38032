// renderer/math/fft.h: discrete Fourier and cosine transforms of any length, for the Poisson
// solves of normal-to-height integration. Radix-2 Cooley-Tukey for powers of two, Bluestein's
// chirp z-transform (Bluestein 1970, "A linear filtering approach to the computation of the
// discrete Fourier transform") for every other length. Double precision throughout.
#pragma once

#include <complex>
#include <cstddef>
#include <vector>

namespace relief {

using complexd = std::complex<double>;

/// A transform plan for one length n >= 1 (twiddles and chirps precomputed). Const methods
/// are thread-safe: each call uses its own scratch memory.
class Fft {
  public:
    explicit Fft(size_t n);
    size_t size() const { return m_n; }
    /// X[k] = sum_n x[n] exp(-2 pi i k n / N), in place.
    void forward(complexd* data) const;
    /// x[n] = (1 / N) sum_k X[k] exp(+2 pi i k n / N), in place.
    void inverse(complexd* data) const;

  private:
    size_t m_n = 0;
    size_t m_m = 0;                   ///< power-of-two length of the radix-2 transforms
    std::vector<complexd> m_twiddle;  ///< exp(-2 pi i k / m), k < m / 2
    std::vector<complexd> m_chirp;    ///< Bluestein: exp(-i pi k^2 / n), k < n
    std::vector<complexd> m_kernel;   ///< Bluestein: transform of the conjugate chirp
    void radix2(complexd* data, bool inverse) const;
};

/// DCT-II and its inverse of one length n, through an Fft of length 2n on the even extension.
/// C[k] = sum_n x[n] cos(pi k (2n + 1) / (2N)); the inverse returns x from C.
class Dct {
  public:
    explicit Dct(size_t n);
    size_t size() const { return m_n; }
    /// In place; `stride` steps between the elements of the sequence.
    void forward(double* data, size_t stride = 1) const;
    void inverse(double* data, size_t stride = 1) const;

  private:
    size_t m_n;
    Fft m_fft;
    std::vector<complexd> m_shift;  ///< exp(-i pi k / (2N)), k < N
};

}  // namespace relief
