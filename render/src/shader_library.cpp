#include "dextwin/render/shader_library.h"

#include "dextwin/render/builtin_shaders.h"
#include "dextwin/sim/core/format.h"
#include "gl_object.h"
#include "shader_compile.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <chrono>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <utility>

#ifndef DEXTWIN_SHADER_DIR
#define DEXTWIN_SHADER_DIR ""
#endif

namespace dextwin::render {
namespace fs = std::filesystem;

namespace {

// Where a name resolved when it was read or checked. A change of any field is a change of file.
enum class Origin { Missing, Directory, Builtin };

struct FileStamp {
  Origin origin = Origin::Missing;
  fs::file_time_type mtime{};
  std::uintmax_t size = 0;
  bool operator==(const FileStamp&) const = default;
};

struct Annotation {
  std::string uniform;
  std::string glsl_type;    // as declared: "float", "vec3", "sampler2D", ...
  bool array = false;       // declared with an array size
  std::string initializer;  // the text after '=', trimmed; empty: none
  std::string file;
  int line = 0;
  std::optional<float> min, max;
  std::string label;
  bool color = false;
  bool frame = false;                // @frame
  std::vector<float> default_value;  // empty: none
};

// One stage's expansion: the text for the driver, its files by source-string number, and what
// was read (also on failure, so that a reload can retry when the missing piece appears).
struct Expanded {
  std::string source;
  std::vector<std::string> files;
  bool has_version = false;
  std::vector<Annotation> annotations;
  std::vector<std::string> warnings;
};

using ReadSet = std::map<std::string, FileStamp>;

std::string joinFeatures(const FeatureSet& features) {
  std::string out;
  for (const std::string& f : features) {
    if (!out.empty()) out += ", ";
    out += f;
  }
  return out;
}

// "surface" or "surface [NOISE, PATCHES]".
std::string variantName(const ProgramSpec& spec, const FeatureSet& features) {
  if (features.empty()) return spec.label;
  return spec.label + " [" + joinFeatures(features) + "]";
}

Status validateFeature(const std::string& name) {
  auto bad = [&](const char* why) {
    return Error{"feature '" + name + "' is not a valid preprocessor name: " + why};
  };
  if (name.empty()) return bad("empty");
  if (std::isdigit(static_cast<unsigned char>(name[0])) != 0) return bad("starts with a digit");
  for (char c : name)
    if (std::isalnum(static_cast<unsigned char>(c)) == 0 && c != '_')
      return bad("only [A-Za-z_][A-Za-z0-9_]* is allowed");
  if (name.rfind("GL_", 0) == 0) return bad("the GL_ prefix is reserved");
  if (name.find("__") != std::string::npos) return bad("names with \"__\" are reserved");
  return {};
}

// A shader file name: relative, inside the directory, '/'-separated.
Status validateFileName(const std::string& name) {
  if (name.empty()) return Error{"shader file name is empty"};
  const fs::path p(name);
  if (p.is_absolute() || name.front() == '/')
    return Error{"shader file '" + name + "' is absolute; names are relative to the directory"};
  for (const fs::path& part : p)
    if (part == "..")
      return Error{"shader file '" + name + "' leaves the shader directory (\"..\")"};
  if (name.find('\\') != std::string::npos)
    return Error{"shader file '" + name + "' has a '\\'; use '/' separators"};
  return {};
}

FileStamp stampOf(const fs::path& directory, const std::string& name) {
  if (!directory.empty()) {
    std::error_code ec;
    const fs::path path = directory / name;
    if (fs::is_regular_file(path, ec)) {
      FileStamp s{Origin::Directory, fs::last_write_time(path, ec), 0};
      const std::uintmax_t size = fs::file_size(path, ec);
      s.size = ec ? 0 : size;
      return s;
    }
  }
  if (const std::optional<std::string_view> text = builtinShader(name))
    return {Origin::Builtin, {}, text->size()};
  return {};
}

std::string missingMessage(const fs::path& directory, const std::string& name) {
  if (directory.empty()) return "shader file '" + name + "' is not built in (no directory set)";
  return "shader file '" + name + "' is neither in " + directory.string() + " nor built in";
}

// The stamp is taken before the text is read: a file written meanwhile has a newer stamp by the
// next check, which then reads it again.
Result<std::string> readFile(const fs::path& directory, const std::string& name, FileStamp& stamp) {
  stamp = stampOf(directory, name);
  switch (stamp.origin) {
    case Origin::Directory: {
      std::ifstream in(directory / name, std::ios::binary);
      std::ostringstream text;
      text << in.rdbuf();
      if (!in) return Error{"shader file " + (directory / name).string() + ": cannot be read"};
      return text.str();
    }
    case Origin::Builtin:
      return std::string(*builtinShader(name));
    case Origin::Missing:
      break;
  }
  return Error{missingMessage(directory, name)};
}

std::string_view trimLeft(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  return s;
}
std::string_view trim(std::string_view s) {
  s = trimLeft(s);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back())) != 0) s.remove_suffix(1);
  return s;
}

// "version" for "  #  version 430 core", "" for a line that is not a directive.
std::string_view directiveOf(std::string_view line, std::string_view& rest) {
  line = trimLeft(line);
  if (line.empty() || line.front() != '#') return {};
  line = trimLeft(line.substr(1));
  std::size_t n = 0;
  while (n < line.size() && std::isalpha(static_cast<unsigned char>(line[n])) != 0) ++n;
  rest = line.substr(n);
  return line.substr(0, n);
}

std::optional<float> parseFloat(std::string_view text) {
  text = trim(text);
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  float value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc{} || end != text.data() + text.size()) return std::nullopt;
  return value;
}

std::optional<std::vector<float>> parseFloats(std::string_view args) {
  std::vector<float> out;
  while (true) {
    const std::size_t comma = args.find(',');
    const std::optional<float> v = parseFloat(args.substr(0, comma));
    if (!v) return std::nullopt;
    out.push_back(*v);
    if (comma == std::string_view::npos) break;
    args.remove_prefix(comma + 1);
  }
  return out;
}

// Annotations in the comment of a one-line uniform declaration; warnings name file and line.
void parseAnnotations(const std::string& file, int line_no, std::string_view line,
                      std::vector<Annotation>& out, std::vector<std::string>& warnings) {
  if (line.find("uniform") == std::string_view::npos || line.find('@') == std::string_view::npos)
    return;
  static const std::regex declaration(
      R"(^\s*(?:layout\s*\([^)]*\)\s*)?uniform\s+(?:(?:lowp|mediump|highp)\s+)?(\w+)\s+(\w+)\s*)"
      R"((\[[^\]]*\]\s*)?(?:=([^;]*))?;\s*//(.*)$)");
  std::match_results<std::string_view::const_iterator> m;
  if (!std::regex_match(line.begin(), line.end(), m, declaration)) return;
  const std::string where = file + ":" + std::to_string(line_no) + ": ";
  Annotation a;
  a.uniform = m[2].str();
  a.glsl_type = m[1].str();
  a.array = m[3].matched;
  a.initializer = std::string(trim(std::string_view(m[4].first, m[4].second)));
  a.file = file;
  a.line = line_no;
  const std::string comment = m[5].str();
  std::string_view rest(comment);
  bool any = false;
  while (true) {
    const std::size_t at = rest.find('@');
    if (at == std::string_view::npos) break;
    rest.remove_prefix(at + 1);
    std::size_t n = 0;
    while (n < rest.size() &&
           (std::isalnum(static_cast<unsigned char>(rest[n])) != 0 || rest[n] == '_'))
      ++n;
    const std::string key(rest.substr(0, n));
    rest.remove_prefix(n);
    std::optional<std::string> args;
    const std::string_view after = trimLeft(rest);
    if (!after.empty() && after.front() == '(') {
      // Up to the closing parenthesis that is outside quotes.
      bool quoted = false;
      std::size_t close = std::string_view::npos;
      for (std::size_t i = 1; i < after.size(); ++i) {
        if (after[i] == '"') quoted = !quoted;
        if (after[i] == ')' && !quoted) {
          close = i;
          break;
        }
      }
      if (close == std::string_view::npos) {
        warnings.push_back(where + "annotation @" + key + " of " + a.uniform +
                           ": no closing ')'; ignored");
        break;
      }
      args = std::string(after.substr(1, close - 1));
      rest = after.substr(close + 1);
    }
    auto bad = [&](const std::string& why) {
      warnings.push_back(where + "annotation @" + key + (args ? "(" + *args + ")" : "") + " of " +
                         a.uniform + ": " + why + "; ignored");
    };
    if (key == "range") {
      const std::optional<std::vector<float>> v = args ? parseFloats(*args) : std::nullopt;
      if (!v || v->size() != 2) {
        bad("want @range(min, max) with two numbers");
      } else if ((*v)[0] > (*v)[1]) {
        bad("min is greater than max");
      } else {
        a.min = (*v)[0];
        a.max = (*v)[1];
        any = true;
      }
    } else if (key == "min" || key == "max") {
      const std::optional<std::vector<float>> v = args ? parseFloats(*args) : std::nullopt;
      if (!v || v->size() != 1) {
        bad("want one number");
      } else {
        (key == "min" ? a.min : a.max) = (*v)[0];
        any = true;
      }
    } else if (key == "label") {
      const std::string_view text = args ? trim(*args) : std::string_view{};
      if (text.size() < 2 || text.front() != '"' || text.back() != '"') {
        bad("want @label(\"text\")");
      } else {
        a.label = std::string(text.substr(1, text.size() - 2));
        any = true;
      }
    } else if (key == "color") {
      if (args) {
        bad("@color takes no arguments");
      } else {
        a.color = true;
        any = true;
      }
    } else if (key == "frame") {
      if (args) {
        bad("@frame takes no arguments");
      } else {
        a.frame = true;
        any = true;
      }
    } else if (key == "default") {
      const std::optional<std::vector<float>> v = args ? parseFloats(*args) : std::nullopt;
      if (!v) {
        bad("want @default(a, b, ...) with numbers");
      } else {
        a.default_value = *v;
        any = true;
      }
    } else {
      bad("unknown annotation (known: @range, @min, @max, @label, @color, @default, @frame)");
    }
  }
  if (a.min && a.max && *a.min > *a.max) {
    warnings.push_back(where + "annotations of " + a.uniform + ": min " +
                       sim::formatNumber(*a.min) + " is greater than max " +
                       sim::formatNumber(*a.max) + "; range ignored");
    a.min.reset();
    a.max.reset();
  }
  if (any) out.push_back(std::move(a));
}

// Expands one stage file: includes inlined once each, features defined after #version, #line
// directives so that the driver's line numbers are the files'.
class Expander {
 public:
  Expander(const fs::path& directory, const FeatureSet& features, ReadSet& read)
      : directory_(directory), features_(features), read_(read) {}

  Status run(const std::string& file) {
    std::vector<std::string> chain;
    Status status = expand(file, chain, "");
    if (!status.ok()) return status;
    if (!out_.has_version && !features_.empty()) out_.source = defines(0, 1) + out_.source;
    return {};
  }
  Expanded& result() { return out_; }

 private:
  std::string defines(std::size_t file_index, int next_line) const {
    std::string text;
    for (const std::string& f : features_) text += "#define " + f + " 1\n";
    text += "#line " + std::to_string(next_line) + " " + std::to_string(file_index) + "\n";
    return text;
  }

  Status expand(const std::string& name, std::vector<std::string>& chain,
                const std::string& included_at) {
    const std::string from = included_at.empty() ? "" : " (included at " + included_at + ")";
    if (Status valid = validateFileName(name); !valid.ok())
      return Error{valid.error().message + from};
    FileStamp stamp;
    Result<std::string> text = readFile(directory_, name, stamp);
    read_[name] = stamp;
    if (!text.ok()) return Error{text.error().message + from};
    const std::size_t index = out_.files.size();
    out_.files.push_back(name);
    included_.insert(name);
    chain.push_back(name);
    const bool top = index == 0;

    std::string_view rest_of_file(*text);
    int line_no = 0;
    while (!rest_of_file.empty()) {
      const std::size_t newline = rest_of_file.find('\n');
      std::string_view line = rest_of_file.substr(0, newline);
      rest_of_file.remove_prefix(newline == std::string_view::npos ? rest_of_file.size()
                                                                   : newline + 1);
      ++line_no;
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      const std::string here = name + ":" + std::to_string(line_no);
      parseAnnotations(name, line_no, line, out_.annotations, out_.warnings);
      std::string_view args;
      const std::string_view directive = directiveOf(line, args);
      if (directive == "version") {
        if (!top) return Error{here + ": #version in an included file (only stage files have one)"};
        out_.source.append(line).append("\n");
        if (!out_.has_version) {
          out_.has_version = true;
          out_.source += defines(index, line_no + 1);
        }
        continue;
      }
      if (directive == "endif" || directive == "else" || directive == "elif") {
        // The preprocessor counts the lines of a skipped block but ignores the #line directives
        // in it, so an #include inside a false #if would shift every later line: re-synchronise.
        // (Not before #version, where no directive but a comment may stand.)
        out_.source.append(line).append("\n");
        if (out_.has_version)
          out_.source +=
              "#line " + std::to_string(line_no + 1) + " " + std::to_string(index) + "\n";
        continue;
      }
      if (directive != "include") {
        out_.source.append(line).append("\n");
        continue;
      }
      const std::string_view target_text = trim(args);
      if (target_text.size() < 3 || target_text.front() != '"' || target_text.back() != '"' ||
          target_text.find('"', 1) != target_text.size() - 1)
        return Error{here + ": malformed #include " + std::string(target_text) +
                     " (want #include \"file.glsl\", relative to the shader directory)"};
      const std::string target(target_text.substr(1, target_text.size() - 2));
      if (std::find(chain.begin(), chain.end(), target) != chain.end()) {
        std::string cycle;
        for (const std::string& c : chain) cycle += c + " -> ";
        return Error{"include cycle: " + cycle + target + " (at " + here + ")"};
      }
      if (included_.count(target) != 0) {
        out_.source += "// #include \"" + target + "\": already included\n";
        continue;
      }
      out_.source += "#line 1 " + std::to_string(out_.files.size()) + "\n";
      if (Status inner = expand(target, chain, here); !inner.ok()) return inner;
      out_.source += "#line " + std::to_string(line_no + 1) + " " + std::to_string(index) + "\n";
    }
    chain.pop_back();
    return {};
  }

  const fs::path& directory_;
  const FeatureSet& features_;
  ReadSet& read_;
  Expanded out_;
  std::set<std::string> included_;
};

struct StageFile {
  GLenum stage;
  const std::string* file;
};

std::vector<StageFile> stagesOf(const ProgramSpec& spec) {
  std::vector<StageFile> stages{{GL_VERTEX_SHADER, &spec.vertex}};
  if (!spec.geometry.empty()) stages.push_back({GL_GEOMETRY_SHADER, &spec.geometry});
  stages.push_back({GL_FRAGMENT_SHADER, &spec.fragment});
  return stages;
}

Status validateRequest(const ProgramSpec& spec, const FeatureSet& features) {
  const std::string who = "program '" + spec.label + "'";
  if (spec.vertex.empty()) return Error{who + ": ProgramSpec::vertex is empty"};
  if (spec.fragment.empty()) return Error{who + ": ProgramSpec::fragment is empty"};
  for (const StageFile& s : stagesOf(spec))
    if (Status valid = validateFileName(*s.file); !valid.ok())
      return Error{who + ": " + valid.error().message};
  for (const std::string& f : features)
    if (Status valid = validateFeature(f); !valid.ok())
      return Error{who + ": " + valid.error().message};
  return {};
}

// The sources of every stage of a program, or the first expansion Error; `read` is filled either
// way.
struct ProgramSources {
  std::vector<std::pair<GLenum, Expanded>> stages;
  ReadSet read;
  std::optional<Error> error;
};

ProgramSources expandProgram(const fs::path& directory, const ProgramSpec& spec,
                             const FeatureSet& features) {
  ProgramSources out;
  for (const StageFile& s : stagesOf(spec)) {
    Expander expander(directory, features, out.read);
    if (Status status = expander.run(*s.file); !status.ok()) {
      out.error = Error{"program '" + variantName(spec, features) + "' (" +
                        shaderStageName(s.stage) + "): " + status.error().message};
      return out;
    }
    if (!expander.result().has_version) {
      out.error =
          Error{"program '" + variantName(spec, features) + "' (" + shaderStageName(s.stage) +
                "): " + *s.file + ": no #version line (stage files start with #version 430 core)"};
      return out;
    }
    out.stages.emplace_back(s.stage, std::move(expander.result()));
  }
  return out;
}

bool sameSources(const ProgramSources& a, const std::vector<std::string>& compiled) {
  if (a.error || a.stages.size() != compiled.size()) return false;
  for (std::size_t i = 0; i < compiled.size(); ++i)
    if (a.stages[i].second.source != compiled[i]) return false;
  return true;
}

Result<Program> compileAndLink(const ProgramSources& sources, const std::string& name) {
  std::vector<Shader> shaders;
  for (const auto& [stage, expanded] : sources.stages) {
    Result<Shader> shader = compileShader(stage, expanded.source, name);
    if (!shader.ok()) return Error{mapShaderLog(shader.error().message, expanded.files)};
    shaders.push_back(std::move(shader).value());
  }
  Program program = Program::create();
  if (!program) return Error{"program '" + name + "': glCreateProgram failed"};
  for (const Shader& s : shaders) glAttachShader(program.get(), s.get());
  glLinkProgram(program.get());
  for (const Shader& s : shaders) glDetachShader(program.get(), s.get());
  GLint linked = GL_FALSE;
  glGetProgramiv(program.get(), GL_LINK_STATUS, &linked);
  if (linked != GL_TRUE)
    return Error{"program '" + name + "': link failed:\n" + programInfoLog(program.get())};
  return program;
}

struct UniformKind {
  GLenum gl_type;
  ParameterType type;
  const char* glsl;
  int components;
};
constexpr std::array<UniformKind, 6> kUniformKinds{{
    {GL_FLOAT, ParameterType::Float, "float", 1},
    {GL_FLOAT_VEC2, ParameterType::Vec2, "vec2", 2},
    {GL_FLOAT_VEC3, ParameterType::Vec3, "vec3", 3},
    {GL_FLOAT_VEC4, ParameterType::Vec4, "vec4", 4},
    {GL_INT, ParameterType::Int, "int", 1},
    {GL_BOOL, ParameterType::Bool, "bool", 1},
}};

std::vector<ShaderParameter> introspect(GLuint program, const std::vector<Annotation>& annotations,
                                        spdlog::logger& logger) {
  GLint count = 0;
  GLint max_name = 0;
  glGetProgramInterfaceiv(program, GL_UNIFORM, GL_ACTIVE_RESOURCES, &count);
  glGetProgramInterfaceiv(program, GL_UNIFORM, GL_MAX_NAME_LENGTH, &max_name);
  std::vector<ShaderParameter> out;
  std::string name_buffer(static_cast<std::size_t>(std::max(max_name, 1)), '\0');
  for (GLint i = 0; i < count; ++i) {
    constexpr std::array<GLenum, 4> props{GL_TYPE, GL_ARRAY_SIZE, GL_BLOCK_INDEX, GL_LOCATION};
    std::array<GLint, 4> values{};
    glGetProgramResourceiv(program, GL_UNIFORM, static_cast<GLuint>(i),
                           static_cast<GLsizei>(props.size()), props.data(),
                           static_cast<GLsizei>(values.size()), nullptr, values.data());
    const auto [type, array_size, block_index, location] = values;
    if (block_index != -1 || location < 0 || array_size != 1) continue;
    const auto gl_type = static_cast<GLenum>(type);
    const auto kind = std::find_if(kUniformKinds.begin(), kUniformKinds.end(),
                                   [gl_type](const auto& k) { return k.gl_type == gl_type; });
    if (kind == kUniformKinds.end()) continue;  // samplers, images, matrices, ivec, uint...
    GLsizei length = 0;
    glGetProgramResourceName(program, GL_UNIFORM, static_cast<GLuint>(i),
                             static_cast<GLsizei>(name_buffer.size()), &length, name_buffer.data());
    std::string name(name_buffer.data(), static_cast<std::size_t>(length));
    if (name.rfind("gl_", 0) == 0 || name.find('[') != std::string::npos) continue;

    ShaderParameter p;
    p.name = name;
    p.type = kind->type;
    p.glsl_type = kind->glsl;
    std::array<float, 4> f{};
    std::array<GLint, 4> n{};
    if (kind->type == ParameterType::Int || kind->type == ParameterType::Bool) {
      glGetUniformiv(program, location, n.data());
      for (int c = 0; c < kind->components; ++c)
        p.default_value.push_back(static_cast<float>(n[static_cast<std::size_t>(c)]));
    } else {
      glGetUniformfv(program, location, f.data());
      p.default_value.assign(f.begin(), f.begin() + kind->components);
    }
    const auto a = std::find_if(annotations.begin(), annotations.end(),
                                [&](const Annotation& x) { return x.uniform == name; });
    if (a != annotations.end()) {
      const std::string where = a->file + ":" + std::to_string(a->line) + ": " + name + ": ";
      p.min = a->min;
      p.max = a->max;
      p.label = a->label;
      p.annotated = true;
      if (a->frame) p.scope = ParameterScope::Frame;
      if (a->color) {
        if (kind->type == ParameterType::Vec3)
          p.type = ParameterType::Color3;
        else if (kind->type == ParameterType::Vec4)
          p.type = ParameterType::Color4;
        else
          logger.warn("{}@color on a {} (only vec3 and vec4 are colours); ignored", where,
                      kind->glsl);
      }
      if (!a->default_value.empty()) {
        if (a->default_value.size() == static_cast<std::size_t>(kind->components))
          p.default_value = a->default_value;
        else
          logger.warn("{}@default has {} values, a {} has {}; the initializer is kept", where,
                      a->default_value.size(), kind->glsl, kind->components);
      }
    }
    out.push_back(std::move(p));
  }
  std::sort(out.begin(), out.end(),
            [](const ShaderParameter& x, const ShaderParameter& y) { return x.name < y.name; });
  return out;
}

// The value of an initializer that is a literal or a constructor of literals ("0.5", "-3",
// "true", "1.0f", "vec3(0.5)", "vec2(-3.0, 3.0)"), one number per component; nullopt otherwise.
std::optional<std::vector<float>> literalValue(std::string_view text, const UniformKind& kind) {
  text = trim(text);
  if (text == "true") return std::vector<float>{1.0f};
  if (text == "false") return std::vector<float>{0.0f};
  std::string_view args = text;
  bool constructor = false;
  const std::string_view glsl(kind.glsl);
  if (text.substr(0, glsl.size()) == glsl) {
    const std::string_view rest = trim(text.substr(glsl.size()));
    if (rest.size() < 2 || rest.front() != '(' || rest.back() != ')') return std::nullopt;
    args = rest.substr(1, rest.size() - 2);
    constructor = true;
  }
  std::vector<float> values;
  while (true) {
    const std::size_t comma = args.find(',');
    std::string_view item = trim(args.substr(0, comma));
    if (!item.empty() && (item.back() == 'f' || item.back() == 'F')) item.remove_suffix(1);
    const std::optional<float> v = parseFloat(item);
    if (!v) return std::nullopt;
    values.push_back(*v);
    if (comma == std::string_view::npos) break;
    args.remove_prefix(comma + 1);
  }
  const auto n = static_cast<std::size_t>(kind.components);
  if (constructor && values.size() == 1 && n > 1) values.assign(n, values[0]);
  if (values.size() != n) return std::nullopt;
  return values;
}

// The annotated uniforms of a program's expanded stages (declaredParameters()); the first
// declaration of a name wins.
std::vector<ShaderParameter> declaredOf(const std::vector<std::pair<GLenum, Expanded>>& stages,
                                        spdlog::logger& logger, const std::string& program) {
  std::vector<ShaderParameter> out;
  std::set<std::string> seen;
  for (const auto& [stage, expanded] : stages) {
    for (const Annotation& a : expanded.annotations) {
      if (!seen.insert(a.uniform).second) continue;
      const std::string where =
          "program '" + program + "': " + a.file + ":" + std::to_string(a.line) + ": " + a.uniform;
      const auto kind = std::find_if(kUniformKinds.begin(), kUniformKinds.end(),
                                     [&](const UniformKind& k) { return a.glsl_type == k.glsl; });
      if (kind == kUniformKinds.end() || a.array) {
        logger.warn(
            "{}: {}{} is not a parameter (float, vec2-4, int or bool, not an array); its "
            "annotations are ignored",
            where, a.glsl_type, a.array ? " array" : "");
        continue;
      }
      ShaderParameter p;
      p.name = a.uniform;
      p.type = kind->type;
      p.glsl_type = kind->glsl;
      p.min = a.min;
      p.max = a.max;
      p.label = a.label;
      p.scope = a.frame ? ParameterScope::Frame : ParameterScope::Material;
      p.annotated = true;
      if (a.color) {
        if (kind->type == ParameterType::Vec3)
          p.type = ParameterType::Color3;
        else if (kind->type == ParameterType::Vec4)
          p.type = ParameterType::Color4;
      }
      const auto n = static_cast<std::size_t>(kind->components);
      if (a.default_value.size() == n) {
        p.default_value = a.default_value;
      } else if (a.initializer.empty()) {
        p.default_value.assign(n, 0.0f);
      } else if (std::optional<std::vector<float>> v = literalValue(a.initializer, *kind)) {
        p.default_value = std::move(*v);
      } else {
        logger.warn(
            "{}: the initializer '{}' is not a literal; its default is taken as 0 (give "
            "@default)",
            where, a.initializer);
        p.default_value.assign(n, 0.0f);
      }
      out.push_back(std::move(p));
    }
  }
  std::sort(out.begin(), out.end(),
            [](const ShaderParameter& x, const ShaderParameter& y) { return x.name < y.name; });
  return out;
}

// A program's declared parameters and what reading them read.
struct Declared {
  ReadSet read;
  std::optional<Error> error;
  std::vector<ShaderParameter> parameters;
};

struct VariantKey {
  ProgramSpec spec;
  FeatureSet features;
};
using VariantRef = std::pair<const ProgramSpec&, const FeatureSet&>;

struct VariantLess {
  using is_transparent = void;
  static VariantRef ref(const VariantKey& k) { return {k.spec, k.features}; }
  static VariantRef ref(const VariantRef& r) { return r; }
  template <typename A, typename B>
  bool operator()(const A& a, const B& b) const {
    const VariantRef x = ref(a);
    const VariantRef y = ref(b);
    if (x.first != y.first) return x.first < y.first;
    return x.second < y.second;
  }
};

struct Variant {
  Program program;                            // the last good one; 0 until one linked
  std::optional<Error> error;                 // the last attempt's; program() returns it while
                                              // there is no program
  ReadSet read;                               // what the last attempt read
  std::vector<std::string> compiled_sources;  // of the last attempt that compiled
  std::vector<Annotation> annotations;        // of the program held
  std::optional<std::vector<ShaderParameter>> parameters;  // introspected lazily
};

}  // namespace

std::string mapShaderLog(std::string_view log, std::span<const std::string> files) {
  static const std::regex mesa(R"(^(\d+):(\d+)\((\d+)\): (.*)$)");
  static const std::regex nvidia(R"(^(\d+)\((\d+)\) : (.*)$)");
  static const std::regex amd(R"(^(ERROR|WARNING): (\d+):(\d+): (.*)$)");
  auto file = [&](const std::string& number) -> std::optional<std::string> {
    std::size_t index = 0;
    const auto [end, ec] = std::from_chars(number.data(), number.data() + number.size(), index);
    if (ec != std::errc{} || index >= files.size()) return std::nullopt;
    return files[index];
  };
  std::istringstream in{std::string(log)};
  std::string out;
  std::string line;
  std::smatch m;
  while (std::getline(in, line)) {
    std::string mapped = line;
    if (std::regex_match(line, m, mesa)) {
      if (auto f = file(m[1].str()))
        mapped = *f + ":" + m[2].str() + ":" + m[3].str() + ": " + m[4].str();
    } else if (std::regex_match(line, m, nvidia)) {
      if (auto f = file(m[1].str())) mapped = *f + ":" + m[2].str() + ": " + m[3].str();
    } else if (std::regex_match(line, m, amd)) {
      if (auto f = file(m[2].str()))
        mapped = m[1].str() + ": " + *f + ":" + m[3].str() + ": " + m[4].str();
    }
    out += mapped;
    out += '\n';
  }
  return out;
}

const char* parameterTypeName(ParameterType type) {
  switch (type) {
    case ParameterType::Float:
      return "float";
    case ParameterType::Vec2:
      return "vec2";
    case ParameterType::Vec3:
      return "vec3";
    case ParameterType::Vec4:
      return "vec4";
    case ParameterType::Int:
      return "int";
    case ParameterType::Bool:
      return "bool";
    case ParameterType::Color3:
      return "color3";
    case ParameterType::Color4:
      return "color4";
  }
  return "unknown";
}

struct ShaderLibrary::Impl {
  ShaderLibraryOptions options;
  std::shared_ptr<spdlog::logger> logger;
  std::map<VariantKey, Variant, VariantLess> variants;
  std::map<ProgramSpec, Declared> declared;     // declaredParameters(), by program
  std::map<std::string, Origin> logged_origin;  // per file: the origin last logged

  // Reads the program's files and its declared parameters into `d`.
  void declare(const ProgramSpec& spec, Declared& d) {
    ProgramSources sources = expandProgram(options.directory, spec, {});
    noteOrigins(sources.read);
    d.read = std::move(sources.read);
    d.error = sources.error;
    d.parameters.clear();
    if (sources.error) return;
    for (const auto& [stage, expanded] : sources.stages)
      for (const std::string& w : expanded.warnings)
        logger->warn("program '{}': {}", spec.label, w);
    d.parameters = declaredOf(sources.stages, *logger, spec.label);
  }

  void noteOrigins(const ReadSet& read) {
    for (const auto& [name, stamp] : read) {
      const auto it = logged_origin.find(name);
      if (it != logged_origin.end() && it->second == stamp.origin) continue;
      logged_origin[name] = stamp.origin;
      if (stamp.origin == Origin::Directory)
        logger->info("shader file '{}': {}", name, (options.directory / name).string());
      else if (stamp.origin == Origin::Builtin)
        logger->info("shader file '{}': built-in copy ({})", name,
                     options.directory.empty() ? "no shader directory set"
                                               : "not in " + options.directory.string());
      else
        logger->warn("shader file '{}': {}", name, missingMessage(options.directory, name));
    }
  }

  // Expands and compiles; on success replaces the variant's program. Returns (and keeps in
  // v.error) the Error of a failed attempt. `force`: compile even when the expanded sources are
  // those of the last attempt (whose outcome is then returned again).
  std::optional<Error> build(const VariantKey& key, Variant& v, bool force, bool& rebuilt) {
    rebuilt = false;
    const std::string name = variantName(key.spec, key.features);
    const auto start = std::chrono::steady_clock::now();
    ProgramSources sources = expandProgram(options.directory, key.spec, key.features);
    noteOrigins(sources.read);
    v.read = sources.read;
    if (sources.error) {
      v.compiled_sources.clear();
      v.error = sources.error;
      return v.error;
    }
    if (!force && sameSources(sources, v.compiled_sources)) return v.error;
    for (const auto& [stage, expanded] : sources.stages)
      for (const std::string& w : expanded.warnings) logger->warn("program '{}': {}", name, w);
    v.compiled_sources.clear();
    for (const auto& [stage, expanded] : sources.stages)
      v.compiled_sources.push_back(expanded.source);
    Result<Program> program = compileAndLink(sources, name);
    if (!program.ok()) {
      v.error = program.error();
      return v.error;
    }
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    std::string files;
    for (const auto& [file, stamp] : v.read) files += (files.empty() ? "" : ", ") + file;
    logger->info("compiled program '{}' (features: {}) in {:.1f} ms from {}", key.spec.label,
                 key.features.empty() ? "none" : joinFeatures(key.features), ms, files);
    v.program = std::move(program).value();
    v.error.reset();
    v.annotations.clear();
    for (const auto& [stage, expanded] : sources.stages)
      v.annotations.insert(v.annotations.end(), expanded.annotations.begin(),
                           expanded.annotations.end());
    v.parameters.reset();
    rebuilt = true;
    return std::nullopt;
  }

  Result<Variant*> variant(const ProgramSpec& spec, const FeatureSet& features) {
    const auto it = variants.find(VariantRef{spec, features});
    if (it != variants.end()) {
      if (it->second.program) return &it->second;
      return *it->second.error;
    }
    if (Status valid = validateRequest(spec, features); !valid.ok()) return valid.error();
    auto [inserted, ok] = variants.try_emplace(VariantKey{spec, features});
    Variant& v = inserted->second;
    bool rebuilt = false;
    if (std::optional<Error> error = build(inserted->first, v, true, rebuilt)) {
      logger->error("{}", error->message);
      return *error;
    }
    return &v;
  }
};

ShaderLibrary::ShaderLibrary(ShaderLibraryOptions options, std::shared_ptr<spdlog::logger> logger)
    : impl_(std::make_unique<Impl>()) {
  impl_->options = std::move(options);
  impl_->logger = logger ? std::move(logger) : std::make_shared<spdlog::logger>("shaders");
  const fs::path& dir = impl_->options.directory;
  std::error_code ec;
  if (dir.empty())
    impl_->logger->info("shader library: no directory set; built-in copies only");
  else if (!fs::is_directory(dir, ec))
    impl_->logger->warn("shader library: {} is not a directory (yet); built-in copies until it is",
                        dir.string());
  else
    impl_->logger->info("shader library: files from {}, built-in copies where missing",
                        dir.string());
}

ShaderLibrary::~ShaderLibrary() = default;
ShaderLibrary::ShaderLibrary(ShaderLibrary&&) noexcept = default;
ShaderLibrary& ShaderLibrary::operator=(ShaderLibrary&&) noexcept = default;

fs::path ShaderLibrary::sourceTreeDirectory() {
  return fs::path(DEXTWIN_SHADER_DIR);
}

// program() hands out GL names as unsigned int, so that its header includes no GL.
static_assert(std::is_same_v<GLuint, unsigned int>);

Result<unsigned int> ShaderLibrary::program(const ProgramSpec& spec, const FeatureSet& features) {
  Result<Variant*> v = impl_->variant(spec, features);
  if (!v.ok()) return v.error();
  return (*v)->program.get();
}

ReloadReport ShaderLibrary::reloadChanged() {
  ReloadReport report;
  std::map<std::string, FileStamp> now;  // one stat per distinct file per call
  std::set<std::string> changed;
  // Whether a file of `read` changed since it was read (each changed one is noted).
  const auto dirty = [&](const auto& read) {
    bool any = false;
    for (const auto& [name, stamp] : read) {
      auto it = now.find(name);
      if (it == now.end()) it = now.emplace(name, stampOf(impl_->options.directory, name)).first;
      if (it->second != stamp) {
        changed.insert(name);
        any = true;
      }
    }
    return any;
  };
  for (auto& [key, v] : impl_->variants) {
    if (!dirty(v.read)) continue;
    bool rebuilt = false;
    if (std::optional<Error> error = impl_->build(key, v, false, rebuilt)) {
      impl_->logger->error("{}{}", error->message,
                           v.program ? "\n(the last good program is kept)" : "");
      report.errors.push_back(std::move(*error));
    }
    if (rebuilt) ++report.programs_rebuilt;
  }
  for (auto& [spec, d] : impl_->declared) {
    if (!dirty(d.read)) continue;
    const std::vector<ShaderParameter> before = d.parameters;
    const bool failed_before = d.error.has_value();
    impl_->declare(spec, d);
    if (d.parameters != before || d.error.has_value() != failed_before)
      report.parameters_changed.push_back(spec.label);
  }
  std::sort(report.parameters_changed.begin(), report.parameters_changed.end());
  report.changed_files.assign(changed.begin(), changed.end());
  if (!changed.empty())
    impl_->logger->info("shader reload: {} file(s) changed, {} program(s) rebuilt, {} error(s)",
                        changed.size(), report.programs_rebuilt, report.errors.size());
  return report;
}

Result<std::vector<ShaderParameter>> ShaderLibrary::parameters(const ProgramSpec& spec,
                                                               const FeatureSet& features) {
  Result<Variant*> v = impl_->variant(spec, features);
  if (!v.ok()) return v.error();
  Variant& variant = **v;
  if (!variant.parameters)
    variant.parameters = introspect(variant.program.get(), variant.annotations, *impl_->logger);
  return *variant.parameters;
}

Result<std::vector<ShaderParameter>> ShaderLibrary::declaredParameters(const ProgramSpec& spec) {
  auto it = impl_->declared.find(spec);
  if (it == impl_->declared.end()) {
    if (Status valid = validateRequest(spec, {}); !valid.ok()) return valid.error();
    it = impl_->declared.try_emplace(spec).first;
    impl_->declare(spec, it->second);
  }
  if (it->second.error) return *it->second.error;
  return it->second.parameters;
}

Result<std::string> ShaderLibrary::expandedSource(const std::string& file,
                                                  const FeatureSet& features) const {
  for (const std::string& f : features)
    if (Status valid = validateFeature(f); !valid.ok()) return valid.error();
  ReadSet read;
  Expander expander(impl_->options.directory, features, read);
  if (Status status = expander.run(file); !status.ok()) return status.error();
  return std::move(expander.result().source);
}

}  // namespace dextwin::render
