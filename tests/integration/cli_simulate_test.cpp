// The dextwin CLI run as a program: `dextwin simulate` on the standard scenes writes a JSON report
// with the right numbers, is deterministic across thread counts, and refuses bad input with a
// message and a non-zero exit status.
#include "dextwin/sim/topography/patch_export.h"

#include <gtest/gtest.h>

#include <boost/json.hpp>
#include <map>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string>
#include <string_view>

namespace dextwin::cli {
namespace {

namespace fs = std::filesystem;

// Removed volume of the pocket scene, mm^3 (its description derives it); the dexel answer at
// h = 0.25 mm lies within 0.1 % of it.
constexpr double kPocketRemovedMm3 = 48655.23;

std::string quoted(const std::string& s) {
  std::string out = "'";
  for (const char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string readText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string scene(const char* file) {
  return std::string(DEXTWIN_SCENES_DIR) + "/" + file;
}

struct CliRun {
  int exit_code = -1;
  std::string out;
  std::string err;
};

class CliSimulate : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) /
           ("dextwin_cli_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }

  fs::path path(const std::string& name) const { return dir_ / name; }

  // Runs `dextwin <args>` with stdout and stderr sent to files, and collects them.
  CliRun dextwin(const std::string& args) const {
    const fs::path out = path("stdout.txt"), err = path("stderr.txt");
    const std::string command = quoted(DEXTWIN_CLI) + " " + args + " >" + quoted(out.string()) +
                                " 2>" + quoted(err.string());
    const int status = std::system(command.c_str());
    CliRun run;
    run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    run.out = readText(out);
    run.err = readText(err);
    return run;
  }

  fs::path dir_;
};

::testing::AssertionResult parseObject(const std::string& text, boost::json::object& out) {
  boost::system::error_code ec;
  boost::json::value v = boost::json::parse(text, ec);
  if (ec) return ::testing::AssertionFailure() << "not JSON (" << ec.message() << "): " << text;
  if (!v.is_object()) return ::testing::AssertionFailure() << "not a JSON object: " << text;
  out = std::move(v.as_object());
  return ::testing::AssertionSuccess();
}

// The number at `key` (integers included), or NaN when it is missing or not a number.
double number(const boost::json::object& o, std::string_view key) {
  const boost::json::value* v = o.if_contains(key);
  if (v == nullptr || !v->is_number()) return std::nan("");
  return v->to_number<double>();
}

::testing::AssertionResult hasNumbers(const boost::json::object& o,
                                      std::initializer_list<std::string_view> keys) {
  for (const std::string_view key : keys) {
    if (!std::isfinite(number(o, key))) {
      return ::testing::AssertionFailure()
             << "no finite number at \"" << key << "\" in " << boost::json::serialize(o);
    }
  }
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult hasReportKeys(const boost::json::object& report) {
  if (auto r = hasNumbers(report, {"resolution_mm", "moves", "moves_applied", "stock_volume_mm3",
                                   "removed_volume_mm3", "final_volume_mm3", "dexels", "intervals",
                                   "bytes_per_dexel"});
      !r) {
    return r;
  }
  const boost::json::value* timings = report.if_contains("timings_ms");
  if (timings == nullptr || !timings->is_object()) {
    return ::testing::AssertionFailure() << "no object at \"timings_ms\"";
  }
  return hasNumbers(timings->as_object(), {"load", "setup", "cut", "total"});
}

TEST_F(CliSimulate, PocketReportHasTheKnownVolumes) {
  const fs::path report_path = path("pocket.json");
  const CliRun run = dextwin("simulate " + quoted(scene("pocket.json")) + " --report " +
                             quoted(report_path.string()) + " --resolution 0.25");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  boost::json::object report;
  ASSERT_TRUE(parseObject(readText(report_path), report));
  ASSERT_TRUE(hasReportKeys(report));

  EXPECT_EQ(number(report, "resolution_mm"), 0.25);
  EXPECT_EQ(number(report, "moves"), 25.0);
  EXPECT_GE(number(report, "moves_applied"), 1.0);
  EXPECT_LE(number(report, "moves_applied"), 25.0);
  // The 100 x 100 x 50 mm box on a 400 x 400 x 200 lattice: three grids of rays.
  EXPECT_EQ(number(report, "dexels"), 400.0 * 400.0 + 400.0 * 200.0 + 200.0 * 400.0);
  EXPECT_GT(number(report, "intervals"), 0.0);
  EXPECT_GT(number(report, "bytes_per_dexel"), 0.0);

  const double stock = number(report, "stock_volume_mm3");
  const double removed = number(report, "removed_volume_mm3");
  const double final = number(report, "final_volume_mm3");
  EXPECT_NEAR(stock, 500000.0, 500000.0 * 1e-12);  // the box fits the lattice exactly
  EXPECT_NEAR(removed, kPocketRemovedMm3, kPocketRemovedMm3 * 1e-3);
  EXPECT_NEAR(final, stock - removed, stock * 1e-6);

  const boost::json::object& timings = report.at("timings_ms").as_object();
  for (const char* key : {"load", "setup", "cut", "total"}) {
    EXPECT_GE(number(timings, key), 0.0) << key;
  }
  EXPECT_GE(number(timings, "total"), number(timings, "cut"));
  // Nothing asked for the surface: it is not meshed, and the report says what ran.
  EXPECT_FALSE(report.contains("mesh"));
  EXPECT_FALSE(timings.contains("mesh"));
  const boost::json::object& parts = report.at("parts").as_object();
  EXPECT_TRUE(parts.at("cut").as_bool());
  EXPECT_FALSE(parts.at("mesh").as_bool());
  EXPECT_FALSE(parts.at("topography").as_bool());
  EXPECT_FALSE(parts.at("render").as_bool());
}

TEST_F(CliSimulate, ThreadCountDoesNotChangeTheVolumes) {
  boost::json::object reports[2];
  for (int threads = 1; threads <= 2; ++threads) {
    const fs::path report_path = path("threads" + std::to_string(threads) + ".json");
    const CliRun run = dextwin("simulate " + quoted(scene("pocket.json")) + " --report " +
                               quoted(report_path.string()) + " --resolution 0.25 --threads " +
                               std::to_string(threads));
    ASSERT_EQ(run.exit_code, 0) << run.err;
    ASSERT_TRUE(parseObject(readText(report_path), reports[threads - 1]));
    ASSERT_TRUE(hasReportKeys(reports[threads - 1]));
    EXPECT_EQ(number(reports[threads - 1], "threads"), threads);
  }
  // Bit for bit: the serialised numbers are the same text.
  for (const char* key : {"stock_volume_mm3", "removed_volume_mm3", "final_volume_mm3", "intervals",
                          "dexels", "moves_applied"}) {
    EXPECT_EQ(number(reports[0], key), number(reports[1], key)) << key;
    EXPECT_EQ(boost::json::serialize(reports[0].at(key)),
              boost::json::serialize(reports[1].at(key)))
        << key;
  }
  for (const char* key : {"removed_volume_by_grid_mm3", "final_volume_by_grid_mm3"}) {
    ASSERT_TRUE(reports[0].contains(key) && reports[1].contains(key)) << key;
    EXPECT_EQ(boost::json::serialize(reports[0].at(key)),
              boost::json::serialize(reports[1].at(key)))
        << key;
  }
}

TEST_F(CliSimulate, BadSceneExitsTwoAndNamesTheField) {
  std::string text = readText(scene("scallops.json"));
  const std::string good = "\"radius_mm\": 5";
  const std::size_t at = text.find(good);
  ASSERT_NE(at, std::string::npos) << "scallops.json no longer has " << good;
  text.replace(at, good.size(), "\"radius_mm\": -5");
  const fs::path bad = path("bad radius.json");  // a space, to test the quoting too
  std::ofstream(bad) << text;

  const CliRun run = dextwin("simulate " + quoted(bad.string()) + " --report " +
                             quoted(path("unused.json").string()));
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("tools[0].ball_end_mill.radius_mm"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("-5"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find(bad.string()), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(path("unused.json"))) << "no report for a refused scene";
}

TEST_F(CliSimulate, MalformedSceneExitsTwo) {
  const fs::path bad = path("truncated.json");
  const std::string text = readText(scene("pocket.json"));
  std::ofstream(bad) << text.substr(0, text.size() / 2);
  const CliRun run = dextwin("simulate " + quoted(bad.string()) + " --report -");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("does not match dextwin.v1.Scene"), std::string::npos) << run.err;
  EXPECT_EQ(run.out, "");
}

TEST_F(CliSimulate, MissingSceneFileExitsNonZero) {
  const fs::path missing = path("no-such-scene.json");
  const CliRun run = dextwin("simulate " + quoted(missing.string()) + " --report -");
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.err.find(missing.string()), std::string::npos) << run.err;
  EXPECT_EQ(run.out, "");
}

TEST_F(CliSimulate, ReportDashPrintsJsonToStdout) {
  const CliRun run =
      dextwin("simulate " + quoted(scene("scallops.json")) + " --report - --resolution 1");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  boost::json::object report;
  ASSERT_TRUE(parseObject(run.out, report));
  ASSERT_TRUE(hasReportKeys(report));
  EXPECT_EQ(number(report, "resolution_mm"), 1.0);
  EXPECT_EQ(number(report, "moves"), 41.0);
  EXPECT_NEAR(number(report, "stock_volume_mm3"), 300000.0, 1e-6);  // 100 x 60 x 50, 1 mm lattice
  EXPECT_GT(number(report, "removed_volume_mm3"), 0.0);
}

TEST_F(CliSimulate, RejectsBadOptions) {
  for (const char* options :
       {"--resolution -1", "--resolution 0", "--threads 0", "--grid-offset 1.5"}) {
    SCOPED_TRACE(options);
    const CliRun run =
        dextwin("simulate " + quoted(scene("pocket.json")) + " --report - " + options);
    EXPECT_NE(run.exit_code, 0);
    EXPECT_FALSE(run.err.empty());
    EXPECT_EQ(run.out, "");
  }
}

// --image draws the result headless (llvmpipe here): the report's render section says how, and
// the file is the image asked for. At one sample the metal look is shaded deferred, the tool view
// forward; --shading chooses, and a deferred multisampled frame is refused before any work.
TEST_F(CliSimulate, ImageReportsItsShadingPathAndWritesThePng) {
  struct Case {
    const char* options;
    const char* shading;
  };
  for (const Case& c :
       {Case{"--mode metal --samples 1", "deferred"}, Case{"--mode tool --samples 1", "forward"},
        Case{"--mode metal --samples 1 --shading forward", "forward"},
        Case{"--mode tool --samples 1 --shading deferred", "deferred"},
        Case{"--mode metal --samples 4", "forward"}}) {
    SCOPED_TRACE(c.options);
    const fs::path image = path("pocket.png");
    fs::remove(image);
    const CliRun run = dextwin("simulate " + quoted(scene("pocket.json")) +
                               " --resolution 0.5 --width 96 --height 54 --image " +
                               quoted(image.string()) + " " + c.options + " --report -");
    ASSERT_EQ(run.exit_code, 0) << run.err;
    boost::json::object report;
    ASSERT_TRUE(parseObject(run.out, report));
    const boost::json::value* r = report.if_contains("render");
    ASSERT_TRUE(r != nullptr && r->is_object()) << run.out;
    const boost::json::object& render = r->as_object();
    ASSERT_TRUE(render.contains("shading")) << run.out;
    EXPECT_EQ(render.at("shading").as_string(), c.shading);
    EXPECT_GT(number(render, "triangles_drawn"), 0.0);
    const std::string png = readText(image);
    ASSERT_GE(png.size(), 8u);
    EXPECT_EQ(png.substr(1, 3), "PNG");
  }
}

// The analysis views report their colour ramp's range, for a legend: the turned part's Ra (its
// report's mean over the profiles) sits inside the roughness legend, the patch's heights inside
// the height legend.
TEST_F(CliSimulate, AnalysisViewsReportTheirLegend) {
  for (const char* mode : {"roughness", "height"}) {
    SCOPED_TRACE(mode);
    const CliRun run = dextwin("simulate " + quoted(scene("turning.json")) +
                               " --resolution 0.5 --width 64 --height 36 --samples 1 --image " +
                               quoted(path("t.png").string()) + " --mode " + mode + " --report -");
    ASSERT_EQ(run.exit_code, 0) << run.err;
    boost::json::object report;
    ASSERT_TRUE(parseObject(run.out, report));
    const boost::json::object& render = report.at("render").as_object();
    ASSERT_TRUE(render.contains("legend")) << run.out;
    const boost::json::object& legend = render.at("legend").as_object();
    const double lo = number(legend, "min_um"), hi = number(legend, "max_um");
    ASSERT_LT(lo, hi);
    if (std::string(mode) == "roughness") {
      EXPECT_EQ(lo, 0.0);
      const double ra = number(report.at("roughness").as_array().at(0).as_object(), "Ra_um");
      EXPECT_GT(ra, lo);
      EXPECT_LT(ra, hi);
    } else {
      EXPECT_LT(lo, 0.0);
      EXPECT_GT(hi, 0.0);
    }
  }
}

TEST_F(CliSimulate, DeferredShadingOfAMultisampledImageIsRefusedBeforeAnyWork) {
  const CliRun run =
      dextwin("simulate " + quoted(scene("pocket.json")) + " --image " +
              quoted(path("x.png").string()) + " --shading deferred --samples 4 --report -");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("--shading deferred needs --samples 1 (got 4)"), std::string::npos)
      << run.err;
  EXPECT_EQ(run.out, "");
  EXPECT_FALSE(fs::exists(path("x.png")));
  const CliRun bad = dextwin("simulate " + quoted(scene("pocket.json")) + " --image " +
                             quoted(path("x.png").string()) + " --shading tiled --report -");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("--shading"), std::string::npos) << bad.err;
}

TEST_F(CliSimulate, UnwritableReportExitsOne) {
  const fs::path report_path = path("no-such-dir") / "report.json";
  const CliRun run = dextwin("simulate " + quoted(scene("pocket.json")) + " --report " +
                             quoted(report_path.string()) + " --resolution 2");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("cannot write the report"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find(report_path.string()), std::string::npos) << run.err;
}

// Merging off (a negative tolerance): every source move is cut as it is, no more and no fewer
// (the planner once added a zero-length move at the start of each chain: moves_applied 26).
TEST_F(CliSimulate, MergingOffAppliesEachMoveOnce) {
  const CliRun run = dextwin("simulate " + quoted(scene("pocket.json")) +
                             " --report - --resolution 1 --merge-tolerance -1");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  boost::json::object report;
  ASSERT_TRUE(parseObject(run.out, report));
  EXPECT_EQ(number(report, "moves"), 25.0);
  EXPECT_EQ(number(report, "moves_applied"), 25.0);
  EXPECT_EQ(number(report, "merged_moves"), 0.0);
}

// A scene's merge_tolerance_mm must be finite ("settings.merge_tolerance_mm: inf is not a finite
// number"); the option that overrides it is held to the same (NaN once wrote
// "merge_tolerance_mm":NaN, not JSON, and inf merged the whole zig-zag into one move).
TEST_F(CliSimulate, NonFiniteMergeToleranceIsRefused) {
  for (const char* value : {"nan", "inf", "-inf"}) {
    SCOPED_TRACE(value);
    const CliRun run = dextwin("simulate " + quoted(scene("pocket.json")) +
                               " --report - --resolution 1 --merge-tolerance " + value);
    EXPECT_NE(run.exit_code, 0);
    EXPECT_NE(run.err.find("merge"), std::string::npos) << run.err;
  }
}

// A spacing whose square overflows: refused with the option named, or a report that is JSON with
// finite volumes (1e308 once gave exit 0 and "stock_volume_mm3":NaN).
TEST_F(CliSimulate, HugeResolutionIsRefusedOrReportedFinite) {
  const CliRun run =
      dextwin("simulate " + quoted(scene("pocket.json")) + " --report - --resolution 1e308");
  if (run.exit_code != 0) {
    EXPECT_NE(run.err.find("resolution"), std::string::npos) << run.err;
    return;
  }
  boost::json::object report;
  ASSERT_TRUE(parseObject(run.out, report));
  EXPECT_TRUE(hasNumbers(report, {"stock_volume_mm3", "removed_volume_mm3", "final_volume_mm3"}));
}

// The mesh section of the report, and `--mesh` export in both formats.
const boost::json::object& meshOf(const boost::json::object& report) {
  return report.at("mesh").as_object();
}

// Reads a binary PLY's header: the vertex and face counts, and where the data starts.
struct PlyHeader {
  std::size_t vertices = 0, faces = 0, data_offset = 0;
  bool tags = false, normals = false;
};
PlyHeader readPlyHeader(const std::string& bytes) {
  PlyHeader h;
  const std::size_t end = bytes.find("end_header\n");
  if (end == std::string::npos) return h;
  h.data_offset = end + std::string("end_header\n").size();
  std::istringstream lines(bytes.substr(0, end));
  std::string line;
  while (std::getline(lines, line)) {
    std::istringstream words(line);
    std::string a, b, c;
    words >> a >> b >> c;
    if (a == "element" && b == "vertex") h.vertices = std::stoul(c);
    if (a == "element" && b == "face") h.faces = std::stoul(c);
    if (a == "property" && c == "tag") h.tags = true;
    if (a == "property" && c == "nx") h.normals = true;
  }
  return h;
}

TEST_F(CliSimulate, PocketMeshIsWatertightAndItsPlyHasEveryTriangle) {
  const fs::path report_path = path("pocket.json"), ply = path("pocket.ply");
  const CliRun run =
      dextwin("simulate " + quoted(scene("pocket.json")) + " --report " +
              quoted(report_path.string()) + " --resolution 0.5 --mesh " + quoted(ply.string()));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  boost::json::object report;
  ASSERT_TRUE(parseObject(readText(report_path), report));
  ASSERT_TRUE(report.contains("mesh"));
  EXPECT_TRUE(report.at("parts").at("mesh").as_bool());
  const boost::json::object& mesh = meshOf(report);
  ASSERT_TRUE(hasNumbers(mesh, {"triangles", "vertices", "volume_mm3", "chunks"}));
  EXPECT_TRUE(mesh.at("watertight").as_bool());
  EXPECT_EQ(number(mesh, "non_manifold_edges"), 0.0);
  // The mesh encloses what the dexels hold: within 1e-4 (measured 2.5e-5 at h = 0.5), and the
  // exact remaining volume 500000 - 48655.23 mm^3 within 1e-4 too.
  const double final = number(report, "final_volume_mm3");
  EXPECT_NEAR(number(mesh, "volume_mm3"), final, 1e-4 * final);
  EXPECT_NEAR(number(mesh, "volume_mm3"), 500000.0 - kPocketRemovedMm3, 1e-4 * final);
  EXPECT_TRUE(std::isfinite(number(report.at("timings_ms").as_object(), "mesh")));
  ASSERT_TRUE(mesh.at("area_mm2").is_array());
  double area = 0;
  for (const auto& a : mesh.at("area_mm2").as_array()) area += number(a.as_object(), "area_mm2");
  // Box faces 40000 mm^2 plus the pocket's walls (the floor replaces the top it removed).
  EXPECT_GT(area, 40000.0);

  const std::string bytes = readText(ply);
  const PlyHeader h = readPlyHeader(bytes);
  EXPECT_EQ(static_cast<double>(h.faces), number(mesh, "triangles"));
  // The PLY's vertices are split where faces meet at a sharp edge (the box's rims and corners,
  // the pocket's walls and floor): a few more than the welded mesh's (3 424, 2 %, at h = 0.5).
  EXPECT_GT(static_cast<double>(h.vertices), number(mesh, "vertices") + 8 * 2);
  EXPECT_LT(static_cast<double>(h.vertices), 1.05 * number(mesh, "vertices"));
  EXPECT_TRUE(h.tags);
  EXPECT_TRUE(h.normals);
  // Vertices: 6 floats; faces: a count byte, 3 indices and a tag.
  EXPECT_EQ(bytes.size(), h.data_offset + h.vertices * 24 + h.faces * 17);
}

TEST_F(CliSimulate, LodStlHasTheSimplifiedTriangles) {
  const fs::path report_path = path("lod.json"), stl = path("lod.stl");
  const CliRun run = dextwin("simulate " + quoted(scene("scallops.json")) + " --report " +
                             quoted(report_path.string()) + " --resolution 0.5 --lod 0.25 --mesh " +
                             quoted(stl.string()));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  boost::json::object report;
  ASSERT_TRUE(parseObject(readText(report_path), report));
  const boost::json::object& mesh = meshOf(report);
  ASSERT_TRUE(mesh.contains("lod"));
  const boost::json::object& lod = mesh.at("lod").as_object();
  ASSERT_TRUE(hasNumbers(
      lod, {"triangles", "target_error_mm", "estimated_error_mm", "triangle_ratio", "volume_mm3"}));
  EXPECT_EQ(number(lod, "target_error_mm"), 0.25);
  EXPECT_LE(number(lod, "estimated_error_mm"), 0.25);
  EXPECT_LT(number(lod, "triangles"), 0.2 * number(mesh, "triangles"));
  EXPECT_EQ(number(lod, "boundary_edges"), 0.0);  // seams stay closed
  EXPECT_NEAR(number(lod, "volume_mm3"), number(mesh, "volume_mm3"),
              1e-3 * number(mesh, "volume_mm3"));
  // Binary STL: an 80-byte header, a count, 50 bytes per triangle.
  const std::string bytes = readText(stl);
  ASSERT_GE(bytes.size(), 84u);
  EXPECT_NE(bytes.substr(0, 5), "solid");  // a text STL marker would mislead readers
  EXPECT_EQ(bytes.size(), 84 + 50 * static_cast<std::size_t>(number(lod, "triangles")));
}

TEST_F(CliSimulate, UnknownMeshExtensionExitsTwoBeforeAnyWork) {
  const fs::path report_path = path("unused.json");
  const CliRun run =
      dextwin("simulate " + quoted(scene("pocket.json")) + " --report " +
              quoted(report_path.string()) + " --mesh " + quoted(path("part.obj").string()));
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("part.obj"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find(".stl"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(report_path));
  EXPECT_FALSE(fs::exists(path("part.obj")));
}

TEST_F(CliSimulate, UnwritableMeshPathExitsOneAndNamesIt) {
  const fs::path target = path("no such dir") / "part.ply";
  const CliRun run = dextwin("simulate " + quoted(scene("pocket.json")) +
                             " --resolution 1 --mesh " + quoted(target.string()));
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find(target.string()), std::string::npos) << run.err;
}

TEST_F(CliSimulate, TurningReportsRoughnessChatterAndTheRevolvedCut) {
  // The standard turning scene at h = 0.5 (the micro-topography does not depend on h): Ra 0.787
  // µm within 1 % (the 0.5 µm modes move it by under 0.1 %), Rt at least the vibration-free
  // 3.068 µm and at most 3.068 + 2 x (0.5 + 0.5) µm, the first mode found within 0.1 %, the
  // display patch flagged as aliasing the 0.14 mm feed marks, and the turned Ø100 x 100 part's
  // mesh closed with its exact volume within 1e-4.
  const fs::path report_path = path("turning.json");
  const CliRun run = dextwin("simulate " + quoted(scene("turning.json")) + " --report " +
                             quoted(report_path.string()) + " --resolution 0.5 --mesh-report");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  boost::json::object report;
  ASSERT_TRUE(parseObject(readText(report_path), report));
  ASSERT_TRUE(report.contains("roughness"));
  const boost::json::array& roughness = report.at("roughness").as_array();
  ASSERT_EQ(roughness.size(), 1u);
  const boost::json::object& r = roughness[0].as_object();
  EXPECT_EQ(r.at("patch").as_string(), "turned surface");
  ASSERT_TRUE(hasNumbers(r, {"Ra_um", "Rq_um", "Rz_um", "Rt_um", "Sa_um", "Sz_um", "cutoff_mm",
                             "chatter_frequency_hz", "chatter_wavelength_mm"}));
  EXPECT_NEAR(number(r, "Ra_um"), 0.787, 0.01 * 0.787);
  // The local Ra map: 16 angles over the pass, its range around the face's Ra (the largest
  // where the nose enters and leaves the pass).
  ASSERT_TRUE(r.contains("local_ra")) << boost::json::serialize(r);
  const boost::json::object& local = r.at("local_ra").as_object();
  EXPECT_EQ(number(local, "rows"), 16.0);
  EXPECT_GT(number(local, "cols"), 100.0);
  EXPECT_LT(number(local, "min_um"), number(r, "Ra_um"));
  EXPECT_GT(number(local, "max_um"), number(r, "Ra_um"));
  EXPECT_GT(number(local, "min_um"), 0.0);
  const boost::json::array& profiles = r.at("per_profile").as_array();
  ASSERT_EQ(profiles.size(), 8u);  // one per traced angle, each with the scallop's Ra
  for (const auto& p : profiles) EXPECT_NEAR(number(p.as_object(), "Ra_um"), 0.787, 0.02 * 0.787);
  EXPECT_GE(number(r, "Rt_um"), 3.068 * 0.99);
  EXPECT_LE(number(r, "Rt_um"), 3.068 + 2.0);
  EXPECT_EQ(number(r, "cutoff_mm"), 0.8);  // ISO 4288 for a 0.14 mm spacing
  const double f = number(r, "chatter_frequency_hz");
  EXPECT_TRUE(std::abs(f - 91.93) < 0.001 * 91.93 || std::abs(f - 117.83) < 0.001 * 117.83) << f;
  EXPECT_TRUE(r.at("patch_aliases_feed_marks").as_bool());
  const boost::json::object& pass = report.at("turning").as_array()[0].as_object();
  EXPECT_EQ(pass.at("dexel_form").as_string(), "revolved profile");
  EXPECT_NEAR(number(pass, "cutting_time_s"), 100 / 0.14 / (1400 / 60.0), 1e-9);
  const boost::json::object& mesh = meshOf(report);
  EXPECT_TRUE(mesh.at("watertight").as_bool());
  const double exact = 3.14159265358979 * 2500 * 100;
  EXPECT_NEAR(number(mesh, "volume_mm3"), exact, 1e-4 * exact);
}

TEST_F(CliSimulate, GrindingReportsEachZoneWithItsWheel) {
  // The standard grinding scene at h = 0.25: three roughness entries, coarse to fine by Ra; the
  // medium zone's 23.7 Hz vibration found within 1 %; the cut area of each wheel near its zone's
  // (2 pi 29.5 mm x about 40 mm for zones 1 and 3, more for zone 2 with its shoulders).
  const fs::path report_path = path("grinding.json");
  const CliRun run = dextwin("simulate " + quoted(scene("grinding.json")) + " --report " +
                             quoted(report_path.string()) + " --resolution 0.25");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  boost::json::object report;
  ASSERT_TRUE(parseObject(readText(report_path), report));
  const boost::json::array& roughness = report.at("roughness").as_array();
  ASSERT_EQ(roughness.size(), 3u);
  std::vector<double> ra;
  for (const auto& v : roughness) {
    const boost::json::object& r = v.as_object();
    EXPECT_EQ(r.at("process_kind").as_string(), "grinding");
    ASSERT_TRUE(hasNumbers(r, {"Ra_um", "Rq_um", "Rz_um", "Rt_um", "Sa_um", "Sz_um"}));
    ra.push_back(number(r, "Ra_um"));
  }
  EXPECT_GT(ra[0], ra[1]);
  EXPECT_GT(ra[1], ra[2]);
  const boost::json::object& medium = roughness[1].as_object();
  ASSERT_TRUE(medium.contains("chatter_frequency_hz"));
  EXPECT_NEAR(number(medium, "chatter_frequency_hz"), 23.7, 0.01 * 23.7);
  EXPECT_FALSE(roughness[0].as_object().contains("chatter_frequency_hz"));
  const boost::json::array& passes = report.at("grinding").as_array();
  ASSERT_EQ(passes.size(), 3u);
  EXPECT_EQ(passes[0].as_object().at("dexel_form").as_string(), "revolved wheel profile");
  std::map<std::int64_t, double> area;
  for (const auto& v : report.at("surface_area_mm2").as_array()) {
    const boost::json::object& a = v.as_object();
    if (a.contains("tool_id")) area[a.at("tool_id").as_int64()] = number(a, "area_mm2");
  }
  ASSERT_EQ(area.size(), 3u);
  const double zone = 2 * 3.14159265358979 * 29.5 * 40;
  EXPECT_NEAR(area[1], zone, 0.03 * zone);
  EXPECT_NEAR(area[3], zone, 0.03 * zone);
  EXPECT_GT(area[2], area[1]);
}

TEST_F(CliSimulate, BroachingReportsTheTeethAndTheVibration) {
  // The standard broaching scene at h = 0.25: the slot's surfaces carry several finishing teeth
  // (the jitter shares the flanks), the 180 Hz mode is found within 1 %, the patch's tooth shares
  // add up to 1, and the part stays closed.
  const fs::path report_path = path("broaching.json");
  const CliRun run = dextwin("simulate " + quoted(scene("broaching.json")) + " --report " +
                             quoted(report_path.string()) + " --resolution 0.25 --mesh-report");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  boost::json::object report;
  ASSERT_TRUE(parseObject(readText(report_path), report));
  const boost::json::object& r = report.at("roughness").as_array()[0].as_object();
  EXPECT_EQ(r.at("process_kind").as_string(), "broaching");
  ASSERT_TRUE(hasNumbers(r, {"Ra_um", "Rz_um", "chatter_frequency_hz"}));
  EXPECT_NEAR(number(r, "chatter_frequency_hz"), 180.0, 1.8);
  const boost::json::object& pass = report.at("broaching").as_array()[0].as_object();
  double share = 0;
  for (const auto& v : pass.at("patch_tooth_shares").as_array()) {
    share += number(v.as_object(), "share");
  }
  EXPECT_NEAR(share, 1.0, 1e-9);
  int teeth = 0;
  for (const auto& v : report.at("surface_area_mm2").as_array()) {
    if (v.as_object().contains("tooth_id")) ++teeth;
  }
  EXPECT_GE(teeth, 4);
  EXPECT_TRUE(meshOf(report).at("watertight").as_bool());
}

// --patches on the standard turning scene: the display patch as a 359 x 1000 float image with
// its parametrisation, the eight roughness profiles as CSV, both named in the report; EXR and
// TIFF hold the same values bit for bit.
TEST_F(CliSimulate, TurningPatchesAreWrittenAsImagesAndProfiles) {
  sim::HeightPatch patches[2];
  for (int k = 0; k < 2; ++k) {
    const std::string format = k == 0 ? "exr" : "tiff";
    SCOPED_TRACE(format);
    const fs::path report_path = path("turning_" + format + ".json");
    const fs::path dir = path("patches " + format) / "nested";  // created, spaces and all
    const CliRun run = dextwin("simulate " + quoted(scene("turning.json")) + " --report " +
                               quoted(report_path.string()) + " --resolution 0.5 --patches " +
                               quoted(dir.string()) + " --patch-format " + format);
    ASSERT_EQ(run.exit_code, 0) << run.err;
    boost::json::object report;
    ASSERT_TRUE(parseObject(readText(report_path), report));
    ASSERT_TRUE(report.contains("patch_files"));
    const boost::json::array& files = report.at("patch_files").as_array();
    ASSERT_EQ(files.size(), 1u);
    const boost::json::object& f = files[0].as_object();
    const fs::path image = dir / (k == 0 ? "turned surface.exr" : "turned surface.tif");
    const fs::path csv = dir / "turned surface_profiles.csv";
    EXPECT_EQ(f.at("patch").as_string(), "turned surface");
    EXPECT_EQ(f.at("format").as_string(), format);
    EXPECT_EQ(f.at("image").as_string(), image.string());
    EXPECT_EQ(f.at("profiles").as_string(), csv.string());
    EXPECT_GE(number(report.at("timings_ms").as_object(), "patch_export"), 0.0);

    const boost::json::object& r = report.at("roughness").as_array()[0].as_object();
    const double bound =
        number(report.at("turning").as_array()[0].as_object(), "form_error_bound_um");
    auto patch = sim::readPatchImage(image.string());
    ASSERT_TRUE(patch.ok()) << patch.error().message;
    EXPECT_EQ(patch->name, "turned surface");
    EXPECT_EQ(patch->kind, sim::PatchParametrisation::Cylindrical);
    ASSERT_EQ(patch->rows, 359);
    ASSERT_EQ(patch->cols, 1000);
    EXPECT_EQ(number(r, "patch_rows"), 359.0);
    EXPECT_EQ(number(r, "patch_cols"), 1000.0);
    EXPECT_EQ(patch->nominal_radius_mm, 50.0);
    EXPECT_EQ(patch->u0_mm, 0.0);
    EXPECT_EQ(patch->u1_mm, 100.0);
    // Finite µm offsets: their largest magnitude is what the report's form bound measured on
    // them (the display patch holds the nose's entry, beyond the profiles), and they span at
    // least the profiles' Rt.
    float lo = patch->offsets_um[0], hi = lo, largest = 0;
    for (const float h : patch->offsets_um) {
      ASSERT_TRUE(std::isfinite(h));
      lo = std::min(lo, h);
      hi = std::max(hi, h);
      largest = std::max(largest, std::abs(h));
    }
    EXPECT_GT(largest, 0.0f);
    EXPECT_LE(largest, bound * (1 + 1e-12));
    EXPECT_GE(hi - lo, number(r, "Rt_um"));
    EXPECT_LE(hi - lo, 2 * bound);
    patches[k] = std::move(patch).value();

    // The profiles: 8 of 6 cut-offs at 500 samples a feed mark, one row a sample.
    const double spacing = number(r, "profile_spacing_mm");
    const auto per_profile =
        static_cast<std::size_t>(6 * std::lround(number(r, "cutoff_mm") / spacing));
    const std::size_t rows = static_cast<std::size_t>(number(r, "profiles")) * per_profile;
    EXPECT_EQ(rows, 8u * 17142u);
    EXPECT_EQ(number(f, "profile_rows"), static_cast<double>(rows));
    const std::string text = readText(csv);
    EXPECT_EQ(static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')), rows + 1);
    auto traces = sim::readProfilesCsv(csv.string());
    ASSERT_TRUE(traces.ok()) << traces.error().message;
    ASSERT_EQ(traces->size(), 8u);
    for (const sim::ProfileTrace& t : *traces) {
      SCOPED_TRACE(t.label);
      ASSERT_EQ(t.heights_um.size(), per_profile);
      EXPECT_NEAR(t.spacing_mm, spacing, 1e-15);
      const auto [pl, ph] = std::minmax_element(t.heights_um.begin(), t.heights_um.end());
      EXPECT_TRUE(std::isfinite(*pl) && std::isfinite(*ph));
      // Unfiltered: the scallop and the two 0.5 µm modes, within Rt0 + 2 x (0.5 + 0.5) µm.
      EXPECT_GT(*ph - *pl, 3.068 * 0.99);
      EXPECT_LE(*ph - *pl, 3.068 + 2.0);
      EXPECT_LE(std::max(std::abs(*pl), std::abs(*ph)), bound);
    }
  }
  EXPECT_EQ(patches[0].offsets_um, patches[1].offsets_um);  // EXR and TIFF: the same floats
}

TEST_F(CliSimulate, BadPatchFormatIsRefusedBeforeAnyWork) {
  const fs::path report_path = path("unused.json"), dir = path("patches");
  const CliRun run = dextwin("simulate " + quoted(scene("turning.json")) + " --report " +
                             quoted(report_path.string()) + " --patches " + quoted(dir.string()) +
                             " --patch-format png");
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.err.find("png"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(report_path));
  EXPECT_FALSE(fs::exists(dir));
}

TEST_F(CliSimulate, UnwritablePatchDirectoryExitsOneAndNamesIt) {
  const fs::path blocker = path("a file");
  std::ofstream(blocker) << "not a directory\n";
  const fs::path dir = blocker / "patches";
  const CliRun run = dextwin("simulate " + quoted(scene("turning.json")) +
                             " --report - --resolution 2 --patches " + quoted(dir.string()));
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find(dir.string()), std::string::npos) << run.err;
  EXPECT_EQ(run.out, "");
}

}  // namespace
}  // namespace dextwin::cli
