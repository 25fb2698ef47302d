#include "frame_header.h"

#include <cstring>

namespace dextwin::server {
namespace {

template <typename T>
void put(std::uint8_t* at, T v) {
  for (std::size_t i = 0; i < sizeof(T); ++i) at[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

template <typename T>
T get(const std::uint8_t* at) {
  T v = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i) v |= static_cast<T>(static_cast<T>(at[i]) << (8 * i));
  return v;
}

}  // namespace

void writeFrameHeader(const FrameHeader& h, std::span<std::uint8_t, kFrameHeaderBytes> out) {
  std::uint8_t* p = out.data();
  std::memcpy(p, "DXTF", 4);
  put<std::uint16_t>(p + 4, kFrameHeaderVersion);
  put<std::uint16_t>(p + 6, static_cast<std::uint16_t>(kFrameHeaderBytes));
  put<std::uint64_t>(p + 8, h.frame_number);
  put<std::uint64_t>(p + 16, h.scene_version);
  put<std::uint64_t>(p + 24, h.last_sequence);
  put<std::uint16_t>(p + 32, h.width);
  put<std::uint16_t>(p + 34, h.height);
  p[36] = h.codec;
  p[37] = h.quality;
  put<std::uint16_t>(p + 38, 0);
  put<std::uint32_t>(p + 40, h.render_us);
  put<std::uint32_t>(p + 44, h.encode_us);
  put<std::uint64_t>(p + 48, h.latency_us);
}

std::optional<FrameHeader> readFrameHeader(std::span<const std::uint8_t> m) {
  if (m.size() < kFrameHeaderBytes || std::memcmp(m.data(), "DXTF", 4) != 0) return std::nullopt;
  const std::uint8_t* p = m.data();
  if (get<std::uint16_t>(p + 4) != kFrameHeaderVersion ||
      get<std::uint16_t>(p + 6) != kFrameHeaderBytes) {
    return std::nullopt;
  }
  FrameHeader h;
  h.frame_number = get<std::uint64_t>(p + 8);
  h.scene_version = get<std::uint64_t>(p + 16);
  h.last_sequence = get<std::uint64_t>(p + 24);
  h.width = get<std::uint16_t>(p + 32);
  h.height = get<std::uint16_t>(p + 34);
  h.codec = p[36];
  h.quality = p[37];
  h.render_us = get<std::uint32_t>(p + 40);
  h.encode_us = get<std::uint32_t>(p + 44);
  h.latency_us = get<std::uint64_t>(p + 48);
  return h;
}

}  // namespace dextwin::server
