// renderer/math/fft.cpp
#include "renderer/math/fft.h"

#include <cmath>
#include <numbers>
#include <utility>

namespace relief {

namespace {

size_t next_power_of_two(size_t n) {
    size_t m = 1;
    while (m < n) m <<= 1;
    return m;
}

bool is_power_of_two(size_t n) { return n && (n & (n - 1)) == 0; }

}  // namespace

Fft::Fft(size_t n) : m_n(n) {
    const double pi = std::numbers::pi;
    // Bluestein needs a cyclic convolution of length >= 2n - 1 without wrap-around.
    m_m = is_power_of_two(n) ? n : next_power_of_two(2 * n - 1);
    m_twiddle.resize(m_m / 2);
    for (size_t k = 0; k < m_m / 2; ++k)
        m_twiddle[k] = std::polar(1.0, -2.0 * pi * double(k) / double(m_m));
    if (m_m == m_n) return;
    // nk = (n^2 + k^2 - (k - n)^2) / 2 turns the transform into a convolution with a chirp.
    // k^2 is reduced modulo 2n first so that the angle keeps its precision for large k.
    m_chirp.resize(n);
    for (size_t k = 0; k < n; ++k) {
        const size_t k2 = (k * k) % (2 * n);
        m_chirp[k] = std::polar(1.0, -pi * double(k2) / double(n));
    }
    m_kernel.assign(m_m, complexd(0.0));
    m_kernel[0] = std::conj(m_chirp[0]);
    for (size_t k = 1; k < n; ++k) m_kernel[k] = m_kernel[m_m - k] = std::conj(m_chirp[k]);
    radix2(m_kernel.data(), false);
}

void Fft::radix2(complexd* a, bool inverse) const {
    const size_t m = m_m;
    for (size_t i = 1, j = 0; i < m; ++i) {  // bit-reversal permutation
        size_t bit = m >> 1;
        for (; j & bit; bit >>= 1) j ^= bit;
        j ^= bit;
        if (i < j) std::swap(a[i], a[j]);
    }
    for (size_t len = 2; len <= m; len <<= 1) {
        const size_t half = len / 2, step = m / len;
        for (size_t i = 0; i < m; i += len)
            for (size_t k = 0; k < half; ++k) {
                const complexd w = inverse ? std::conj(m_twiddle[k * step]) : m_twiddle[k * step];
                const complexd t = a[i + k + half] * w;
                a[i + k + half] = a[i + k] - t;
                a[i + k] += t;
            }
    }
}

void Fft::forward(complexd* data) const {
    if (m_m == m_n) {
        radix2(data, false);
        return;
    }
    std::vector<complexd> a(m_m, complexd(0.0));
    for (size_t k = 0; k < m_n; ++k) a[k] = data[k] * m_chirp[k];
    radix2(a.data(), false);
    for (size_t k = 0; k < m_m; ++k) a[k] *= m_kernel[k];
    radix2(a.data(), true);
    const double inv_m = 1.0 / double(m_m);
    for (size_t k = 0; k < m_n; ++k) data[k] = a[k] * inv_m * m_chirp[k];
}

void Fft::inverse(complexd* data) const {
    // inverse(x) = conj(forward(conj(x))) / N
    for (size_t k = 0; k < m_n; ++k) data[k] = std::conj(data[k]);
    forward(data);
    const double inv_n = 1.0 / double(m_n);
    for (size_t k = 0; k < m_n; ++k) data[k] = std::conj(data[k]) * inv_n;
}

Dct::Dct(size_t n) : m_n(n), m_fft(2 * n), m_shift(n) {
    for (size_t k = 0; k < n; ++k)
        m_shift[k] = std::polar(1.0, -std::numbers::pi * double(k) / double(2 * n));
}

void Dct::forward(double* x, size_t stride) const {
    // The even extension y = (x0 .. x_{N-1}, x_{N-1} .. x0) has Y[k] = 2 exp(i pi k / 2N) C[k].
    std::vector<complexd> y(2 * m_n);
    for (size_t i = 0; i < m_n; ++i) y[i] = y[2 * m_n - 1 - i] = x[i * stride];
    m_fft.forward(y.data());
    for (size_t k = 0; k < m_n; ++k) x[k * stride] = 0.5 * (y[k] * m_shift[k]).real();
}

void Dct::inverse(double* x, size_t stride) const {
    // Rebuild the spectrum of the (real, even) extension and transform back.
    std::vector<complexd> y(2 * m_n, complexd(0.0));
    for (size_t k = 0; k < m_n; ++k) y[k] = 2.0 * x[k * stride] * std::conj(m_shift[k]);
    for (size_t k = 1; k < m_n; ++k) y[2 * m_n - k] = std::conj(y[k]);
    m_fft.inverse(y.data());
    for (size_t i = 0; i < m_n; ++i) x[i * stride] = y[i].real();
}

}  // namespace relief
