#include "fft.h"

#include <algorithm>
#include <bit>
#include <cassert>
#include <numbers>

namespace dextwin::sim {

void fft(std::vector<std::complex<double>>& a) {
  const std::size_t n = a.size();
  if (n <= 1) return;
  assert(std::has_single_bit(n));
  for (std::size_t i = 1, j = 0; i < n; ++i) {
    std::size_t bit = n >> 1;
    for (; (j & bit) != 0; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(a[i], a[j]);
  }
  // twiddle[h + j] = e^{-pi i j / h} for the stage of butterflies h apart, j < h, so that each
  // stage reads its factors in order; the smaller stages take every other factor of the next.
  std::vector<std::complex<double>> twiddle(std::max<std::size_t>(n, 2));
  const std::size_t top = n / 2;
  for (std::size_t j = 0; j < top; ++j) {
    twiddle[top + j] =
        std::polar(1.0, -std::numbers::pi * static_cast<double>(j) / static_cast<double>(top));
  }
  for (std::size_t h = top / 2; h >= 1; h /= 2) {
    for (std::size_t j = 0; j < h; ++j) twiddle[h + j] = twiddle[2 * h + 2 * j];
  }
  for (std::size_t h = 1; h < n; h <<= 1) {
    const std::complex<double>* t = twiddle.data() + h;
    for (std::size_t start = 0; start < n; start += 2 * h) {
      std::complex<double>* lo = a.data() + start;
      std::complex<double>* hi = lo + h;
      for (std::size_t j = 0; j < h; ++j) {
        const double xr = hi[j].real(), xi = hi[j].imag();
        const double tr = t[j].real(), ti = t[j].imag();
        const double vr = xr * tr - xi * ti, vi = xr * ti + xi * tr;
        const double ur = lo[j].real(), ui = lo[j].imag();
        lo[j] = {ur + vr, ui + vi};
        hi[j] = {ur - vr, ui - vi};
      }
    }
  }
}

}  // namespace dextwin::sim
