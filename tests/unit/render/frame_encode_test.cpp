// frame_encode: round trips through every format against exact (or stated) answers, the
// display-referred quantisation, option and data errors; and image_compare.h on exact cases.
// No GL: encoding runs on the CPU.
#include "dextwin/render/frame_encode.h"

#include "image_compare.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

namespace dextwin::render {
namespace {

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// Every channel different and no symmetry: a wrong row order, channel order or stride shows.
Frame patternRgba8(int w, int h) {
  Frame f = Frame::blank(w, h, PixelType::Rgba8);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = &f.rgba8[(static_cast<std::size_t>(y) * w + x) * 4];
      p[0] = static_cast<std::uint8_t>(x * 7 + y);
      p[1] = static_cast<std::uint8_t>(y * 11 + 3);
      p[2] = static_cast<std::uint8_t>((x * y) ^ 0x5a);
      p[3] = static_cast<std::uint8_t>(x * 13 + y * 5);  // includes 0 with colour: unassociated
    }
  }
  return f;
}

// A smooth image (gradients and a low-frequency wave), what JPEG is made for.
Frame smoothRgba8(int w, int h) {
  Frame f = Frame::blank(w, h, PixelType::Rgba8);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const double u = double(x) / w;
      const double v = double(y) / h;
      std::uint8_t* p = &f.rgba8[(static_cast<std::size_t>(y) * w + x) * 4];
      p[0] = static_cast<std::uint8_t>(std::lround(40 + 180 * u));
      p[1] = static_cast<std::uint8_t>(std::lround(128 + 90 * std::sin(6.0 * u + 4.0 * v)));
      p[2] = static_cast<std::uint8_t>(std::lround(200 - 150 * v));
      p[3] = 255;
    }
  }
  return f;
}

std::vector<std::uint8_t> encodeOk(const Frame& f, const EncodeOptions& o) {
  Result<std::vector<std::uint8_t>> bytes = encodeImage(f, o);
  EXPECT_TRUE(bytes.ok()) << bytes.error().message;
  return bytes.ok() ? std::move(bytes).value() : std::vector<std::uint8_t>{};
}

Frame decodeOk(const std::vector<std::uint8_t>& bytes) {
  Result<Frame> f = decodeImage(bytes);
  EXPECT_TRUE(f.ok()) << f.error().message;
  return f.ok() ? std::move(f).value() : Frame{};
}

TEST(FrameEncode, NamesFormatsAndMimeTypes) {
  EXPECT_EQ(*formatFromName("jpeg"), ImageFormat::Jpeg);
  EXPECT_EQ(*formatFromName("JPG"), ImageFormat::Jpeg);
  EXPECT_EQ(*formatFromName("png"), ImageFormat::Png8);
  EXPECT_EQ(*formatFromName("png8"), ImageFormat::Png8);
  EXPECT_EQ(*formatFromName("Png16"), ImageFormat::Png16);
  EXPECT_EQ(*formatFromName("exr"), ImageFormat::Exr);
  for (ImageFormat f : {ImageFormat::Jpeg, ImageFormat::Png8, ImageFormat::Png16, ImageFormat::Exr})
    EXPECT_EQ(*formatFromName(formatName(f)), f);
  Result<ImageFormat> bad = formatFromName("tiff");
  ASSERT_FALSE(bad.ok());
  EXPECT_TRUE(contains(bad.error().message, "\"tiff\"")) << bad.error().message;
  EXPECT_STREQ(mimeType(ImageFormat::Jpeg), "image/jpeg");
  EXPECT_STREQ(mimeType(ImageFormat::Png16), "image/png");
  EXPECT_STREQ(mimeType(ImageFormat::Exr), "image/x-exr");
}

TEST(FrameEncode, Png8RoundTripIsBitExactWithAlpha) {
  const Frame frame = patternRgba8(37, 23);
  for (int level : {0, 1, 9}) {
    EncodeOptions o;
    o.format = ImageFormat::Png8;
    o.png_compression = level;
    const std::vector<std::uint8_t> png = encodeOk(frame, o);
    EXPECT_EQ(*sniffFormat(png), ImageFormat::Png8);
    const Frame back = decodeOk(png);
    ASSERT_EQ(back.type, PixelType::Rgba8);
    ASSERT_EQ(back.width_px, 37);
    ASSERT_EQ(back.height_px, 23);
    EXPECT_EQ(back.rgba8, frame.rgba8) << "level " << level;
  }
}

TEST(FrameEncode, Png16RoundTripIsBitExact) {
  // Float values c / 65535 for c spread over the whole 16-bit range.
  Frame frame = Frame::blank(61, 17, PixelType::RgbaFloat);
  std::vector<std::uint16_t> codes(frame.channelCount());
  for (std::size_t i = 0; i < codes.size(); ++i) {
    codes[i] = static_cast<std::uint16_t>((i * 40503u + 7u) % 65536u);
    frame.rgba_float[i] = static_cast<float>(codes[i]) / 65535.0f;
  }
  EncodeOptions o;
  o.format = ImageFormat::Png16;
  const std::vector<std::uint8_t> png = encodeOk(frame, o);
  EXPECT_EQ(*sniffFormat(png), ImageFormat::Png16);
  const Frame back = decodeOk(png);
  ASSERT_EQ(back.type, PixelType::RgbaFloat);
  ASSERT_EQ(back.rgba_float.size(), frame.rgba_float.size());
  std::size_t wrong = 0;
  for (std::size_t i = 0; i < codes.size(); ++i) {
    wrong += back.rgba_float[i] != frame.rgba_float[i] ||
             std::lround(back.rgba_float[i] * 65535.0f) != codes[i];
  }
  EXPECT_EQ(wrong, 0u);

  // An 8-bit frame goes to 16 bits as c * 257: exactly c / 255 back.
  const Frame eight = patternRgba8(9, 5);
  const Frame back8 = decodeOk(encodeOk(eight, o));
  ASSERT_EQ(back8.rgba_float.size(), eight.rgba8.size());
  wrong = 0;
  for (std::size_t i = 0; i < eight.rgba8.size(); ++i)
    wrong += std::lround(back8.rgba_float[i] * 65535.0f) != eight.rgba8[i] * 257;
  EXPECT_EQ(wrong, 0u);
}

TEST(FrameEncode, ExrFloatIsExactAndHalfWithinHalfPrecision) {
  Frame frame = Frame::blank(19, 11, PixelType::RgbaFloat);
  for (std::size_t i = 0; i < frame.rgba_float.size(); ++i) {
    // Beyond [0, 1], negative, and small: EXR keeps scene values as they are.
    frame.rgba_float[i] = static_cast<float>(std::sin(double(i) * 0.37) * 40.0 + 0.001 * double(i));
  }
  for (ExrCompression c : {ExrCompression::None, ExrCompression::Rle, ExrCompression::Zips,
                           ExrCompression::Zip, ExrCompression::Piz}) {
    EncodeOptions o;
    o.format = ImageFormat::Exr;
    o.exr_pixel = ExrPixel::Float;
    o.exr_compression = c;
    const std::vector<std::uint8_t> exr = encodeOk(frame, o);
    EXPECT_EQ(*sniffFormat(exr), ImageFormat::Exr);
    const Frame back = decodeOk(exr);
    ASSERT_EQ(back.type, PixelType::RgbaFloat);
    EXPECT_EQ(back.rgba_float, frame.rgba_float) << "compression " << static_cast<int>(c);
  }
  // Half: 11 significant bits, round to nearest, so a relative error of at most 2^-11 for
  // values in the normal range (all here above 6.1e-5 in magnitude, but not the smallest).
  EncodeOptions o;
  o.format = ImageFormat::Exr;
  o.exr_pixel = ExrPixel::Half;
  const Frame back = decodeOk(encodeOk(frame, o));
  ASSERT_EQ(back.rgba_float.size(), frame.rgba_float.size());
  double worst = 0;
  for (std::size_t i = 0; i < frame.rgba_float.size(); ++i) {
    const double v = frame.rgba_float[i];
    if (std::abs(v) < 6.2e-5) continue;  // subnormal halves: absolute error instead
    worst = std::max(worst, std::abs(back.rgba_float[i] - v) / std::abs(v));
  }
  EXPECT_LE(worst, std::ldexp(1.0, -11));
  std::printf("EXR half: worst relative error %.3g (bound %.3g)\n", worst, std::ldexp(1.0, -11));
  // Values a half holds exactly come back exactly.
  Frame exact = Frame::blank(2, 1, PixelType::RgbaFloat);
  exact.rgba_float = {0.25f, 1.5f, -2.0f, 1.0f, 1024.0f, 0.0f, -0.125f, 0.5f};
  EXPECT_EQ(decodeOk(encodeOk(exact, o)).rgba_float, exact.rgba_float);
}

TEST(FrameEncode, JpegOfASmoothImageMeetsPsnrAndQualityChangesSize) {
  const Frame frame = smoothRgba8(160, 120);
  std::size_t size_q50 = 0;
  std::size_t size_q90 = 0;
  double psnr_q90 = 0;
  for (int q : {50, 90}) {
    EncodeOptions o;
    o.format = ImageFormat::Jpeg;
    o.jpeg_quality = q;
    const std::vector<std::uint8_t> jpg = encodeOk(frame, o);
    EXPECT_EQ(*sniffFormat(jpg), ImageFormat::Jpeg);
    const Frame back = decodeOk(jpg);
    ASSERT_EQ(back.type, PixelType::Rgba8);
    ASSERT_EQ(back.width_px, 160);
    ASSERT_EQ(back.height_px, 120);
    std::size_t alpha_wrong = 0;
    for (std::size_t i = 3; i < back.rgba8.size(); i += 4) alpha_wrong += back.rgba8[i] != 255;
    EXPECT_EQ(alpha_wrong, 0u);  // JPEG drops alpha; it decodes as opaque
    const test::ImageDifference d = test::compareFrames(frame, back);
    std::printf("JPEG q%d: %zu bytes, PSNR %.2f dB, max diff %d\n", q, jpg.size(), d.psnr_db,
                d.max_abs_diff);
    (q == 50 ? size_q50 : size_q90) = jpg.size();
    if (q == 90) psnr_q90 = d.psnr_db;
  }
  EXPECT_GT(psnr_q90, 35.0);
  EXPECT_LT(size_q50, size_q90);
}

TEST(FrameEncode, FloatFramesQuantiseAsDisplayReferred) {
  Frame frame = Frame::blank(2, 1, PixelType::RgbaFloat);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  frame.rgba_float = {-0.5f, nan, 0.5f, 2.0f, 0.2f, 1.0f, 0.0f, 0.999f};
  EncodeOptions o;
  o.format = ImageFormat::Png8;
  const Frame back = decodeOk(encodeOk(frame, o));
  ASSERT_EQ(back.type, PixelType::Rgba8);
  // round(clamp(v) * 255): 0.5 -> 127.5 -> 128, 0.2 -> 51, 0.999 -> 254.745 -> 255; NaN -> 0.
  const std::vector<std::uint8_t> expected = {0, 0, 128, 255, 51, 255, 0, 255};
  EXPECT_EQ(back.rgba8, expected);
  // 8-bit frames to EXR are c / 255.
  const Frame eight = patternRgba8(3, 2);
  o.format = ImageFormat::Exr;
  o.exr_pixel = ExrPixel::Float;
  const Frame exr = decodeOk(encodeOk(eight, o));
  ASSERT_EQ(exr.rgba_float.size(), eight.rgba8.size());
  for (std::size_t i = 0; i < eight.rgba8.size(); ++i)
    EXPECT_EQ(exr.rgba_float[i], static_cast<float>(eight.rgba8[i]) / 255.0f);
}

TEST(FrameEncode, EncodingIntoAVectorReusesItsStorage) {
  const Frame frame = smoothRgba8(64, 48);
  EncodeOptions o;
  o.format = ImageFormat::Jpeg;
  std::vector<std::uint8_t> out;
  ASSERT_TRUE(encodeImage(frame, o, out).ok());
  const std::vector<std::uint8_t> first = out;
  const std::uint8_t* storage = out.data();
  ASSERT_TRUE(encodeImage(frame, o, out).ok());
  EXPECT_EQ(out, first);  // deterministic
  EXPECT_EQ(out.data(), storage);
}

TEST(FrameEncode, BadOptionsAndFramesNameTheFieldAndValue) {
  const Frame frame = patternRgba8(4, 4);
  const auto message = [&](const Frame& f, const EncodeOptions& o) {
    Result<std::vector<std::uint8_t>> r = encodeImage(f, o);
    return r.ok() ? std::string("(ok)") : r.error().message;
  };
  EncodeOptions o;
  o.jpeg_quality = 0;
  EXPECT_EQ(message(frame, o), "jpeg_quality 0 is outside 1..100");
  o.jpeg_quality = 101;
  EXPECT_EQ(message(frame, o), "jpeg_quality 101 is outside 1..100");
  o = {};
  o.format = ImageFormat::Png16;
  o.png_compression = 10;
  EXPECT_EQ(message(frame, o), "png_compression 10 is outside 0..9");
  o.png_compression = -1;
  EXPECT_EQ(message(frame, o), "png_compression -1 is outside 0..9");

  Frame short_frame = frame;
  short_frame.rgba8.pop_back();
  EXPECT_TRUE(contains(message(short_frame, {}), "rgba8 holds 63 values"))
      << message(short_frame, {});
  Frame wrong_type = frame;
  wrong_type.type = PixelType::RgbaFloat;
  EXPECT_TRUE(contains(message(wrong_type, {}), "rgba_float holds 0 values"));
  Frame empty;
  EXPECT_TRUE(contains(message(empty, {}), "width_px 0")) << message(empty, {});
}

TEST(FrameEncode, GarbageAndTruncatedBytesGiveErrors) {
  const auto error = [](std::span<const std::uint8_t> bytes) {
    Result<Frame> r = decodeImage(bytes);
    return r.ok() ? std::string("(ok)") : r.error().message;
  };
  EXPECT_TRUE(contains(error({}), "0 bytes are no JPEG, PNG or OpenEXR image")) << error({});
  const std::vector<std::uint8_t> text = {'h', 'e', 'l', 'l', 'o', ' ', 'w', 'o', 'r', 'l', 'd'};
  EXPECT_TRUE(contains(error(text), "11 bytes starting 68 65 6c 6c 6f 20 77 6f")) << error(text);

  const Frame frame = patternRgba8(40, 30);
  for (ImageFormat f :
       {ImageFormat::Png8, ImageFormat::Png16, ImageFormat::Exr, ImageFormat::Jpeg}) {
    EncodeOptions o;
    o.format = f;
    const std::vector<std::uint8_t> good = encodeOk(frame, o);
    // The signature and a little more: recognised, but no image to read.
    const std::vector<std::uint8_t> header(good.begin(), good.begin() + 20);
    const bool png = f == ImageFormat::Png8 || f == ImageFormat::Png16;
    EXPECT_TRUE(contains(error(header), png ? "truncated png: " : "decoding 20 bytes"))
        << formatName(f) << ": " << error(header);
    if (f != ImageFormat::Jpeg) {  // libjpeg fills a cut-off scan with grey and only warns
      const std::vector<std::uint8_t> half(
          good.begin(), good.begin() + static_cast<std::ptrdiff_t>(good.size() / 2));
      const std::string message = error(half);
      EXPECT_NE(message, "(ok)") << formatName(f);
      if (png) {
        EXPECT_TRUE(contains(message, "truncated png: the chunk at byte ")) << message;
      }
    }
    if (png) {  // the chunks intact, their pixel data damaged: libpng's CRC check refuses it
      std::vector<std::uint8_t> damaged = good;
      const auto idat =
          std::search(damaged.begin(), damaged.end(), std::begin("IDAT"), std::end("IDAT") - 1);
      ASSERT_NE(idat, damaged.end());
      for (auto it = idat + 8; it < idat + 40; ++it) *it = static_cast<std::uint8_t>(*it ^ 0x5A);
      EXPECT_NE(error(damaged), "(ok)") << formatName(f);
    }
    // Corrupted after the signature.
    std::vector<std::uint8_t> corrupt = good;
    for (std::size_t i = 12; i < corrupt.size(); i += 3) corrupt[i] ^= 0xA5;
    const Result<Frame> r = decodeImage(corrupt);  // must not crash; an Error or some image
    if (r.ok()) {
      EXPECT_GT(r->pixelCount(), 0u);
    }
  }
}

TEST(ImageCompare, ExactCases) {
  Frame a = Frame::blank(4, 4, PixelType::Rgba8);
  for (std::size_t i = 0; i < a.rgba8.size(); ++i) a.rgba8[i] = static_cast<std::uint8_t>(100 + i);
  Frame b = a;
  test::ImageDifference same = test::compareFrames(a, b);
  EXPECT_TRUE(std::isinf(same.psnr_db));
  EXPECT_EQ(same.max_abs_diff, 0);
  EXPECT_EQ(same.pixels_over, 0u);
  EXPECT_EQ(same.pixels, 16u);

  // Every R, G, B up by 3 (alpha changed too, but ignored): MSE 9, PSNR 10 log10(65025 / 9).
  for (std::size_t i = 0; i < b.rgba8.size(); ++i)
    b.rgba8[i] = static_cast<std::uint8_t>(b.rgba8[i] + (i % 4 == 3 ? 50 : 3));
  test::ImageDifference offset = test::compareFrames(a, b, 2);
  EXPECT_DOUBLE_EQ(offset.mse, 9.0);
  EXPECT_NEAR(offset.psnr_db, 38.5883785, 1e-6);  // 10 log10(7225)
  EXPECT_EQ(offset.max_abs_diff, 3);
  EXPECT_EQ(offset.pixels_over, 16u);
  EXPECT_EQ(test::compareFrames(a, b, 3).pixels_over, 0u);

  // One channel of one pixel off by 12: MSE 144 / 48 = 3.
  Frame c = a;
  c.rgba8[5 * 4 + 1] = static_cast<std::uint8_t>(c.rgba8[5 * 4 + 1] - 12);
  test::ImageDifference one = test::compareFrames(a, c, 5);
  EXPECT_DOUBLE_EQ(one.mse, 3.0);
  EXPECT_NEAR(one.psnr_db, 10.0 * std::log10(65025.0 / 3.0), 1e-9);
  EXPECT_EQ(one.max_abs_diff, 12);
  EXPECT_EQ(one.pixels_over, 1u);

  const std::string path = ::testing::TempDir() + "dextwin_image_compare_diff.png";
  ASSERT_TRUE(test::writeDifferenceImage(a, c, path, 10));
  std::ifstream file(path, std::ios::binary);
  const std::vector<std::uint8_t> png{std::istreambuf_iterator<char>(file), {}};
  const Frame diff = decodeOk(png);
  ASSERT_EQ(diff.rgba8.size(), a.rgba8.size());
  EXPECT_EQ(diff.rgba8[5 * 4 + 1], 120);  // 10 * 12
  EXPECT_EQ(diff.rgba8[5 * 4 + 0], 0);
  EXPECT_EQ(diff.rgba8[5 * 4 + 3], 255);
  std::remove(path.c_str());
  EXPECT_FALSE(test::writeDifferenceImage(a, Frame::blank(3, 4, PixelType::Rgba8), path));
}

}  // namespace
}  // namespace dextwin::render
