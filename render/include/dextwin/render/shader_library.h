// ShaderLibrary: the renderer's GLSL programs, read from shader files at run time (with the copy
// built into dextwin_render as fallback), expanded (includes, feature defines), compiled as
// variants cached by feature set, hot reloaded, and introspected into a parameter list.
//
// Files. Every name ("surface.frag", "lib/noise.glsl") is a relative path inside the shader
// directory ('/' separators, no "..", not absolute). Each time a file is read or checked, the
// library looks in ShaderLibraryOptions::directory first; a file missing there (or every file,
// when the directory is empty or absent) comes from the built-in copy (builtin_shaders.h). Which
// one a name resolves to is logged once, and again whenever it switches.
//
// Includes. A line `#include "name.glsl"` (optional blanks around '#', quotes required) is
// replaced by the named file, resolved like any other name (relative to the shader directory,
// not to the including file), recursively. Each file is included once per stage (tracked by
// name; later includes of it become a comment line), so include guards are optional. An
// include of a file already being expanded is a cycle: the Error names the chain
// ("a.glsl -> b.glsl -> a.glsl" and the file and line of the include). Directives are recognised
// on every line, including inside block comments and inactive #if branches (the include is
// inlined there and the preprocessor then skips it); an included file must not have a #version.
//
// Line mapping. Each file of a stage gets a GLSL source-string number (the stage file 0, then
// files in the order first included); `#line N S` directives after every include and after the
// feature defines keep the driver's line numbers those of the files. Compile logs are rewritten
// before they reach an Error or the log: Mesa "0:12(3): error: ..." becomes
// "surface.frag:12:3: error: ...", NVIDIA "0(12) : error C0000: ..." becomes
// "surface.frag:12: error C0000: ...", AMD/Intel "ERROR: 0:12: ..." becomes
// "ERROR: surface.frag:12: ...".
//
// Variants. A stage file must have a `#version` line (stage files use `#version 430 core`); each
// feature is defined as `#define NAME 1` right after it. Feature names are GLSL identifiers
// ([A-Za-z_][A-Za-z0-9_]*, not starting with "GL_", no "__"). A program is compiled on first use
// per (ProgramSpec, FeatureSet); the log names the variant, its features and the compile + link
// time in ms.
//
// Annotations. A uniform declared alone on its line (one name, optional layout qualifier, array
// size and initializer) may carry annotations in a `//` comment after its semicolon; they are
// read from every file the program's stages expanded (the first declaration found wins):
//   uniform float u_roughness = 0.35;  // @range(0.02, 1) @label("Roughness")
//   uniform vec3 u_base_color = vec3(0.6);  // @color
//   uniform vec2 u_scale;  // @default(2, 3) @min(0)
//   @range(min, max)  @min(x)  @max(x)  numeric bounds (the same for every component)
//   @label("text")    the human name for an editor
//   @color            a vec3 or vec4 that is a colour (ParameterType::Color3 / Color4)
//   @default(a, ...)  overrides the initializer: one number per component
//   @frame            the uniform is the frame's, set once per frame (ParameterScope::Frame);
//                     without it an annotated uniform is the material's, set per material
// A malformed or unknown annotation, or @color on another type, is logged as a warning naming
// the file and line, and ignored (a bad comment does not stop rendering).
//
// Threading and lifetime: like every GL owner, use the library on the thread whose context is
// current and destroy it while that context is current (it owns the programs). Not thread-safe.
#pragma once

#include "dextwin/render/error.h"

#include <spdlog/logger.h>

#include <compare>
#include <filesystem>
#include <memory>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace dextwin::render {

// Files of one program, relative to the shader directory ("surface.vert"); geometry optional.
struct ProgramSpec {
  std::string label;  // "surface", in logs and errors
  std::string vertex;
  std::string fragment;
  std::string geometry;  // empty: none
  auto operator<=>(const ProgramSpec&) const = default;
};

// Preprocessor names the variant defines (each as `#define NAME 1` right after #version).
using FeatureSet = std::set<std::string>;

enum class ParameterType {
  Float,
  Vec2,
  Vec3,
  Vec4,
  Int,
  Bool,
  Color3,  // a vec3 annotated @color (linear RGB, 0..1 unless annotated otherwise)
  Color4,  // a vec4 annotated @color (linear RGBA)
};

// Whose value a parameter is: each material's (set per material drawn), or the frame's (@frame).
enum class ParameterScope { Material, Frame };

// A driver's compile log with its source-string references rewritten to file names (the Line
// mapping above): `files[i]` is source string i; references to unknown numbers and other lines
// stay as they are. Every line ends in '\n'.
std::string mapShaderLog(std::string_view log, std::span<const std::string> files);

// "float", "vec2", ..., "color3", "color4".
const char* parameterTypeName(ParameterType type);

// One uniform a material editor can set. Published: active uniforms of type float, vec2-4, int
// and bool, outside uniform blocks, not arrays, not gl_ built-ins. Samplers, images, matrices,
// unsigned and integer-vector uniforms are the renderer's own and are left out.
struct ShaderParameter {
  std::string name;  // the uniform's name, "u_roughness"
  ParameterType type = ParameterType::Float;
  std::string glsl_type;             // "float", "vec3", ...
  std::vector<float> default_value;  // from the annotation, else the initializer GL reports, else 0
                                     // (one value per component; bool: 0 or 1)
  std::optional<float> min, max;     // from the annotation (same unit as the uniform)
  std::string label;                 // human text from the annotation, "Roughness"; else empty
  ParameterScope scope = ParameterScope::Material;  // Frame: annotated @frame
  bool annotated = false;  // its declaration carries at least one valid annotation
  bool operator==(const ShaderParameter&) const = default;
};

struct ShaderLibraryOptions {
  std::filesystem::path directory;  // empty: built-in copies only; files missing there: built-in
};

struct ReloadReport {
  std::vector<std::string> changed_files;  // since the last call (sorted names)
  int programs_rebuilt = 0;                // rebuilt and linked; failed rebuilds are in errors
  std::vector<Error> errors;               // compile/link errors (last good programs kept)
  // The labels of the programs whose declaredParameters() came out different (re-read because
  // one of their files changed), sorted.
  std::vector<std::string> parameters_changed;
};

class ShaderLibrary {
 public:
  // `logger` receives file choices, compile times and errors; null: a logger without sinks.
  ShaderLibrary(ShaderLibraryOptions options, std::shared_ptr<spdlog::logger> logger);
  ~ShaderLibrary();
  ShaderLibrary(ShaderLibrary&&) noexcept;
  ShaderLibrary& operator=(ShaderLibrary&&) noexcept;
  ShaderLibrary(const ShaderLibrary&) = delete;
  ShaderLibrary& operator=(const ShaderLibrary&) = delete;

  // The shader directory of the source tree this library was built from (DEXTWIN_SHADER_DIR),
  // for development setups that edit shaders/ in place and hot reload them.
  static std::filesystem::path sourceTreeDirectory();

  // The program for a spec and feature set: compiled on first use, cached by (spec, features).
  // The value is the program's GL name (a GLuint). It stays valid until the library is destroyed or
  // a reload replaces it (call this every frame; a cache hit is a map lookup). Error: the first
  // compile failed (file and line in it). A failed first compile is cached too (returned again
  // without recompiling, so a frame loop does not recompile or re-log it) and retried by
  // reloadChanged() when a file it read changes. Bad feature names and spec fields are Errors that
  // are not cached.
  Result<unsigned int> program(const ProgramSpec& spec, const FeatureSet& features);

  // Checks the files every cached program read (modification time and size, via std::filesystem,
  // and whether the name now resolves to the directory or the built-in copy) and rebuilds the
  // programs that read a changed file; a failed rebuild keeps the old program and reports the
  // error. A program whose expanded sources came out unchanged is not recompiled. Cheap when
  // nothing changed (one stat per distinct file); the render thread calls it once per frame or
  // on a timer.
  ReloadReport reloadChanged();

  // The active uniforms of the program (glGetProgramInterfaceiv/glGetProgramResourceiv on
  // GL_UNIFORM, skipping samplers and block members), merged with the annotations; sorted by
  // name. Compiles the program if needed (the same Errors as program()); after a failed reload
  // the list is that of the last good program.
  Result<std::vector<ShaderParameter>> parameters(const ProgramSpec& spec,
                                                  const FeatureSet& features);

  // The annotated uniforms that the files of the program declare, as its variants see them:
  // annotations are read from every line an expansion inlines (inactive #if branches too), so
  // the list is the same for every feature set, including uniforms a variant compiles out. Each
  // has the declared type (float, vec2-4, int, bool; @color vec3/vec4 as Color3/Color4), the
  // default (@default, else the initializer where it is a literal or a constructor of literals,
  // "vec3(0.5)", else 0 with a warning), the annotation's range, label and scope; sorted by name.
  // An annotated declaration of another type (sampler, matrix, uint, ivec) or an array is left
  // out with a warning naming file and line. Needs no GL context: it reads the files (cached;
  // reloadChanged() reads them again when one changes). Errors: a stage file is missing or does
  // not expand (the same as program()'s expansion errors).
  Result<std::vector<ShaderParameter>> declaredParameters(const ProgramSpec& spec);

  // The source as compiled (after includes and features) for debugging/tests. Reads the files
  // now; needs no GL context.
  Result<std::string> expandedSource(const std::string& file, const FeatureSet& features) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dextwin::render
