#include "dextwin/sim/surface/mesh_export.h"

#include "dextwin/sim/surface/sharp_edges.h"

#include <algorithm>
#include <bit>
#include <cassert>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace dextwin::sim {
namespace {

// Bytes in little-endian order whatever the host, buffered and written to a stream a block at a
// time (a mesh of ten million triangles is half a gigabyte of STL).
class LittleEndianWriter {
 public:
  explicit LittleEndianWriter(std::ostream& out) : out_(out) { buffer_.reserve(kBlockBytes); }
  ~LittleEndianWriter() { flush(); }
  LittleEndianWriter(const LittleEndianWriter&) = delete;
  LittleEndianWriter& operator=(const LittleEndianWriter&) = delete;

  void bytes(std::string_view s) {
    buffer_.insert(buffer_.end(), s.begin(), s.end());
    flushIfFull();
  }
  void u8(std::uint8_t v) {
    buffer_.push_back(static_cast<char>(v));
    flushIfFull();
  }
  void u16(std::uint16_t v) {
    for (int i = 0; i < 2; ++i) buffer_.push_back(static_cast<char>((v >> (8 * i)) & 0xFFu));
    flushIfFull();
  }
  void u32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) buffer_.push_back(static_cast<char>((v >> (8 * i)) & 0xFFu));
    flushIfFull();
  }
  void f32(float v) { u32(std::bit_cast<std::uint32_t>(v)); }
  void vec3(const Vec3& v) {
    f32(static_cast<float>(v.x));
    f32(static_cast<float>(v.y));
    f32(static_cast<float>(v.z));
  }
  void vec3(const glm::vec3& v) {
    f32(v.x);
    f32(v.y);
    f32(v.z);
  }

  void flush() {
    if (buffer_.empty()) return;
    out_.write(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
    buffer_.clear();
  }

 private:
  static constexpr std::size_t kBlockBytes = std::size_t{1} << 20;

  void flushIfFull() {
    if (buffer_.size() >= kBlockBytes) flush();
  }

  std::ostream& out_;
  std::vector<char> buffer_;
};

// The tag of triangle t; a mesh without tags has tag 0 everywhere.
std::uint32_t tagOf(const TriangleMesh& mesh, std::size_t t) {
  return mesh.triangle_tags.empty() ? 0 : mesh.triangle_tags[t];
}

// The unit normal of a counter-clockwise triangle, or zero where it has no area.
Vec3 facetNormal(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 n = glm::cross(b - a, c - a);
  const double len = glm::length(n);
  return len > 0.0 && std::isfinite(len) ? n / len : Vec3(0.0);
}

std::string lowercase(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

}  // namespace

Result<MeshFormat> meshFormatOf(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  const std::string lower = lowercase(ext);
  if (lower == ".stl") return MeshFormat::Stl;
  if (lower == ".ply") return MeshFormat::Ply;
  const std::string what = ext.empty() ? "has no extension" : "has extension '" + ext + "'";
  return Error{"mesh file '" + path + "' " + what +
               "; use .stl (binary STL) or .ply (binary PLY), in any case"};
}

void writeStl(const TriangleMesh& mesh, std::ostream& out) {
  assert(mesh.indices.size() % 3 == 0);
  assert(mesh.triangleCount() <= std::numeric_limits<std::uint32_t>::max());
  LittleEndianWriter w(out);
  // An 80-byte header; it must not start with "solid", which marks ASCII STL.
  std::string header = "binary STL written by dextwin (machining digital twin), units mm";
  header.resize(80, '\0');
  w.bytes(header);
  w.u32(static_cast<std::uint32_t>(mesh.triangleCount()));
  for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
    const Vec3& a = mesh.positions_mm[mesh.indices[3 * t]];
    const Vec3& b = mesh.positions_mm[mesh.indices[3 * t + 1]];
    const Vec3& c = mesh.positions_mm[mesh.indices[3 * t + 2]];
    w.vec3(facetNormal(a, b, c));
    w.vec3(a);
    w.vec3(b);
    w.vec3(c);
    w.u16(0);  // attribute byte count
  }
}

void writePly(const TriangleMesh& mesh, std::ostream& out) {
  assert(mesh.indices.size() % 3 == 0);
  assert(mesh.normals.empty() || mesh.normals.size() == mesh.positions_mm.size());
  assert(mesh.triangle_tags.empty() || mesh.triangle_tags.size() == mesh.triangleCount());
  const bool with_normals = !mesh.normals.empty();
  LittleEndianWriter w(out);
  std::string header =
      "ply\n"
      "format binary_little_endian 1.0\n"
      "comment written by dextwin (machining digital twin), units mm\n"
      "element vertex " +
      std::to_string(mesh.vertexCount()) +
      "\n"
      "property float x\n"
      "property float y\n"
      "property float z\n";
  if (with_normals) {
    header +=
        "property float nx\n"
        "property float ny\n"
        "property float nz\n";
  }
  header += "element face " + std::to_string(mesh.triangleCount()) +
            "\n"
            "property list uchar uint vertex_indices\n"
            "property uint tag\n"
            "end_header\n";
  w.bytes(header);
  for (std::size_t v = 0; v < mesh.vertexCount(); ++v) {
    w.vec3(mesh.positions_mm[v]);
    if (with_normals) w.vec3(mesh.normals[v]);
  }
  for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
    w.u8(3);
    w.u32(mesh.indices[3 * t]);
    w.u32(mesh.indices[3 * t + 1]);
    w.u32(mesh.indices[3 * t + 2]);
    w.u32(tagOf(mesh, t));
  }
}

Result<MeshFormat> writeMeshFile(const TriangleMesh& mesh, const std::string& path) {
  Result<MeshFormat> format = meshFormatOf(path);
  if (!format) return format;
  // The reason the system gave, where it gave one.
  auto reason = [] {
    return errno != 0 ? " (" + std::generic_category().message(errno) + ")" : std::string();
  };
  errno = 0;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return Error{"mesh file '" + path + "': cannot open for writing" + reason()};
  if (*format == MeshFormat::Stl) {
    writeStl(mesh, out);
  } else {
    // Its vertex normals split at sharp edges: another tool shades the rims as edges.
    writePly(splitSharpEdges(mesh), out);
  }
  out.close();
  if (!out) return Error{"mesh file '" + path + "': writing failed" + reason()};
  return format;
}

}  // namespace dextwin::sim
