// Mesh export: binary STL and PLY written to memory and parsed back byte by byte (header text,
// counts, normals, vertices, face indices and tags, exact sizes), the format of a path's
// extension, and writing files to a temporary folder and to a folder that does not exist.
#include "dextwin/sim/surface/mesh_export.h"
#include "box_mesh.h"
#include "dextwin/sim/surface/sharp_edges.h"

#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace dextwin::sim {
namespace {

namespace fs = std::filesystem;

const std::array<Vec3, 6> kBoxNormals = {Vec3(0, 0, -1), Vec3(0, 0, 1),  Vec3(0, -1, 0),
                                         Vec3(0, 1, 0),  Vec3(-1, 0, 0), Vec3(1, 0, 0)};

// The box [origin, origin + size] (float-exact coordinates) with per-vertex normals along the
// corner's diagonal and tags that use all 32 bits.
TriangleMesh boxMesh() {
  TriangleMesh mesh =
      dextwin::sim::boxMesh(Vec3(1.5, -2.25, 3.0), Vec3(2.0, 3.0, 0.5), {0, 0, 0, 0, 0, 0});
  for (std::uint32_t i = 0; i < 8; ++i) {
    const glm::vec3 c(i & 1, (i >> 1) & 1, (i >> 2) & 1);
    mesh.normals.push_back(glm::normalize(c * 2.0f - glm::vec3(1.0f)));
  }
  for (std::uint32_t f = 0; f < 6; ++f) {  // tags that use all 32 bits
    mesh.triangle_tags[2 * f] = 0x80000000u + f;
    mesh.triangle_tags[2 * f + 1] = 7u * f;
  }
  return mesh;
}

// Little-endian reads from a byte string, bounds checked.
class Reader {
 public:
  explicit Reader(const std::string& bytes) : bytes_(bytes) {}

  std::size_t offset() const { return offset_; }
  std::size_t remaining() const { return bytes_.size() - offset_; }

  std::uint32_t unsignedBytes(int count) {
    EXPECT_LE(offset_ + static_cast<std::size_t>(count), bytes_.size());
    if (offset_ + static_cast<std::size_t>(count) > bytes_.size()) return 0;
    std::uint32_t v = 0;
    for (int i = 0; i < count; ++i) {
      v |= static_cast<std::uint32_t>(static_cast<unsigned char>(bytes_[offset_++])) << (8 * i);
    }
    return v;
  }
  std::uint8_t u8() { return static_cast<std::uint8_t>(unsignedBytes(1)); }
  std::uint16_t u16() { return static_cast<std::uint16_t>(unsignedBytes(2)); }
  std::uint32_t u32() { return unsignedBytes(4); }
  float f32() { return std::bit_cast<float>(u32()); }
  glm::vec3 vec3() {
    const float x = f32(), y = f32();
    return {x, y, f32()};
  }
  std::string text(std::size_t count) {
    EXPECT_LE(offset_ + count, bytes_.size());
    const std::string s = bytes_.substr(offset_, count);
    offset_ += s.size();
    return s;
  }
  // One line of text, without its '\n'.
  std::string line() {
    const std::size_t end = bytes_.find('\n', offset_);
    EXPECT_NE(end, std::string::npos);
    if (end == std::string::npos) return text(remaining());
    const std::string s = bytes_.substr(offset_, end - offset_);
    offset_ = end + 1;
    return s;
  }

 private:
  const std::string& bytes_;
  std::size_t offset_ = 0;
};

glm::vec3 asFloat(const Vec3& v) {
  return glm::vec3(v);
}

std::string stlBytes(const TriangleMesh& mesh) {
  std::ostringstream out;
  writeStl(mesh, out);
  return out.str();
}

std::string plyBytes(const TriangleMesh& mesh) {
  std::ostringstream out;
  writePly(mesh, out);
  return out.str();
}

std::string fileBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST(MeshExportTest, StlHeaderCountsNormalsAndVertices) {
  const TriangleMesh mesh = boxMesh();
  const std::string bytes = stlBytes(mesh);
  ASSERT_EQ(bytes.size(), 84u + 50u * 12u);
  Reader r(bytes);
  const std::string header = r.text(80);
  EXPECT_NE(header.find("dextwin"), std::string::npos) << header;
  EXPECT_NE(header.rfind("solid", 0), 0u) << "a binary STL header must not start with 'solid'";
  ASSERT_EQ(r.u32(), 12u);
  for (std::size_t t = 0; t < 12; ++t) {
    EXPECT_EQ(r.vec3(), asFloat(kBoxNormals[t / 2])) << "triangle " << t;
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(r.vec3(), asFloat(mesh.positions_mm[mesh.indices[3 * t + c]]))
          << "triangle " << t << " corner " << c;
    }
    EXPECT_EQ(r.u16(), 0u);
  }
  EXPECT_EQ(r.remaining(), 0u);
}

TEST(MeshExportTest, StlNormalIsUnitForTiltedAndZeroForDegenerateTriangles) {
  TriangleMesh mesh;
  mesh.positions_mm = {Vec3(0, 0, 0), Vec3(3, 0, 0), Vec3(0, 4, 3),
                       Vec3(1, 1, 1), Vec3(2, 2, 2), Vec3(4, 4, 4)};
  mesh.indices = {0, 1, 2,   // cross((3, 0, 0), (0, 4, 3)) = (0, -9, 12), length 15
                  0, 0, 1,   // a repeated index
                  3, 4, 5,   // collinear: no area
                  2, 1, 0};  // the first, reversed
  const std::string bytes = stlBytes(mesh);
  ASSERT_EQ(bytes.size(), 84u + 50u * 4u);
  Reader r(bytes);
  r.text(80);
  ASSERT_EQ(r.u32(), 4u);
  const std::array<glm::vec3, 4> expected = {glm::vec3(0, -0.6f, 0.8f), glm::vec3(0), glm::vec3(0),
                                             glm::vec3(0, 0.6f, -0.8f)};
  for (std::size_t t = 0; t < 4; ++t) {
    const glm::vec3 n = r.vec3();
    for (int k = 0; k < 3; ++k) EXPECT_FLOAT_EQ(n[k], expected[t][k]) << "triangle " << t;
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(r.vec3(), asFloat(mesh.positions_mm[mesh.indices[3 * t + c]]));
    }
    EXPECT_EQ(r.u16(), 0u);
  }
}

TEST(MeshExportTest, StlOfEmptyMeshIsHeaderAndZeroCount) {
  const std::string bytes = stlBytes(TriangleMesh{});
  ASSERT_EQ(bytes.size(), 84u);
  Reader r(bytes);
  r.text(80);
  EXPECT_EQ(r.u32(), 0u);
}

TEST(MeshExportTest, PlyHeaderVerticesNormalsFacesAndTags) {
  const TriangleMesh mesh = boxMesh();
  const std::string bytes = plyBytes(mesh);
  Reader r(bytes);
  const std::vector<std::string> expected_header = {"ply",
                                                    "format binary_little_endian 1.0",
                                                    "element vertex 8",
                                                    "property float x",
                                                    "property float y",
                                                    "property float z",
                                                    "property float nx",
                                                    "property float ny",
                                                    "property float nz",
                                                    "element face 12",
                                                    "property list uchar uint vertex_indices",
                                                    "property uint tag",
                                                    "end_header"};
  std::vector<std::string> header;
  bool mentions_dextwin = false;
  while (header.empty() || header.back() != "end_header") {
    ASSERT_GT(r.remaining(), 0u);
    const std::string line = r.line();
    if (line.rfind("comment ", 0) == 0) {
      mentions_dextwin = mentions_dextwin || line.find("dextwin") != std::string::npos;
      continue;
    }
    header.push_back(line);
  }
  EXPECT_EQ(header, expected_header);
  EXPECT_TRUE(mentions_dextwin);
  ASSERT_EQ(r.remaining(), 8u * 24u + 12u * 17u);
  for (std::size_t v = 0; v < 8; ++v) {
    EXPECT_EQ(r.vec3(), asFloat(mesh.positions_mm[v])) << "vertex " << v;
    EXPECT_EQ(r.vec3(), mesh.normals[v]) << "vertex " << v;
  }
  for (std::size_t t = 0; t < 12; ++t) {
    EXPECT_EQ(r.u8(), 3u);
    for (int c = 0; c < 3; ++c) EXPECT_EQ(r.u32(), mesh.indices[3 * t + c]) << "triangle " << t;
    EXPECT_EQ(r.u32(), mesh.triangle_tags[t]) << "triangle " << t;
  }
  EXPECT_EQ(r.remaining(), 0u);
}

TEST(MeshExportTest, PlyWithoutNormalsHasPositionsOnly) {
  TriangleMesh mesh = boxMesh();
  mesh.normals.clear();
  const std::string bytes = plyBytes(mesh);
  const std::size_t end = bytes.find("end_header\n");
  ASSERT_NE(end, std::string::npos);
  const std::string header = bytes.substr(0, end);
  EXPECT_NE(header.find("property float z\nelement face 12\n"), std::string::npos) << header;
  EXPECT_EQ(header.find("nx"), std::string::npos) << header;
  Reader r(bytes);
  r.text(end + std::string("end_header\n").size());
  ASSERT_EQ(r.remaining(), 8u * 12u + 12u * 17u);
  for (std::size_t v = 0; v < 8; ++v) {
    EXPECT_EQ(r.vec3(), asFloat(mesh.positions_mm[v])) << "vertex " << v;
  }
  for (std::size_t t = 0; t < 12; ++t) {
    EXPECT_EQ(r.u8(), 3u);
    for (int c = 0; c < 3; ++c) EXPECT_EQ(r.u32(), mesh.indices[3 * t + c]) << "triangle " << t;
    EXPECT_EQ(r.u32(), mesh.triangle_tags[t]) << "triangle " << t;
  }
}

TEST(MeshExportTest, FormatOfExtension) {
  const Result<MeshFormat> stl = meshFormatOf("a.STL");
  ASSERT_TRUE(stl.ok());
  EXPECT_EQ(*stl, MeshFormat::Stl);
  const Result<MeshFormat> ply = meshFormatOf("b.ply");
  ASSERT_TRUE(ply.ok());
  EXPECT_EQ(*ply, MeshFormat::Ply);
  const Result<MeshFormat> mixed = meshFormatOf("out.v2/part.Ply");
  ASSERT_TRUE(mixed.ok());
  EXPECT_EQ(*mixed, MeshFormat::Ply);

  const Result<MeshFormat> obj = meshFormatOf("c.obj");
  ASSERT_FALSE(obj.ok());
  EXPECT_NE(obj.error().message.find("c.obj"), std::string::npos) << obj.error().message;
  EXPECT_NE(obj.error().message.find(".stl"), std::string::npos) << obj.error().message;
  EXPECT_NE(obj.error().message.find(".ply"), std::string::npos) << obj.error().message;

  for (const std::string path : {"part", "stl", "dir.stl/part", "part.stl.gz"}) {
    const Result<MeshFormat> bad = meshFormatOf(path);
    ASSERT_FALSE(bad.ok()) << path;
    EXPECT_NE(bad.error().message.find(path), std::string::npos) << bad.error().message;
  }
}

// A fresh, uniquely named folder under the system's temporary folder, removed afterwards.
class MeshFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::random_device seed;
    dir_ = fs::temp_directory_path() /
           ("dextwin_mesh_export_test_" + std::to_string(seed()) + "_" + std::to_string(seed()));
    ASSERT_TRUE(fs::create_directory(dir_)) << dir_;
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  fs::path dir_;
};

TEST_F(MeshFileTest, WritesEitherFormatByExtension) {
  const TriangleMesh mesh = boxMesh();
  const fs::path stl_path = dir_ / "part.StL";
  const Result<MeshFormat> stl = writeMeshFile(mesh, stl_path.string());
  ASSERT_TRUE(stl.ok()) << stl.error().message;
  EXPECT_EQ(*stl, MeshFormat::Stl);
  EXPECT_EQ(fileBytes(stl_path), stlBytes(mesh));

  const fs::path ply_path = dir_ / "part.ply";
  const Result<MeshFormat> ply = writeMeshFile(mesh, ply_path.string());
  ASSERT_TRUE(ply.ok()) << ply.error().message;
  EXPECT_EQ(*ply, MeshFormat::Ply);
  // A PLY file's vertices are split at sharp edges: the box's 8 corners are 24.
  EXPECT_EQ(fileBytes(ply_path), plyBytes(splitSharpEdges(mesh)));
  EXPECT_EQ(splitSharpEdges(mesh).vertexCount(), 24u);

  // Writing again replaces the file rather than appending to it.
  TriangleMesh smaller = mesh;
  smaller.indices.resize(3);
  smaller.triangle_tags.resize(1);
  ASSERT_TRUE(writeMeshFile(smaller, stl_path.string()).ok());
  EXPECT_EQ(fs::file_size(stl_path), 84u + 50u);
}

TEST_F(MeshFileTest, UnwritablePathIsAnErrorNamingIt) {
  const std::string path = (dir_ / "does_not_exist" / "part.stl").string();
  const Result<MeshFormat> written = writeMeshFile(boxMesh(), path);
  ASSERT_FALSE(written.ok());
  EXPECT_NE(written.error().message.find(path), std::string::npos) << written.error().message;
  EXPECT_FALSE(fs::exists(path));
}

TEST_F(MeshFileTest, UnknownExtensionWritesNothing) {
  const std::string path = (dir_ / "part.obj").string();
  const Result<MeshFormat> written = writeMeshFile(boxMesh(), path);
  ASSERT_FALSE(written.ok());
  EXPECT_NE(written.error().message.find(path), std::string::npos) << written.error().message;
  EXPECT_FALSE(fs::exists(path));
}

}  // namespace
}  // namespace dextwin::sim
