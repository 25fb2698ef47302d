// Patch export: height patches through OpenEXR and TIFF and profiles through CSV come back bit
// for bit with their parametrisation; bad names and unwritable paths are refused with the path.
#include "dextwin/sim/topography/patch_export.h"

#include "dextwin/sim/topography/turning_topography.h"
#include "standard_turning.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace dextwin::sim {
namespace {

namespace fs = std::filesystem;

class PatchExport : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("dextwin_patch_export_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  fs::path dir_;
};

// A cylindrical patch on a 50 mm radius: a scallop-like ripple of a few µm with a 0.5 µm bump,
// and values a float holds only as they are (negative, above 1000, tiny, signed zero, subnormal).
HeightPatch testPatch() {
  HeightPatch p;
  p.name = "turned surface, \"finish\"";
  p.kind = PatchParametrisation::Cylindrical;
  p.rows = 7;
  p.cols = 13;
  p.u0_mm = 12.5;
  p.u1_mm = 87.25000000000001;
  p.v0_mm = 0;
  p.v1_mm = 0;
  p.nominal_radius_mm = 50;
  p.axis_point_mm = Vec3(1.0 / 3.0, -2.5, 1e-17);
  p.axis = Vec3(0.0, 0.6, 0.8);
  p.offsets_um.resize(7 * 13);
  for (int r = 0; r < p.rows; ++r) {
    for (int c = 0; c < p.cols; ++c) {
      p.offsets_um[static_cast<std::size_t>(r * p.cols + c)] =
          static_cast<float>(3.068 * std::cos(0.7 * c + 0.3 * r) + 1e-3 * r);
    }
  }
  p.offsets_um[20] += 0.5f;  // the 0.5 µm feature
  p.offsets_um[0] = -3.25f;
  p.offsets_um[1] = 1234.5678f;
  p.offsets_um[2] = -98765.4f;
  p.offsets_um[3] = 1e-7f;
  p.offsets_um[4] = -0.0f;
  p.offsets_um[5] = std::numeric_limits<float>::denorm_min();
  p.offsets_um[6] = std::numeric_limits<float>::max();
  p.offsets_um[90] = -std::numeric_limits<float>::min();
  return p;
}

HeightPatch planarPatch() {
  HeightPatch p;
  p.name = "broached\nflank";
  p.kind = PatchParametrisation::Planar;
  p.rows = 4;
  p.cols = 5;
  p.u0_mm = 0;
  p.u1_mm = 14.142135623730951;
  p.v0_mm = -3;
  p.v1_mm = 27.1;
  p.contour_mm = {{0.0, 0.0}, {10.0, 0.1}, {10.0 + 1.0 / 3.0, 4.2}};
  p.origin_mm = Vec3(5.0, 6.0, 7.0);
  p.profile_x = Vec3(0.0, 1.0, 0.0);
  p.profile_y = Vec3(0.0, 0.0, 1.0);
  p.sweep_dir = Vec3(1.0, 0.0, 0.0);
  for (int i = 0; i < 20; ++i) p.offsets_um.push_back(0.25f * static_cast<float>(i) - 2.0f);
  return p;
}

std::uint32_t bits(float f) {
  return std::bit_cast<std::uint32_t>(f);
}
std::uint64_t bits(double d) {
  return std::bit_cast<std::uint64_t>(d);
}

void expectSameVec(const Vec3& a, const Vec3& b, const char* what) {
  for (int k = 0; k < 3; ++k) EXPECT_EQ(bits(a[k]), bits(b[k])) << what << "[" << k << "]";
}

// Every sample equal with == and in its bits (so -0 stays -0), and the parametrisation exact.
void expectSamePatch(const HeightPatch& a, const HeightPatch& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.kind, b.kind);
  ASSERT_EQ(a.rows, b.rows);
  ASSERT_EQ(a.cols, b.cols);
  ASSERT_EQ(a.offsets_um.size(), b.offsets_um.size());
  for (std::size_t i = 0; i < a.offsets_um.size(); ++i) {
    EXPECT_TRUE(a.offsets_um[i] == b.offsets_um[i])
        << i << ": " << a.offsets_um[i] << " vs " << b.offsets_um[i];
    EXPECT_EQ(bits(a.offsets_um[i]), bits(b.offsets_um[i])) << i;
  }
  EXPECT_EQ(bits(a.u0_mm), bits(b.u0_mm));
  EXPECT_EQ(bits(a.u1_mm), bits(b.u1_mm));
  EXPECT_EQ(bits(a.v0_mm), bits(b.v0_mm));
  EXPECT_EQ(bits(a.v1_mm), bits(b.v1_mm));
  EXPECT_EQ(bits(a.nominal_radius_mm), bits(b.nominal_radius_mm));
  expectSameVec(a.axis_point_mm, b.axis_point_mm, "axis_point_mm");
  expectSameVec(a.axis, b.axis, "axis");
  ASSERT_EQ(a.contour_mm.size(), b.contour_mm.size());
  for (std::size_t i = 0; i < a.contour_mm.size(); ++i) {
    EXPECT_EQ(bits(a.contour_mm[i].x), bits(b.contour_mm[i].x)) << i;
    EXPECT_EQ(bits(a.contour_mm[i].y), bits(b.contour_mm[i].y)) << i;
  }
  expectSameVec(a.origin_mm, b.origin_mm, "origin_mm");
  expectSameVec(a.profile_x, b.profile_x, "profile_x");
  expectSameVec(a.profile_y, b.profile_y, "profile_y");
  expectSameVec(a.sweep_dir, b.sweep_dir, "sweep_dir");
}

TEST(PatchImageFormat, ExtensionsInAnyCase) {
  EXPECT_EQ(*patchImageFormatOf("a/b.exr"), PatchImageFormat::Exr);
  EXPECT_EQ(*patchImageFormatOf("a/b.EXR"), PatchImageFormat::Exr);
  EXPECT_EQ(*patchImageFormatOf("b.tif"), PatchImageFormat::Tiff);
  EXPECT_EQ(*patchImageFormatOf("b.TIFF"), PatchImageFormat::Tiff);
  EXPECT_EQ(std::string(patchImageExtension(PatchImageFormat::Exr)), ".exr");
  EXPECT_EQ(std::string(patchImageExtension(PatchImageFormat::Tiff)), ".tif");
}

TEST_F(PatchExport, BadExtensionNamesThePathAndWritesNothing) {
  for (const std::string name : {"heights.png", "heights"}) {
    SCOPED_TRACE(name);
    const std::string p = path(name);
    const auto format = patchImageFormatOf(p);
    ASSERT_FALSE(format.ok());
    EXPECT_NE(format.error().message.find(p), std::string::npos) << format.error().message;
    EXPECT_NE(format.error().message.find(".exr"), std::string::npos);
    EXPECT_NE(format.error().message.find(".tif"), std::string::npos);
    const auto written = writePatchImage(testPatch(), p);
    ASSERT_FALSE(written.ok());
    EXPECT_NE(written.error().message.find(p), std::string::npos);
    EXPECT_FALSE(fs::exists(p));
  }
}

TEST_F(PatchExport, ExrAndTiffRoundTripBitForBit) {
  for (const char* name : {"patch.exr", "patch.tif", "patch.tiff"}) {
    SCOPED_TRACE(name);
    const HeightPatch p = testPatch();
    const auto written = writePatchImage(p, path(name));
    ASSERT_TRUE(written.ok()) << written.error().message;
    const auto back = readPatchImage(path(name));
    ASSERT_TRUE(back.ok()) << back.error().message;
    expectSamePatch(p, *back);
    // The 0.5 µm feature on the 50 mm radius, as an offset: exactly what was stored.
    EXPECT_EQ(back->offsets_um[20], p.offsets_um[20]);
    EXPECT_GT(back->offsets_um[1], 1000.0f);
    EXPECT_LT(back->offsets_um[0], 0.0f);
  }
}

TEST_F(PatchExport, PlanarParametrisationRoundTrips) {
  for (const char* name : {"planar.exr", "planar.tif"}) {
    SCOPED_TRACE(name);
    const HeightPatch p = planarPatch();
    ASSERT_TRUE(writePatchImage(p, path(name)).ok());
    const auto back = readPatchImage(path(name));
    ASSERT_TRUE(back.ok()) << back.error().message;
    expectSamePatch(p, *back);
  }
}

TEST_F(PatchExport, EmptyNameAndContourRoundTrip) {
  HeightPatch p = testPatch();
  p.name.clear();
  for (const char* name : {"unnamed.exr", "unnamed.tif"}) {
    SCOPED_TRACE(name);
    ASSERT_TRUE(writePatchImage(p, path(name)).ok());
    const auto back = readPatchImage(path(name));
    ASSERT_TRUE(back.ok()) << back.error().message;
    expectSamePatch(p, *back);
  }
}

// A turned patch with the paper's two 0.5 µm modes on the Ø100 part, as the analysis makes it.
TEST_F(PatchExport, TurnedPatchRoundTripsBitForBit) {
  auto v = Vibration::fromModes({{0, 91.93, 0.5, 0.0}, {0, 117.83, 0.5, 1.0}});
  ASSERT_TRUE(v.ok());
  auto t = TurningTopography::create(standardTurningCut(), *v);
  ASSERT_TRUE(t.ok());
  const HeightPatch p = t->patch("turned surface", 36, 400, 0.0, 100.0);
  for (const char* name : {"turned.exr", "turned.tif"}) {
    SCOPED_TRACE(name);
    ASSERT_TRUE(writePatchImage(p, path(name)).ok());
    const auto back = readPatchImage(path(name));
    ASSERT_TRUE(back.ok()) << back.error().message;
    expectSamePatch(p, *back);
  }
}

TEST_F(PatchExport, UnwritablePathNamesIt) {
  for (const char* name : {"no such dir/patch.exr", "no such dir/patch.tif"}) {
    SCOPED_TRACE(name);
    const std::string p = path(name);
    const auto written = writePatchImage(testPatch(), p);
    ASSERT_FALSE(written.ok());
    EXPECT_NE(written.error().message.find(p), std::string::npos) << written.error().message;
  }
}

TEST_F(PatchExport, PatchWithoutSamplesIsRefused) {
  HeightPatch p;
  p.name = "empty";
  const auto written = writePatchImage(p, path("empty.exr"));
  ASSERT_FALSE(written.ok());
  EXPECT_NE(written.error().message.find("no samples"), std::string::npos);
}

TEST_F(PatchExport, ReadingMissingOrForeignFilesNamesThePath) {
  const std::string missing = path("missing.exr");
  const auto a = readPatchImage(missing);
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.error().message.find(missing), std::string::npos) << a.error().message;

  const std::string text = path("text.tif");
  std::ofstream(text) << "not an image\n";
  const auto b = readPatchImage(text);
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.error().message.find(text), std::string::npos) << b.error().message;
}

// ---- profiles CSV ---------------------------------------------------------------------------

std::vector<ProfileTrace> testTraces() {
  std::vector<ProfileTrace> traces;
  for (int i = 0; i < 3; ++i) {
    ProfileTrace t;
    t.label = "axial_" + std::to_string(i);
    t.angle_rad = 2 * 3.141592653589793 * i / 3;
    t.u0_mm = 46.00000000000001 + i;
    t.spacing_mm = 0.14 / 500;
    for (int k = 0; k < 1700; ++k) {
      t.heights_um.push_back(3.068 * std::cos(k * 0.0449) + 1e-9 * k - 0.5 * i);
    }
    traces.push_back(std::move(t));
  }
  traces[1].heights_um[7] = 1234.56789012345678;
  traces[1].heights_um[8] = -1e-300;
  traces[2].label = "odd, \"quoted\"\nlabel";
  traces[2].spacing_mm = 1.0 / 3.0;
  return traces;
}

TEST_F(PatchExport, ProfilesCsvRoundTripsExactly) {
  const std::vector<ProfileTrace> traces = testTraces();
  const std::string p = path("profiles.csv");
  const auto rows = writeProfilesCsv(traces, p);
  ASSERT_TRUE(rows.ok()) << rows.error().message;
  EXPECT_EQ(*rows, 3u * 1700u);

  std::ifstream in(p);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "profile,angle_rad,u_mm,height_um");

  const auto back = readProfilesCsv(p);
  ASSERT_TRUE(back.ok()) << back.error().message;
  ASSERT_EQ(back->size(), traces.size());
  for (std::size_t i = 0; i < traces.size(); ++i) {
    SCOPED_TRACE(i);
    const ProfileTrace& a = traces[i];
    const ProfileTrace& b = (*back)[i];
    EXPECT_EQ(a.label, b.label);
    EXPECT_EQ(bits(a.angle_rad), bits(b.angle_rad));
    EXPECT_EQ(bits(a.u0_mm), bits(b.u0_mm));
    ASSERT_EQ(a.heights_um.size(), b.heights_um.size());
    for (std::size_t k = 0; k < a.heights_um.size(); ++k) {
      ASSERT_EQ(bits(a.heights_um[k]), bits(b.heights_um[k])) << k;
      // The positions the reader's spacing gives are the written ones.
      const double ka = static_cast<double>(k);
      ASSERT_EQ(a.u0_mm + ka * a.spacing_mm, b.u0_mm + ka * b.spacing_mm) << k;
    }
    EXPECT_NEAR(b.spacing_mm, a.spacing_mm, 1e-15 * a.spacing_mm);
  }
}

TEST_F(PatchExport, ProfilesCsvRefusesDuplicateLabelsAndUnwritablePaths) {
  std::vector<ProfileTrace> traces = testTraces();
  traces[2].label = traces[0].label;
  const auto dup = writeProfilesCsv(traces, path("dup.csv"));
  ASSERT_FALSE(dup.ok());
  EXPECT_NE(dup.error().message.find("axial_0"), std::string::npos) << dup.error().message;
  EXPECT_FALSE(fs::exists(path("dup.csv")));

  const std::string p = path("no such dir/profiles.csv");
  const auto bad = writeProfilesCsv(testTraces(), p);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find(p), std::string::npos) << bad.error().message;
}

TEST_F(PatchExport, ProfilesCsvReaderRefusesWhatItDidNotWrite) {
  const auto check = [&](const std::string& text, const std::string& expected) {
    const std::string p = path("in.csv");
    std::ofstream(p, std::ios::trunc) << text;
    const auto r = readProfilesCsv(p);
    ASSERT_FALSE(r.ok()) << text;
    EXPECT_NE(r.error().message.find(p), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find(expected), std::string::npos) << r.error().message;
  };
  check("label,a,u,h\nx,0,0,1\n", "first line");
  check("profile,angle_rad,u_mm,height_um\nx,0,0\n", "line 2");
  check("profile,angle_rad,u_mm,height_um\nx,0,0,1\nx,0,zero,1\n", "line 3");
  check("profile,angle_rad,u_mm,height_um\nx,0,0,1\nx,1,1,1\n", "angle_rad changes");
  check("profile,angle_rad,u_mm,height_um\nx,0,0,1\nx,0,1,1\nx,0,3,1\n", "equally spaced");
  check("profile,angle_rad,u_mm,height_um\n\"x,0,0,1\n", "line 2");
}

TEST_F(PatchExport, ProfilesCsvOfOneSampleAndNoSamples) {
  std::vector<ProfileTrace> traces(2);
  traces[0].label = "one";
  traces[0].u0_mm = 5;
  traces[0].spacing_mm = 0.1;
  traces[0].heights_um = {0.25};
  traces[1].label = "none";
  const auto rows = writeProfilesCsv(traces, path("small.csv"));
  ASSERT_TRUE(rows.ok());
  EXPECT_EQ(*rows, 1u);
  const auto back = readProfilesCsv(path("small.csv"));
  ASSERT_TRUE(back.ok()) << back.error().message;
  ASSERT_EQ(back->size(), 1u);
  EXPECT_EQ((*back)[0].label, "one");
  EXPECT_EQ((*back)[0].u0_mm, 5.0);
  EXPECT_EQ((*back)[0].spacing_mm, 0.0);
  EXPECT_EQ((*back)[0].heights_um, std::vector<double>{0.25});
}

}  // namespace
}  // namespace dextwin::sim
