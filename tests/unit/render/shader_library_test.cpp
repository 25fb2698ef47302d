// shader_library: built-in fallback, includes and line mapping, feature variants and their cache,
// hot reload that keeps the last good program, and the parameter list of a program.
#include "dextwin/render/shader_library.h"

#include "dextwin/render/builtin_shaders.h"
#include "dextwin/render/offscreen_target.h"
#include "gl_object.h"
#include "gl_test.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

namespace dextwin::render {
namespace {

namespace fs = std::filesystem;

// A fresh directory under the system's temporary one, removed with everything in it at the end.
// write() moves each file's modification time one second past the last one it set, so every
// write is a change however coarse the file system's clock is.
class TempDir {
 public:
  TempDir() {
    std::random_device random;
    path_ = fs::temp_directory_path() /
            ("dextwin-shader-test-" + std::to_string(random()) + "-" + std::to_string(random()));
    fs::create_directories(path_);
    stamp_ = fs::file_time_type::clock::now();
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const fs::path& path() const { return path_; }
  void write(const std::string& name, const std::string& text) {
    const fs::path file = path_ / name;
    fs::create_directories(file.parent_path());
    {
      std::ofstream out(file, std::ios::binary | std::ios::trunc);
      out << text;
    }
    touch(name);
  }
  void touch(const std::string& name) {
    stamp_ += std::chrono::seconds(1);
    fs::last_write_time(path_ / name, stamp_);
  }
  void remove(const std::string& name) { fs::remove(path_ / name); }

 private:
  fs::path path_;
  fs::file_time_type stamp_;
};

// Line 4 is the one the hot-reload test breaks.
std::string fillFrag(const std::string& colour) {
  return "#version 430 core\n"
         "out vec4 colour;\n"
         "void main() {\n"
         "  colour = " +
         colour +
         ";\n"
         "}\n";
}

constexpr const char* kRedOrGreenFrag = R"(#version 430 core
out vec4 colour;
void main() {
#ifdef RED
  colour = vec4(1.0, 0.0, 0.0, 1.0);
#else
  colour = vec4(0.0, 1.0, 0.0, 1.0);
#endif
}
)";

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

bool has(const std::string& text, const std::string& what) {
  return text.find(what) != std::string::npos;
}

class ShaderLibraryGl : public test::GlTest {
 protected:
  // The colour `program` draws, as RGBA8 (a 2x2 single-sample target, its top-left pixel).
  std::array<int, 4> draw(GLuint program) {
    Result<OffscreenTarget> target = OffscreenTarget::create({2, 2, 1, ColorFormat::Rgba8});
    EXPECT_TRUE(target.ok()) << target.error().message;
    if (!target.ok()) return {-1, -1, -1, -1};
    const VertexArray vao = VertexArray::create();
    target->bindForDrawing();
    glClearColor(0, 0, 0, 0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glUseProgram(program);
    glBindVertexArray(vao.get());
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glBindVertexArray(0);
    glUseProgram(0);
    std::vector<std::uint8_t> pixels;
    target->readRgba8(pixels);
    EXPECT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));
    return {pixels[0], pixels[1], pixels[2], pixels[3]};
  }

  TempDir dir_;
};

using Rgba = std::array<int, 4>;

// Without a logger the library makes one without sinks (expanding needs no context).
TEST(ShaderLibrary, ANullLoggerIsOneWithoutSinks) {
  const std::optional<std::string_view> builtin = builtinShader("common.glsl");
  ASSERT_TRUE(builtin.has_value());
  const ShaderLibrary quiet({}, nullptr);
  Result<std::string> text = quiet.expandedSource("common.glsl", {});
  ASSERT_TRUE(text.ok()) << text.error().message;
  EXPECT_EQ(*text, std::string(*builtin));
}

TEST_F(ShaderLibraryGl, FallsBackToTheBuiltInCopyWhereAFileIsMissing) {
  const std::optional<std::string_view> builtin = builtinShader("common.glsl");
  ASSERT_TRUE(builtin.has_value());
  // No directory at all, and an empty one: the built-in text, unchanged (it has no #version).
  {
    const ShaderLibrary none({}, log().logger());
    Result<std::string> text = none.expandedSource("common.glsl", {});
    ASSERT_TRUE(text.ok()) << text.error().message;
    EXPECT_EQ(*text, std::string(*builtin));
  }
  ShaderLibrary library({dir_.path()}, log().logger());
  Result<std::string> text = library.expandedSource("common.glsl", {});
  ASSERT_TRUE(text.ok()) << text.error().message;
  EXPECT_EQ(*text, std::string(*builtin));

  // A program of test files that includes the built-in common.glsl: UNIT_HEIGHT 2 and
  // UNIT_SLOPE_MOMENTS 3 (scaled by 1/4), kPi / 4 = 0.785: 127.5, 191.25, 200.3 of 255.
  dir_.write("fill.vert", test::kFullScreenTriangleVertex);
  dir_.write("units.frag", fillFrag("vec4(float(UNIT_HEIGHT) * 0.25, "
                                    "float(UNIT_SLOPE_MOMENTS) * 0.25, kPi / 4.0, 1.0)")
                               .insert(18, "#include \"common.glsl\"\n"));
  const ProgramSpec spec{"units", "fill.vert", "units.frag", ""};
  Result<GLuint> program = library.program(spec, {});
  ASSERT_TRUE(program.ok()) << program.error().message;
  Rgba c = draw(*program);
  EXPECT_NEAR(c[0], 127.5, 0.5);
  EXPECT_NEAR(c[1], 191.25, 0.75);
  EXPECT_NEAR(c[2], 200.3, 0.7);
  EXPECT_EQ(c[3], 255);
  // Another variant reads it again: still logged once.
  ASSERT_TRUE(library.program(spec, {"OTHER"}).ok());
  EXPECT_EQ(count(log().text(), "shader file 'common.glsl': built-in copy"), 1u) << log().text();
  EXPECT_TRUE(log().contains("shader file 'units.frag': " + (dir_.path() / "units.frag").string()));

  // A copy appearing in the directory replaces the built-in one (UNIT_HEIGHT 1: 63.75) ...
  dir_.write("common.glsl",
             "#define UNIT_HEIGHT 1\n#define UNIT_SLOPE_MOMENTS 3\n"
             "const float kPi = 3.14159265358979;\n");
  ReloadReport report = library.reloadChanged();
  EXPECT_EQ(report.changed_files, std::vector<std::string>{"common.glsl"});
  EXPECT_EQ(report.programs_rebuilt, 2);
  EXPECT_TRUE(report.errors.empty());
  c = draw(*library.program(spec, {}));
  EXPECT_NEAR(c[0], 63.75, 0.75);
  EXPECT_TRUE(
      log().contains("shader file 'common.glsl': " + (dir_.path() / "common.glsl").string()));
  // ... and removing it falls back again.
  dir_.remove("common.glsl");
  report = library.reloadChanged();
  EXPECT_EQ(report.changed_files, std::vector<std::string>{"common.glsl"});
  c = draw(*library.program(spec, {}));
  EXPECT_NEAR(c[0], 127.5, 0.5);
  EXPECT_EQ(count(log().text(), "shader file 'common.glsl': built-in copy"), 2u);

  // A name in neither place.
  Result<GLuint> missing = library.program({"missing", "fill.vert", "nope.frag", ""}, {});
  ASSERT_FALSE(missing.ok());
  EXPECT_TRUE(has(missing.error().message, "'nope.frag'")) << missing.error().message;
  EXPECT_TRUE(has(missing.error().message, dir_.path().string())) << missing.error().message;
}

TEST_F(ShaderLibraryGl, ExpandsIncludesOnceWithFeaturesAfterVersion) {
  dir_.write("lib/a.glsl", "// a\n#include \"lib/b.glsl\"\nfloat fromA() { return fromB(); }\n");
  dir_.write("lib/b.glsl", "float fromB() { return 0.5; }\n");
  dir_.write("main.frag",
             "#version 430 core\n#include \"lib/a.glsl\"\n  #  include \"lib/b.glsl\"\n"
             "out vec4 colour;\nvoid main() { colour = vec4(fromA()); }\n");
  ShaderLibrary library({dir_.path()}, log().logger());
  Result<std::string> text = library.expandedSource("main.frag", {"ZETA", "ALPHA"});
  ASSERT_TRUE(text.ok()) << text.error().message;
  EXPECT_EQ(*text,
            "#version 430 core\n"
            "#define ALPHA 1\n#define ZETA 1\n#line 2 0\n"
            "#line 1 1\n"
            "// a\n"
            "#line 1 2\n"
            "float fromB() { return 0.5; }\n"
            "#line 3 1\n"
            "float fromA() { return fromB(); }\n"
            "#line 3 0\n"
            "// #include \"lib/b.glsl\": already included\n"
            "out vec4 colour;\nvoid main() { colour = vec4(fromA()); }\n");
  EXPECT_EQ(count(*text, "float fromB()"), 1u);

  // The compiled program draws 0.5 (127.5 of 255).
  dir_.write("fill.vert", test::kFullScreenTriangleVertex);
  Result<GLuint> program = library.program({"main", "fill.vert", "main.frag", ""}, {});
  ASSERT_TRUE(program.ok()) << program.error().message;
  EXPECT_NEAR(draw(*program)[0], 127.5, 0.5);

  Result<std::string> bad = library.expandedSource("main.frag", {"RED-1"});
  ASSERT_FALSE(bad.ok());
  EXPECT_TRUE(has(bad.error().message, "'RED-1'")) << bad.error().message;
}

TEST_F(ShaderLibraryGl, CompileErrorsNameTheFileAndLine) {
  dir_.write("fill.vert", test::kFullScreenTriangleVertex);
  // Line 3 of the included file is broken.
  dir_.write("bad.glsl", "// bad\nfloat good() { return 1.0; }\nfloat bad() { return 1.0 +; }\n");
  dir_.write("inc.frag",
             "#version 430 core\n// two\n#include \"bad.glsl\"\nout vec4 colour;\n"
             "void main() { colour = vec4(bad()); }\n");
  // Line 6 of the stage file, after an include, is broken.
  dir_.write("ok.glsl", "float good() { return 1.0; }\n");
  dir_.write("after.frag",
             "#version 430 core\n#include \"ok.glsl\"\n\nout vec4 colour;\nvoid main() {\n"
             "  colour = vec4(good()) +;\n}\n");
  ShaderLibrary library({dir_.path()}, log().logger());
  Result<GLuint> inc = library.program({"inc", "fill.vert", "inc.frag", ""}, {"F"});
  ASSERT_FALSE(inc.ok());
  EXPECT_TRUE(has(inc.error().message, "bad.glsl:3:")) << inc.error().message;
  EXPECT_TRUE(has(inc.error().message, "shader 'inc [F]' (fragment)")) << inc.error().message;
  Result<GLuint> after = library.program({"after", "fill.vert", "after.frag", ""}, {});
  ASSERT_FALSE(after.ok());
  EXPECT_TRUE(has(after.error().message, "after.frag:6:")) << after.error().message;
  EXPECT_TRUE(log().contains("after.frag:6:"));
  // An include inside a false #ifdef: the preprocessor counts its skipped lines but ignores its
  // #line directives, so line 7 is still reported as line 7 only if #endif re-synchronises.
  dir_.write("skipped.frag",
             "#version 430 core\n#ifdef UNSET\n#include \"bad.glsl\"\n#endif\n"
             "out vec4 colour;\nvoid main() {\n  colour = vec4(1.0) +;\n}\n");
  Result<GLuint> skipped = library.program({"skipped", "fill.vert", "skipped.frag", ""}, {});
  ASSERT_FALSE(skipped.ok());
  EXPECT_TRUE(has(skipped.error().message, "skipped.frag:7:")) << skipped.error().message;
  // A stage file without #version: named before the driver sees it.
  dir_.write("bare.frag", "out vec4 colour;\nvoid main() { colour = vec4(1.0); }\n");
  Result<GLuint> bare = library.program({"bare", "fill.vert", "bare.frag", ""}, {});
  ASSERT_FALSE(bare.ok());
  EXPECT_TRUE(has(bare.error().message, "bare.frag: no #version line")) << bare.error().message;
}

TEST_F(ShaderLibraryGl, AnIncludeCycleIsAnErrorNamingTheChain) {
  dir_.write("c1.glsl", "#include \"c2.glsl\"\n");
  dir_.write("c2.glsl", "// c2\n#include \"c1.glsl\"\n");
  dir_.write("versioned.glsl", "#version 430 core\n");
  dir_.write("top.frag", "#version 430 core\n#include \"versioned.glsl\"\n");
  dir_.write("lost.frag", "#version 430 core\n\n#include \"lost.glsl\"\n");
  dir_.write("odd.frag", "#version 430 core\n#include <c1.glsl>\n");
  const ShaderLibrary library({dir_.path()}, log().logger());

  Result<std::string> cycle = library.expandedSource("c1.glsl", {});
  ASSERT_FALSE(cycle.ok());
  EXPECT_TRUE(
      has(cycle.error().message, "include cycle: c1.glsl -> c2.glsl -> c1.glsl (at c2.glsl:2)"))
      << cycle.error().message;

  Result<std::string> versioned = library.expandedSource("top.frag", {});
  ASSERT_FALSE(versioned.ok());
  EXPECT_TRUE(has(versioned.error().message, "versioned.glsl:1: #version in an included file"))
      << versioned.error().message;

  Result<std::string> lost = library.expandedSource("lost.frag", {});
  ASSERT_FALSE(lost.ok());
  EXPECT_TRUE(has(lost.error().message, "'lost.glsl'")) << lost.error().message;
  EXPECT_TRUE(has(lost.error().message, "included at lost.frag:3")) << lost.error().message;

  Result<std::string> odd = library.expandedSource("odd.frag", {});
  ASSERT_FALSE(odd.ok());
  EXPECT_TRUE(has(odd.error().message, "odd.frag:2: malformed #include <c1.glsl>"))
      << odd.error().message;

  Result<std::string> outside = library.expandedSource("../etc/passwd", {});
  ASSERT_FALSE(outside.ok());
  EXPECT_TRUE(has(outside.error().message, "'../etc/passwd'")) << outside.error().message;
}

TEST_F(ShaderLibraryGl, VariantsByFeatureAreCached) {
  dir_.write("fill.vert", test::kFullScreenTriangleVertex);
  dir_.write("rg.frag", kRedOrGreenFrag);
  ShaderLibrary library({dir_.path()}, log().logger());
  const ProgramSpec spec{"rg", "fill.vert", "rg.frag", ""};
  Result<GLuint> green = library.program(spec, {});
  Result<GLuint> red = library.program(spec, {"RED"});
  ASSERT_TRUE(green.ok()) << green.error().message;
  ASSERT_TRUE(red.ok()) << red.error().message;
  EXPECT_NE(*green, *red);
  EXPECT_EQ(draw(*green), (Rgba{0, 255, 0, 255}));
  EXPECT_EQ(draw(*red), (Rgba{255, 0, 0, 255}));
  // Cache hits: the same names, no new compile logged.
  const std::size_t compiles = count(log().text(), "compiled program 'rg'");
  EXPECT_EQ(compiles, 2u);
  EXPECT_EQ(*library.program(spec, {}), *green);
  EXPECT_EQ(*library.program(spec, {"RED"}), *red);
  EXPECT_EQ(count(log().text(), "compiled program 'rg'"), compiles);
  EXPECT_TRUE(log().contains("compiled program 'rg' (features: RED) in ")) << log().text();
  EXPECT_TRUE(log().contains("compiled program 'rg' (features: none) in "));

  for (const char* bad : {"RED-1", "1RED", "GL_RED", "RE__D", ""}) {
    Result<GLuint> rejected = library.program(spec, {bad});
    ASSERT_FALSE(rejected.ok()) << bad;
    EXPECT_TRUE(has(rejected.error().message, "feature '" + std::string(bad) + "'"))
        << rejected.error().message;
  }
  Result<GLuint> no_vertex = library.program({"nv", "", "rg.frag", ""}, {});
  ASSERT_FALSE(no_vertex.ok());
  EXPECT_TRUE(has(no_vertex.error().message, "ProgramSpec::vertex is empty"));
}

TEST_F(ShaderLibraryGl, HotReloadWithABrokenShaderKeepsRenderingAndReportsTheError) {
  dir_.write("fill.vert", test::kFullScreenTriangleVertex);
  dir_.write("fill.frag", fillFrag("vec4(0.0, 1.0, 0.0, 1.0)"));
  ShaderLibrary library({dir_.path()}, log().logger());
  const ProgramSpec spec{"fill", "fill.vert", "fill.frag", ""};
  Result<GLuint> first = library.program(spec, {});
  ASSERT_TRUE(first.ok()) << first.error().message;
  EXPECT_EQ(draw(*first), (Rgba{0, 255, 0, 255}));

  ReloadReport report = library.reloadChanged();  // nothing changed
  EXPECT_TRUE(report.changed_files.empty());
  EXPECT_EQ(report.programs_rebuilt, 0);
  EXPECT_TRUE(report.errors.empty());

  // A new colour is picked up.
  dir_.write("fill.frag", fillFrag("vec4(1.0, 0.0, 0.0, 1.0)"));
  report = library.reloadChanged();
  EXPECT_EQ(report.changed_files, std::vector<std::string>{"fill.frag"});
  EXPECT_EQ(report.programs_rebuilt, 1);
  EXPECT_TRUE(report.errors.empty());
  Result<GLuint> red = library.program(spec, {});
  ASSERT_TRUE(red.ok());
  EXPECT_EQ(draw(*red), (Rgba{255, 0, 0, 255}));

  // Broken on line 4: reported with file and line; the red program stays.
  dir_.write("fill.frag", fillFrag("vec4(0.0, 0.0, 1.0, 1.0) +"));
  report = library.reloadChanged();
  EXPECT_EQ(report.changed_files, std::vector<std::string>{"fill.frag"});
  EXPECT_EQ(report.programs_rebuilt, 0);
  ASSERT_EQ(report.errors.size(), 1u);
  EXPECT_TRUE(has(report.errors[0].message, "fill.frag:4:")) << report.errors[0].message;
  EXPECT_TRUE(log().contains("the last good program is kept"));
  Result<GLuint> kept = library.program(spec, {});
  ASSERT_TRUE(kept.ok()) << kept.error().message;
  EXPECT_EQ(*kept, *red);
  EXPECT_EQ(draw(*kept), (Rgba{255, 0, 0, 255}));
  // Reported once: the next check finds nothing new.
  report = library.reloadChanged();
  EXPECT_TRUE(report.changed_files.empty());
  EXPECT_TRUE(report.errors.empty());

  // Fixed: it recovers.
  dir_.write("fill.frag", fillFrag("vec4(0.0, 0.0, 1.0, 1.0)"));
  report = library.reloadChanged();
  EXPECT_EQ(report.programs_rebuilt, 1);
  EXPECT_TRUE(report.errors.empty());
  EXPECT_EQ(draw(*library.program(spec, {})), (Rgba{0, 0, 255, 255}));

  // Touched without a change: reported as changed, not recompiled.
  const std::size_t compiles = count(log().text(), "compiled program 'fill'");
  dir_.touch("fill.frag");
  report = library.reloadChanged();
  EXPECT_EQ(report.changed_files, std::vector<std::string>{"fill.frag"});
  EXPECT_EQ(report.programs_rebuilt, 0);
  EXPECT_EQ(count(log().text(), "compiled program 'fill'"), compiles);
}

TEST_F(ShaderLibraryGl, AFailedFirstCompileIsCachedAndRetriedOnReload) {
  dir_.write("fill.vert", test::kFullScreenTriangleVertex);
  dir_.write("late.frag", fillFrag("vec4(1.0) +"));
  ShaderLibrary library({dir_.path()}, log().logger());
  const ProgramSpec spec{"late", "fill.vert", "late.frag", ""};
  Result<GLuint> failed = library.program(spec, {});
  ASSERT_FALSE(failed.ok());
  EXPECT_TRUE(has(failed.error().message, "late.frag:4:")) << failed.error().message;
  const std::size_t logged = count(log().text(), "late.frag:4:");
  Result<GLuint> again = library.program(spec, {});  // from the cache: no recompile, no new log
  ASSERT_FALSE(again.ok());
  EXPECT_EQ(again.error().message, failed.error().message);
  EXPECT_EQ(count(log().text(), "late.frag:4:"), logged);

  dir_.write("late.frag", fillFrag("vec4(1.0, 1.0, 0.0, 1.0)"));
  const ReloadReport report = library.reloadChanged();
  EXPECT_EQ(report.programs_rebuilt, 1);
  EXPECT_TRUE(report.errors.empty());
  Result<GLuint> fixed = library.program(spec, {});
  ASSERT_TRUE(fixed.ok()) << fixed.error().message;
  EXPECT_EQ(draw(*fixed), (Rgba{255, 255, 0, 255}));
}

TEST_F(ShaderLibraryGl, ParametersCarryTypesDefaultsRangesAndLabels) {
  dir_.write("fill.vert", test::kFullScreenTriangleVertex);
  dir_.write("material.frag", R"glsl(#version 430 core
uniform float u_roughness = 0.35; // @range(0.02, 1) @label("Roughness")
uniform vec3 u_base_color = vec3(0.6, 0.5, 0.25); // @color
uniform vec4 u_tint = vec4(1.0, 0.5, 0.25, 0.75);  // @color @label("Tint (linear)")
uniform vec2 u_scale;  // @default(2, 3) @min(0)
uniform int u_mode = 2;  // @range(0, 3)
uniform bool u_flag = true;
uniform float u_gain = 1.5;  // @range(2) @wobble
uniform float u_plain;
layout(binding = 2) uniform sampler2D u_height;
uniform mat4 u_model;
layout(std140, binding = 0) uniform Block { float u_in_block; };
out vec4 colour;
void main() {
  vec4 t = texture(u_height, vec2(0.5)) + u_model[0];
  colour = vec4(u_base_color * u_roughness, 1.0) * u_tint + vec4(u_scale, 0.0, 0.0)
         + float(u_mode) * t + (u_flag ? 1.0 : 0.0) + u_gain + u_plain + u_in_block;
}
)glsl");
  ShaderLibrary library({dir_.path()}, log().logger());
  Result<std::vector<ShaderParameter>> params =
      library.parameters({"material", "fill.vert", "material.frag", ""}, {});
  ASSERT_TRUE(params.ok()) << params.error().message;
  std::vector<std::string> names;
  for (const ShaderParameter& p : *params) names.push_back(p.name);
  EXPECT_EQ(names, (std::vector<std::string>{"u_base_color", "u_flag", "u_gain", "u_mode",
                                             "u_plain", "u_roughness", "u_scale", "u_tint"}));
  ASSERT_EQ(params->size(), 8u);
  auto find = [&](const std::string& name) -> const ShaderParameter& {
    return *std::find_if(params->begin(), params->end(),
                         [&](const ShaderParameter& p) { return p.name == name; });
  };
  using F = std::vector<float>;
  const ShaderParameter& base = find("u_base_color");
  EXPECT_EQ(base.type, ParameterType::Color3);
  EXPECT_EQ(base.glsl_type, "vec3");
  EXPECT_EQ(base.default_value, (F{0.6f, 0.5f, 0.25f}));  // exact: GL stores the floats
  EXPECT_FALSE(base.min.has_value());
  const ShaderParameter& rough = find("u_roughness");
  EXPECT_EQ(rough.type, ParameterType::Float);
  EXPECT_EQ(rough.default_value, F{0.35f});
  EXPECT_EQ(rough.min, 0.02f);
  EXPECT_EQ(rough.max, 1.0f);
  EXPECT_EQ(rough.label, "Roughness");
  const ShaderParameter& tint = find("u_tint");
  EXPECT_EQ(tint.type, ParameterType::Color4);
  EXPECT_EQ(tint.default_value, (F{1.0f, 0.5f, 0.25f, 0.75f}));
  EXPECT_EQ(tint.label, "Tint (linear)");
  const ShaderParameter& scale = find("u_scale");
  EXPECT_EQ(scale.type, ParameterType::Vec2);
  EXPECT_EQ(scale.default_value, (F{2.0f, 3.0f}));  // from @default; GL reports 0
  EXPECT_EQ(scale.min, 0.0f);
  EXPECT_FALSE(scale.max.has_value());
  const ShaderParameter& mode = find("u_mode");
  EXPECT_EQ(mode.type, ParameterType::Int);
  EXPECT_EQ(mode.default_value, F{2.0f});
  EXPECT_EQ(mode.min, 0.0f);
  EXPECT_EQ(mode.max, 3.0f);
  const ShaderParameter& flag = find("u_flag");
  EXPECT_EQ(flag.type, ParameterType::Bool);
  EXPECT_EQ(flag.default_value, F{1.0f});
  // Malformed and unknown annotations are warnings naming file and line, and are ignored.
  const ShaderParameter& gain = find("u_gain");
  EXPECT_EQ(gain.default_value, F{1.5f});
  EXPECT_FALSE(gain.min.has_value());
  EXPECT_TRUE(log().contains("material.frag:8: annotation @range(2) of u_gain")) << log().text();
  EXPECT_TRUE(log().contains("material.frag:8: annotation @wobble of u_gain: unknown"));
  const ShaderParameter& plain = find("u_plain");
  EXPECT_EQ(plain.default_value, F{0.0f});
  EXPECT_TRUE(plain.label.empty());
  EXPECT_EQ(parameterTypeName(ParameterType::Color3), std::string("color3"));
  EXPECT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));
}

// The declared list: every annotated uniform of every file the program reads (an inactive #if
// branch too), with the declared type and the initializer's value, without a GL context.
TEST_F(ShaderLibraryGl, DeclaredParametersAreTheAnnotatedUniformsOfEveryFile) {
  dir_.write("fill.vert", test::kFullScreenTriangleVertex);
  dir_.write("look.glsl", R"glsl(uniform vec3 u_tint = vec3(0.25);  // @color @label("Tint")
uniform float u_exposure = 1.5f;  // @range(0.05, 8) @frame
uniform int u_mode = 2;  // @range(0, 3)
)glsl");
  dir_.write("material.frag", R"glsl(#version 430 core
#include "look.glsl"
uniform vec2 u_legend = vec2(-3.0, 3.0);  // @label("Legend") @frame
uniform vec4 u_rgba = vec4(1.0, 0.5, 0.25, 0.75);  // @color
uniform bool u_flag = true;  // @label("Flag")
uniform vec2 u_scale = vec2(1.0);  // @default(2, 3)
uniform float u_computed = 2.0 * 3.0;  // @range(0, 10)
uniform float u_plain = 4.0;
uniform sampler2D u_map;  // @label("Map")
uniform float u_weights[4];  // @range(0, 1)
#ifdef NEVER
uniform float u_grain = 0.125;  // @range(0, 1) @label("Grain")
#endif
out vec4 colour;
void main() { colour = vec4(u_tint, 1.0) * u_rgba * u_exposure + float(u_mode) + u_plain; }
)glsl");
  ShaderLibrary library({dir_.path()}, log().logger());
  const ProgramSpec spec{"material", "fill.vert", "material.frag", ""};
  Result<std::vector<ShaderParameter>> declared = library.declaredParameters(spec);
  ASSERT_TRUE(declared.ok()) << declared.error().message;
  std::vector<std::string> names;
  for (const ShaderParameter& p : *declared) names.push_back(p.name);
  EXPECT_EQ(names, (std::vector<std::string>{"u_computed", "u_exposure", "u_flag", "u_grain",
                                             "u_legend", "u_mode", "u_rgba", "u_scale", "u_tint"}));
  const auto find = [&](const std::string& name) -> const ShaderParameter& {
    return *std::find_if(declared->begin(), declared->end(),
                         [&](const ShaderParameter& p) { return p.name == name; });
  };
  using F = std::vector<float>;
  EXPECT_EQ(find("u_tint").type, ParameterType::Color3);
  EXPECT_EQ(find("u_tint").default_value, (F{0.25f, 0.25f, 0.25f}));  // vec3(x): every component
  EXPECT_EQ(find("u_tint").label, "Tint");
  EXPECT_EQ(find("u_tint").scope, ParameterScope::Material);
  EXPECT_EQ(find("u_exposure").scope, ParameterScope::Frame);
  EXPECT_EQ(find("u_exposure").default_value, F{1.5f});
  EXPECT_EQ(find("u_exposure").min, 0.05f);
  EXPECT_EQ(find("u_exposure").max, 8.0f);
  EXPECT_EQ(find("u_mode").type, ParameterType::Int);
  EXPECT_EQ(find("u_mode").default_value, F{2.0f});
  EXPECT_EQ(find("u_legend").type, ParameterType::Vec2);
  EXPECT_EQ(find("u_legend").default_value, (F{-3.0f, 3.0f}));
  EXPECT_EQ(find("u_legend").scope, ParameterScope::Frame);
  EXPECT_EQ(find("u_rgba").type, ParameterType::Color4);
  EXPECT_EQ(find("u_rgba").default_value, (F{1.0f, 0.5f, 0.25f, 0.75f}));
  EXPECT_EQ(find("u_flag").type, ParameterType::Bool);
  EXPECT_EQ(find("u_flag").default_value, F{1.0f});
  EXPECT_EQ(find("u_scale").default_value, (F{2.0f, 3.0f}));  // @default wins
  EXPECT_EQ(find("u_grain").default_value, F{0.125f});        // compiled out, still declared
  EXPECT_EQ(find("u_computed").default_value, F{0.0f});
  EXPECT_TRUE(log().contains("u_computed: the initializer '2.0 * 3.0' is not a literal"))
      << log().text();
  EXPECT_TRUE(log().contains("material.frag:9: u_map: sampler2D is not a parameter"));
  EXPECT_TRUE(log().contains("material.frag:10: u_weights: float array is not a parameter"));
  for (const ShaderParameter& p : *declared) EXPECT_TRUE(p.annotated) << p.name;

  // The same as GL reports for the uniforms the program keeps (types, initializer values),
  // but for the initializer that is no literal: GL evaluates it (6), the list says 0 and warns.
  Result<std::vector<ShaderParameter>> active = library.parameters(spec, {});
  ASSERT_TRUE(active.ok()) << active.error().message;
  for (const ShaderParameter& a : *active) {
    if (a.name == "u_plain") {
      EXPECT_FALSE(a.annotated);
      continue;
    }
    if (a.name == "u_computed") continue;
    const ShaderParameter& d = find(a.name);
    EXPECT_EQ(a.type, d.type) << a.name;
    EXPECT_EQ(a.default_value, d.default_value) << a.name;
    EXPECT_EQ(a.scope, d.scope) << a.name;
  }
  EXPECT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));
}

// A uniform annotated in a file on disk joins the list at the next reload; a change elsewhere
// in the file rebuilds without changing it.
TEST_F(ShaderLibraryGl, AReloadReadsANewlyAnnotatedUniformIntoTheDeclaredList) {
  dir_.write("fill.vert", test::kFullScreenTriangleVertex);
  const std::string head = "#version 430 core\nuniform float u_gain = 1.0;  // @range(0, 2)\n";
  const std::string body = "out vec4 colour;\nvoid main() { colour = vec4(u_gain); }\n";
  dir_.write("fill.frag", head + body);
  ShaderLibrary library({dir_.path()}, log().logger());
  const ProgramSpec spec{"fill", "fill.vert", "fill.frag", ""};
  ASSERT_TRUE(library.program(spec, {}).ok());
  ASSERT_EQ(library.declaredParameters(spec)->size(), 1u);

  dir_.write("fill.frag",
             head + "uniform float u_grain = 0.0;  // @range(0, 1) @label(\"Grain\")\n" + body);
  ReloadReport report = library.reloadChanged();
  EXPECT_EQ(report.changed_files, std::vector<std::string>{"fill.frag"});
  EXPECT_EQ(report.parameters_changed, std::vector<std::string>{"fill"});
  Result<std::vector<ShaderParameter>> declared = library.declaredParameters(spec);
  ASSERT_TRUE(declared.ok());
  ASSERT_EQ(declared->size(), 2u);
  EXPECT_EQ((*declared)[1].name, "u_grain");
  EXPECT_EQ((*declared)[1].label, "Grain");
  EXPECT_EQ((*declared)[1].max, 1.0f);

  dir_.write("fill.frag", head +
                              "uniform float u_grain = 0.0;  // @range(0, 1) @label(\"Grain\")\n" +
                              "out vec4 colour;\nvoid main() { colour = vec4(0.5 * u_gain); }\n");
  report = library.reloadChanged();
  EXPECT_EQ(report.programs_rebuilt, 1);
  EXPECT_TRUE(report.parameters_changed.empty());
  EXPECT_TRUE(library.reloadChanged().changed_files.empty());
}

TEST(ShaderLog, MapsSourceStringNumbersToFileNames) {
  const std::vector<std::string> files{"surface.frag", "common.glsl"};
  const std::string log =
      "0:12(3): error: `foo' undeclared\n"         // Mesa
      "1:4(1): warning: unused\n"                  // Mesa, an included file
      "0(12) : error C0000: syntax error\n"        // NVIDIA
      "ERROR: 1:7: 'x' : undeclared identifier\n"  // AMD / Intel
      "7:1(1): error: no such source string\n"
      "plain line";
  EXPECT_EQ(mapShaderLog(log, files),
            "surface.frag:12:3: error: `foo' undeclared\n"
            "common.glsl:4:1: warning: unused\n"
            "surface.frag:12: error C0000: syntax error\n"
            "ERROR: common.glsl:7: 'x' : undeclared identifier\n"
            "7:1(1): error: no such source string\n"
            "plain line\n");
}

TEST_F(ShaderLibraryGl, AGeometryStageIsOptional) {
  dir_.write("fill.vert", test::kFullScreenTriangleVertex);
  dir_.write("tint.geom", R"glsl(#version 430 core
layout(triangles) in;
layout(triangle_strip, max_vertices = 3) out;
out vec3 g_colour;
void main() {
  for (int i = 0; i < 3; ++i) {
    gl_Position = gl_in[i].gl_Position;
    g_colour = vec3(0.0, 0.0, 1.0);
    EmitVertex();
  }
  EndPrimitive();
}
)glsl");
  dir_.write("tint.frag",
             "#version 430 core\nin vec3 g_colour;\nout vec4 colour;\n"
             "void main() { colour = vec4(g_colour, 1.0); }\n");
  ShaderLibrary library({dir_.path()}, log().logger());
  Result<GLuint> program = library.program({"tint", "fill.vert", "tint.frag", "tint.geom"}, {});
  ASSERT_TRUE(program.ok()) << program.error().message;
  EXPECT_EQ(draw(*program), (Rgba{0, 0, 255, 255}));
  GLint attached = -1;
  glGetProgramiv(*program, GL_ATTACHED_SHADERS, &attached);
  EXPECT_EQ(attached, 0);  // stages detached after linking
}

}  // namespace
}  // namespace dextwin::render
