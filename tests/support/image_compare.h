// image_compare: how golden-image tests compare two 8-bit RGBA images: PSNR in dB over R, G and B
// (alpha ignored), the largest absolute channel difference, and the count of pixels whose largest
// channel difference exceeds a threshold; writeDifferenceImage saves a PNG of |a - b| (times a
// gain) beside a failed test's output. Header-only; needs dextwin_render only for the PNG.
#pragma once

#include "dextwin/render/frame_encode.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <span>
#include <string>
#include <vector>

namespace dextwin::test {

struct ImageDifference {
  double mse = 0;               // mean squared error over R, G, B, in (8-bit levels)^2
  double psnr_db = 0;           // 10 log10(255^2 / mse); +infinity for identical images
  int max_abs_diff = 0;         // largest |a - b| of any R, G, B channel, 8-bit levels
  std::size_t pixels_over = 0;  // pixels whose largest R, G, B difference exceeds the threshold
  std::size_t pixels = 0;
};

// Compares two RGBA8 images of `pixels` pixels each (4 bytes a pixel, the same layout); a pixel
// counts in pixels_over when a channel differs by more than `threshold` levels.
inline ImageDifference compareRgb8(std::span<const std::uint8_t> a, std::span<const std::uint8_t> b,
                                   int threshold = 0) {
  assert(a.size() == b.size() && a.size() % 4 == 0);
  ImageDifference d;
  d.pixels = a.size() / 4;
  double sum_sq = 0;
  for (std::size_t p = 0; p < d.pixels; ++p) {
    int pixel_max = 0;
    for (std::size_t c = 0; c < 3; ++c) {
      const int diff = std::abs(int(a[p * 4 + c]) - int(b[p * 4 + c]));
      sum_sq += double(diff) * diff;
      pixel_max = std::max(pixel_max, diff);
    }
    d.max_abs_diff = std::max(d.max_abs_diff, pixel_max);
    d.pixels_over += pixel_max > threshold;
  }
  d.mse = d.pixels == 0 ? 0.0 : sum_sq / (3.0 * double(d.pixels));
  d.psnr_db = d.mse == 0 ? std::numeric_limits<double>::infinity()
                         : 10.0 * std::log10(255.0 * 255.0 / d.mse);
  return d;
}

// The same for two RGBA8 frames; asserts they are both RGBA8 and of one size.
inline ImageDifference compareFrames(const render::Frame& a, const render::Frame& b,
                                     int threshold = 0) {
  assert(a.type == render::PixelType::Rgba8 && b.type == render::PixelType::Rgba8);
  assert(a.width_px == b.width_px && a.height_px == b.height_px);
  return compareRgb8(a.rgba8, b.rgba8, threshold);
}

// Writes min(255, gain * |a - b|) per R, G, B channel (alpha 255) as an 8-bit PNG at `path`, for
// a person to look at when a golden test fails. False when the frames differ in shape or the
// file cannot be written.
inline bool writeDifferenceImage(const render::Frame& a, const render::Frame& b,
                                 const std::string& path, int gain = 8) {
  if (a.type != render::PixelType::Rgba8 || b.type != render::PixelType::Rgba8 ||
      a.width_px != b.width_px || a.height_px != b.height_px || a.rgba8.size() != b.rgba8.size()) {
    return false;
  }
  render::Frame diff = render::Frame::blank(a.width_px, a.height_px, render::PixelType::Rgba8);
  for (std::size_t i = 0; i < diff.rgba8.size(); ++i) {
    const int d = (i % 4 == 3) ? 255 : std::min(255, gain * std::abs(int(a.rgba8[i]) - b.rgba8[i]));
    diff.rgba8[i] = static_cast<std::uint8_t>(d);
  }
  render::EncodeOptions options;
  options.format = render::ImageFormat::Png8;
  const render::Result<std::vector<std::uint8_t>> png = render::encodeImage(diff, options);
  if (!png.ok()) return false;
  std::ofstream file(path, std::ios::binary);
  file.write(reinterpret_cast<const char*>(png->data()), static_cast<std::streamsize>(png->size()));
  return bool(file);
}

}  // namespace dextwin::test
