#include "dextwin/render/frame_encode.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdio>
#include <memory>
#include <string>

namespace dextwin::render {
namespace {

constexpr int kMaxSidePx = 32768;
constexpr std::size_t kMaxPixels = std::size_t{1} << 26;

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// Display-referred quantisation (see the header): NaN and negatives give 0.
inline std::uint8_t toUnorm8(float v) {
  if (!(v > 0.0f)) return 0;
  if (v >= 1.0f) return 255;
  return static_cast<std::uint8_t>(v * 255.0f + 0.5f);
}
inline std::uint16_t toUnorm16(float v) {
  if (!(v > 0.0f)) return 0;
  if (v >= 1.0f) return 65535;
  return static_cast<std::uint16_t>(v * 65535.0f + 0.5f);
}

const char* exrCompressionName(ExrCompression c) {
  switch (c) {
    case ExrCompression::None:
      return "none";
    case ExrCompression::Rle:
      return "rle";
    case ExrCompression::Zips:
      return "zips";
    case ExrCompression::Zip:
      return "zip";
    case ExrCompression::Piz:
      return "piz";
  }
  return "zip";
}

// OIIO keeps a per-thread error string besides each ImageInput/ImageOutput's own; take both, so
// that neither is left to leak into the next message.
std::string oiioError(const std::string& own) {
  std::string global = OIIO::geterror();
  if (own.empty()) return global.empty() ? "no message" : global;
  return global.empty() ? own : own + "; " + global;
}

Status validateOptions(const EncodeOptions& o) {
  if (o.format == ImageFormat::Jpeg && (o.jpeg_quality < 1 || o.jpeg_quality > 100)) {
    return Error{"jpeg_quality " + std::to_string(o.jpeg_quality) + " is outside 1..100"};
  }
  if ((o.format == ImageFormat::Png8 || o.format == ImageFormat::Png16) &&
      (o.png_compression < 0 || o.png_compression > 9)) {
    return Error{"png_compression " + std::to_string(o.png_compression) + " is outside 0..9"};
  }
  return {};
}

// Walks a PNG's chunks (length, type, data, CRC) up to IEND and says where the bytes end too
// soon. Why here and not in libpng: OIIO 2.4's PNG read callback, on running out of bytes, builds
// its message in a std::string and then png_error()s, whose longjmp skips that string's
// destructor (a leak per truncated file, found by LeakSanitizer). A file whose chunks are all
// present never reaches that path; damage inside them is reported by libpng without it.
Status checkPngChunks(std::span<const std::uint8_t> bytes) {
  std::size_t at = 8;  // after the signature
  while (true) {
    if (bytes.size() - at < 12) {
      return Error{"truncated png: " + std::to_string(bytes.size()) +
                   " bytes end inside the chunk header at byte " + std::to_string(at) +
                   " (no IEND chunk)"};
    }
    const std::uint32_t length = (std::uint32_t{bytes[at]} << 24) |
                                 (std::uint32_t{bytes[at + 1]} << 16) |
                                 (std::uint32_t{bytes[at + 2]} << 8) | std::uint32_t{bytes[at + 3]};
    if (length > 0x7FFFFFFFu) {
      return Error{"damaged png: chunk length " + std::to_string(length) + " at byte " +
                   std::to_string(at) + " is above 2^31 - 1"};
    }
    const bool iend = std::equal(bytes.begin() + static_cast<std::ptrdiff_t>(at + 4),
                                 bytes.begin() + static_cast<std::ptrdiff_t>(at + 8), "IEND");
    if (bytes.size() - at - 12 < length) {
      return Error{"truncated png: the chunk at byte " + std::to_string(at) + " needs " +
                   std::to_string(length + 12) + " bytes, " + std::to_string(bytes.size() - at) +
                   " remain"};
    }
    at += 12 + std::size_t{length};
    if (iend) return {};
  }
}

}  // namespace

const char* pixelTypeName(PixelType type) {
  switch (type) {
    case PixelType::Rgba8:
      return "RGBA8";
    case PixelType::RgbaFloat:
      return "RGBA float";
  }
  return "?";
}

Frame Frame::blank(int width_px, int height_px, PixelType type) {
  Frame f;
  f.width_px = width_px;
  f.height_px = height_px;
  f.type = type;
  if (type == PixelType::Rgba8) {
    f.rgba8.assign(f.channelCount(), 0);
  } else {
    f.rgba_float.assign(f.channelCount(), 0.0f);
  }
  return f;
}

Status validateFrame(const Frame& frame) {
  if (frame.width_px <= 0 || frame.height_px <= 0) {
    return Error{"frame width_px " + std::to_string(frame.width_px) + " and height_px " +
                 std::to_string(frame.height_px) + ": both must be positive"};
  }
  if (frame.width_px > kMaxSidePx || frame.height_px > kMaxSidePx) {
    return Error{"frame " + std::to_string(frame.width_px) + "x" + std::to_string(frame.height_px) +
                 " px is larger than " + std::to_string(kMaxSidePx) + " px a side"};
  }
  const std::size_t want = frame.channelCount();
  const std::size_t have =
      frame.type == PixelType::Rgba8 ? frame.rgba8.size() : frame.rgba_float.size();
  if (have != want) {
    return Error{std::string("frame ") + (frame.type == PixelType::Rgba8 ? "rgba8" : "rgba_float") +
                 " holds " + std::to_string(have) + " values; " + std::to_string(frame.width_px) +
                 "x" + std::to_string(frame.height_px) + " RGBA needs " + std::to_string(want)};
  }
  return {};
}

Result<ImageFormat> formatFromName(std::string_view name) {
  const std::string n = lower(name);
  if (n == "jpeg" || n == "jpg") return ImageFormat::Jpeg;
  if (n == "png" || n == "png8") return ImageFormat::Png8;
  if (n == "png16") return ImageFormat::Png16;
  if (n == "exr") return ImageFormat::Exr;
  return Error{"image format \"" + std::string(name) +
               "\" is none of jpeg, jpg, png, png8, png16, exr"};
}

const char* formatName(ImageFormat format) {
  switch (format) {
    case ImageFormat::Jpeg:
      return "jpeg";
    case ImageFormat::Png8:
      return "png8";
    case ImageFormat::Png16:
      return "png16";
    case ImageFormat::Exr:
      return "exr";
  }
  return "?";
}

const char* mimeType(ImageFormat format) {
  switch (format) {
    case ImageFormat::Jpeg:
      return "image/jpeg";
    case ImageFormat::Png8:
    case ImageFormat::Png16:
      return "image/png";
    case ImageFormat::Exr:
      return "image/x-exr";
  }
  return "application/octet-stream";
}

Status encodeImage(const Frame& frame, const EncodeOptions& options,
                   std::vector<std::uint8_t>& out) {
  out.clear();
  if (Status s = validateOptions(options); !s) return s;
  if (Status s = validateFrame(frame); !s) return s;

  const int w = frame.width_px;
  const int h = frame.height_px;
  const std::size_t pixels = frame.pixelCount();
  const bool jpeg = options.format == ImageFormat::Jpeg;
  const int channels = jpeg ? 3 : 4;

  OIIO::TypeDesc file_type = OIIO::TypeDesc::UINT8;
  const char* name = "frame.png";
  switch (options.format) {
    case ImageFormat::Jpeg:
      name = "frame.jpg";
      break;
    case ImageFormat::Png8:
      break;
    case ImageFormat::Png16:
      file_type = OIIO::TypeDesc::UINT16;
      break;
    case ImageFormat::Exr:
      name = "frame.exr";
      file_type =
          options.exr_pixel == ExrPixel::Half ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT;
      break;
  }
  OIIO::ImageSpec spec(w, h, channels, file_type);
  switch (options.format) {
    case ImageFormat::Jpeg:
      spec.attribute("Compression", "jpeg:" + std::to_string(options.jpeg_quality));
      spec.attribute("CompressionQuality", options.jpeg_quality);
      break;
    case ImageFormat::Png8:
    case ImageFormat::Png16:
      spec.attribute("png:compressionLevel", options.png_compression);
      // Our alpha is not premultiplied: without this the writer would divide colour by it.
      spec.attribute("oiio:UnassociatedAlpha", 1);
      break;
    case ImageFormat::Exr:
      spec.attribute("compression", exrCompressionName(options.exr_compression));
      break;
  }

  // What write_image reads, contiguous: the frame's own pixels where the file takes them as they
  // are (PNG8 from RGBA8, EXR from floats), else one converted copy (JPEG: RGB only).
  const void* data = nullptr;
  OIIO::TypeDesc data_type = OIIO::TypeDesc::UINT8;
  std::vector<std::uint8_t> bytes;
  std::vector<std::uint16_t> shorts;
  std::vector<float> floats;
  const bool is8 = frame.type == PixelType::Rgba8;
  switch (options.format) {
    case ImageFormat::Jpeg:
    case ImageFormat::Png8:
      if (is8 && !jpeg) {
        data = frame.rgba8.data();
      } else if (is8) {
        // Packing RGB here is faster than OIIO's strided conversion (2.8 vs 3.3 ms at 720p).
        bytes.resize(pixels * 3);
        const std::uint8_t* src = frame.rgba8.data();
        std::uint8_t* dst = bytes.data();
        for (std::size_t i = 0; i < pixels; ++i, src += 4, dst += 3) {
          dst[0] = src[0];
          dst[1] = src[1];
          dst[2] = src[2];
        }
        data = bytes.data();
      } else {
        bytes.resize(pixels * static_cast<std::size_t>(channels));
        const float* src = frame.rgba_float.data();
        std::uint8_t* dst = bytes.data();
        for (std::size_t i = 0; i < pixels; ++i, src += 4, dst += channels) {
          for (int c = 0; c < channels; ++c) dst[c] = toUnorm8(src[c]);
        }
        data = bytes.data();
      }
      break;
    case ImageFormat::Png16:
      shorts.resize(pixels * 4);
      if (is8) {
        std::transform(frame.rgba8.begin(), frame.rgba8.end(), shorts.begin(),
                       [](std::uint8_t c) { return static_cast<std::uint16_t>(c * 257); });
      } else {
        std::transform(frame.rgba_float.begin(), frame.rgba_float.end(), shorts.begin(), toUnorm16);
      }
      data = shorts.data();
      data_type = OIIO::TypeDesc::UINT16;
      break;
    case ImageFormat::Exr:
      if (is8) {
        floats.resize(pixels * 4);
        std::transform(frame.rgba8.begin(), frame.rgba8.end(), floats.begin(),
                       [](std::uint8_t c) { return static_cast<float>(c) / 255.0f; });
        data = floats.data();
      } else {
        data = frame.rgba_float.data();
      }
      data_type = OIIO::TypeDesc::FLOAT;
      break;
  }
  OIIO::Filesystem::IOVecOutput proxy(out);
  std::unique_ptr<OIIO::ImageOutput> writer = OIIO::ImageOutput::create(name, &proxy);
  const std::string what = std::string("encoding a ") + std::to_string(w) + "x" +
                           std::to_string(h) + " " + pixelTypeName(frame.type) + " frame as " +
                           formatName(options.format);
  if (!writer) return Error{what + ": no writer: " + oiioError({})};
  writer->set_ioproxy(&proxy);
  if (!writer->open(name, spec)) return Error{what + ": open: " + oiioError(writer->geterror())};
  if (!writer->write_image(data_type, data)) {
    Error e{what + ": " + oiioError(writer->geterror())};
    writer->close();
    return e;
  }
  if (!writer->close()) return Error{what + ": close: " + oiioError(writer->geterror())};
  return {};
}

Result<std::vector<std::uint8_t>> encodeImage(const Frame& frame, const EncodeOptions& options) {
  std::vector<std::uint8_t> out;
  if (Status s = encodeImage(frame, options, out); !s) return s.error();
  return out;
}

Result<ImageFormat> sniffFormat(std::span<const std::uint8_t> bytes) {
  const auto starts = [&](std::initializer_list<std::uint8_t> magic) {
    return bytes.size() >= magic.size() && std::equal(magic.begin(), magic.end(), bytes.begin());
  };
  if (starts({0xFF, 0xD8, 0xFF})) return ImageFormat::Jpeg;
  if (starts({0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'})) {
    // IHDR comes first: length (4), "IHDR" (4), width (4), height (4), then the bit depth.
    if (bytes.size() > 24 && bytes[24] == 16) return ImageFormat::Png16;
    return ImageFormat::Png8;
  }
  if (starts({0x76, 0x2F, 0x31, 0x01})) return ImageFormat::Exr;
  std::string head;
  for (std::size_t i = 0; i < std::min<std::size_t>(bytes.size(), 8); ++i) {
    std::array<char, 4> hex{};
    std::snprintf(hex.data(), hex.size(), "%02x", bytes[i]);
    head += (i ? " " : "") + std::string(hex.data());
  }
  return Error{"image bytes: " + std::to_string(bytes.size()) + " bytes" +
               (bytes.empty() ? "" : " starting " + head) + " are no JPEG, PNG or OpenEXR image"};
}

Result<Frame> decodeImage(std::span<const std::uint8_t> bytes) {
  Result<ImageFormat> format = sniffFormat(bytes);
  if (!format) return format.error();
  if (*format == ImageFormat::Png8 || *format == ImageFormat::Png16) {
    if (Status s = checkPngChunks(bytes); !s) return s.error();
  }
  const char* name = *format == ImageFormat::Jpeg  ? "image.jpg"
                     : *format == ImageFormat::Exr ? "image.exr"
                                                   : "image.png";
  const std::string what = std::string("decoding ") + std::to_string(bytes.size()) + " bytes of " +
                           (*format == ImageFormat::Png16 ? "png" : formatName(*format));

  OIIO::Filesystem::IOMemReader proxy(bytes.data(), bytes.size());
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);  // give alpha back as stored
  std::unique_ptr<OIIO::ImageInput> reader = OIIO::ImageInput::create(name, false, &config, &proxy);
  if (!reader) return Error{what + ": no reader: " + oiioError({})};
  reader->set_ioproxy(&proxy);
  OIIO::ImageSpec spec;
  if (!reader->open(name, spec, config)) {
    return Error{what + ": " + oiioError(reader->geterror())};
  }
  if (spec.width <= 0 || spec.height <= 0 || spec.width > kMaxSidePx || spec.height > kMaxSidePx ||
      static_cast<std::size_t>(spec.width) * static_cast<std::size_t>(spec.height) > kMaxPixels) {
    return Error{what + ": size " + std::to_string(spec.width) + "x" + std::to_string(spec.height) +
                 " px is outside 1.." + std::to_string(kMaxSidePx) + " px a side and " +
                 std::to_string(kMaxPixels) + " pixels"};
  }
  if (spec.nchannels < 1) return Error{what + ": nchannels " + std::to_string(spec.nchannels)};
  const int channels = std::min(spec.nchannels, 4);
  const bool eight =
      spec.format.basetype == OIIO::TypeDesc::UINT8 || spec.format.basetype == OIIO::TypeDesc::INT8;

  Frame frame;
  frame.width_px = spec.width;
  frame.height_px = spec.height;
  frame.type = eight ? PixelType::Rgba8 : PixelType::RgbaFloat;
  const std::size_t pixels = frame.pixelCount();
  const std::size_t n = pixels * static_cast<std::size_t>(channels);

  // Expands `channels` values a pixel into RGBA: grey to R=G=B, missing alpha full.
  const auto expand = [&](const auto* src, auto* dst, auto convert, auto full) {
    for (std::size_t i = 0; i < pixels; ++i, src += channels, dst += 4) {
      if (channels >= 3) {
        dst[0] = convert(src[0]);
        dst[1] = convert(src[1]);
        dst[2] = convert(src[2]);
      } else {
        dst[0] = dst[1] = dst[2] = convert(src[0]);
      }
      dst[3] = channels == 4 ? convert(src[3]) : channels == 2 ? convert(src[1]) : full;
    }
  };

  bool read = false;
  if (eight) {
    frame.rgba8.resize(pixels * 4);
    if (channels == 4) {
      read = reader->read_image(0, 0, 0, 4, OIIO::TypeDesc::UINT8, frame.rgba8.data());
    } else {
      std::vector<std::uint8_t> tmp(n);
      read = reader->read_image(0, 0, 0, channels, OIIO::TypeDesc::UINT8, tmp.data());
      if (read) {
        expand(
            tmp.data(), frame.rgba8.data(), [](std::uint8_t c) { return c; }, std::uint8_t{255});
      }
    }
  } else if (*format == ImageFormat::Png16) {
    // Read as integers and scale here, so that c / 65535.0f is exactly what comes back.
    frame.rgba_float.resize(pixels * 4);
    std::vector<std::uint16_t> tmp(n);
    read = reader->read_image(0, 0, 0, channels, OIIO::TypeDesc::UINT16, tmp.data());
    if (read) {
      expand(
          tmp.data(), frame.rgba_float.data(),
          [](std::uint16_t c) { return static_cast<float>(c) / 65535.0f; }, 1.0f);
    }
  } else {
    frame.rgba_float.resize(pixels * 4);
    if (channels == 4) {
      read = reader->read_image(0, 0, 0, 4, OIIO::TypeDesc::FLOAT, frame.rgba_float.data());
    } else {
      std::vector<float> tmp(n);
      read = reader->read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, tmp.data());
      if (read)
        expand(
            tmp.data(), frame.rgba_float.data(), [](float c) { return c; }, 1.0f);
    }
  }
  if (!read) return Error{what + ": " + oiioError(reader->geterror())};
  reader->close();
  return frame;
}

}  // namespace dextwin::render
