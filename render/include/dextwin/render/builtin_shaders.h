// builtin_shaders: the GLSL files of shaders/, compiled into dextwin_render as a fallback copy.
//
// The shader library reads shaders from a directory at run time (so they can be edited and hot
// reloaded); where that directory or a file in it is missing, it takes the copy built in here,
// which is the shaders/ of the source tree the library was built from.
#pragma once

#include <optional>
#include <span>
#include <string_view>

namespace dextwin::render {

struct BuiltinShader {
  std::string_view name;    // path relative to shaders/, "surface.frag"
  std::string_view source;  // the file's text
};

// Every built-in file, sorted by name.
std::span<const BuiltinShader> builtinShaders();

// The built-in text of `name`, or nullopt.
inline std::optional<std::string_view> builtinShader(std::string_view name) {
  for (const BuiltinShader& s : builtinShaders())
    if (s.name == name) return s.source;
  return std::nullopt;
}

}  // namespace dextwin::render
