#include "viewer_frame.h"

namespace dextwin::cli {
namespace {

template <typename T>
T littleEndian(std::string_view bytes, std::size_t at) {
  T value = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i) {
    value |= static_cast<T>(static_cast<T>(static_cast<unsigned char>(bytes[at + i])) << (8 * i));
  }
  return value;
}

}  // namespace

std::optional<ViewerFrame> readViewerFrame(std::string_view message) {
  if (message.size() < kViewerFrameHeaderBytes || message.substr(0, 4) != "DXTF") {
    return std::nullopt;
  }
  const auto version = littleEndian<std::uint16_t>(message, 4);
  const auto size = littleEndian<std::uint16_t>(message, 6);
  if (version == 0 || size < kViewerFrameHeaderBytes || size > message.size()) return std::nullopt;
  ViewerFrame f;
  f.frame_number = littleEndian<std::uint64_t>(message, 8);
  f.scene_version = littleEndian<std::uint64_t>(message, 16);
  f.last_sequence = littleEndian<std::uint64_t>(message, 24);
  f.width_px = littleEndian<std::uint16_t>(message, 32);
  f.height_px = littleEndian<std::uint16_t>(message, 34);
  f.codec = littleEndian<std::uint8_t>(message, 36);
  f.quality = littleEndian<std::uint8_t>(message, 37);
  f.render_us = littleEndian<std::uint32_t>(message, 40);
  f.encode_us = littleEndian<std::uint32_t>(message, 44);
  f.latency_us = littleEndian<std::uint64_t>(message, 48);
  f.image = message.substr(size);
  return f;
}

}  // namespace dextwin::cli
