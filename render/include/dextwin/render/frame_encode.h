// frame_encode: a frame of RGBA pixels on the CPU, and its encoding to (and decoding from) JPEG,
// PNG (8 or 16 bits a channel) and OpenEXR in memory, without temporary files.
//
// Pixel values are display-referred: a shader has already tone-mapped and sRGB-encoded them, so a
// value in [0, 1] is what the screen shows. Converting to 8 or 16 bits is therefore a plain
// quantisation, v -> round(clamp(v, 0, 1) * 255) (or * 65535; NaN gives 0), with no transfer
// function applied; an 8-bit channel c written to 16 bits is c * 257 (exact). OpenEXR stores the
// values as they are (float, or half rounded to nearest), and 8-bit channels there as c / 255.
// JPEG has no alpha: it is dropped. PNG and EXR keep it, unassociated (stored as given).
//
// Encoding and decoding touch no GL and no shared state: any thread may call them at once.
#pragma once

#include "dextwin/render/error.h"

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

namespace dextwin::render {

enum class PixelType { Rgba8, RgbaFloat };

// "RGBA8", "RGBA float".
const char* pixelTypeName(PixelType type);

// A frame: width_px x height_px pixels of four channels (R, G, B, A), rows top-first (row 0 is the
// top of the image), no padding between rows. Exactly one of the two vectors holds the pixels, the
// one `type` names, with width_px * height_px * 4 values; the other is empty.
struct Frame {
  int width_px = 0;
  int height_px = 0;
  PixelType type = PixelType::Rgba8;
  std::vector<std::uint8_t> rgba8;  // type Rgba8: 0..255 a channel
  std::vector<float> rgba_float;    // type RgbaFloat: display-referred, 1.0 is full scale

  // A frame of the given size and type with every channel 0.
  static Frame blank(int width_px, int height_px, PixelType type);

  std::size_t pixelCount() const {
    return static_cast<std::size_t>(width_px < 0 ? 0 : width_px) *
           static_cast<std::size_t>(height_px < 0 ? 0 : height_px);
  }
  std::size_t channelCount() const { return pixelCount() * 4; }
};

// Ok when the size is positive and the vector `type` names holds exactly channelCount() values;
// else an Error naming the field and its value.
Status validateFrame(const Frame& frame);

enum class ImageFormat { Jpeg, Png8, Png16, Exr };

// The format a name asks for (case-insensitive): "jpeg" or "jpg", "png" or "png8", "png16",
// "exr". Else an Error naming the value.
Result<ImageFormat> formatFromName(std::string_view name);
// "jpeg", "png8", "png16", "exr" (formatFromName reads each back).
const char* formatName(ImageFormat format);
// "image/jpeg", "image/png", "image/x-exr".
const char* mimeType(ImageFormat format);

enum class ExrPixel { Half, Float };
// The lossless OpenEXR compressions (a round trip gives back what was written).
enum class ExrCompression { None, Rle, Zips, Zip, Piz };

struct EncodeOptions {
  ImageFormat format = ImageFormat::Jpeg;
  int jpeg_quality = 85;    // 1..100; JPEG only
  int png_compression = 1;  // zlib level 0..9: 1 is fast (live frames), 6 or more for snapshots
  ExrPixel exr_pixel = ExrPixel::Half;
  ExrCompression exr_compression = ExrCompression::Zip;
};

// Encodes `frame` into a new byte vector. Errors name the option or frame field at fault and its
// value ("jpeg_quality 0 is outside 1..100"), or the encoder's message.
Result<std::vector<std::uint8_t>> encodeImage(const Frame& frame, const EncodeOptions& options);
// The same, writing into `out` (cleared first; its capacity is reused, so a caller encoding frame
// after frame allocates only when a frame grows).
Status encodeImage(const Frame& frame, const EncodeOptions& options,
                   std::vector<std::uint8_t>& out);

// The format of an encoded image, from its first bytes (JPEG, PNG of either depth as Png8 when the
// depth is not known from the bytes given, OpenEXR); an Error for anything else. A PNG's bit depth
// is read from its header when the bytes hold it.
Result<ImageFormat> sniffFormat(std::span<const std::uint8_t> bytes);

// Decodes a JPEG, PNG or OpenEXR image from memory. 8-bit images (JPEG, PNG8) give Rgba8 frames;
// PNG16 and EXR give RgbaFloat frames (16-bit c as c / 65535.0f, EXR values as stored). Grey
// images repeat the grey in R, G and B; missing alpha is full (255 or 1.0). Errors (unknown,
// truncated or damaged data, sizes beyond 32768 px a side or 2^26 pixels) name what was wrong;
// garbage never crashes. Only the first subimage is read, and of an EXR its first four channels.
Result<Frame> decodeImage(std::span<const std::uint8_t> bytes);

}  // namespace dextwin::render
