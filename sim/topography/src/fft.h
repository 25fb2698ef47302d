// Fft: the discrete Fourier transform of a power-of-two number of complex samples (iterative
// radix-2, decimation in time), e^{-2 pi i k n / N}.
#pragma once

#include <complex>
#include <vector>

namespace dextwin::sim {

// In place; a.size() must be a power of two (1 included).
void fft(std::vector<std::complex<double>>& a);

}  // namespace dextwin::sim
