# Writes OUTPUT, a C++ source that holds every file named in SOURCES (absolute paths, under
# SHADER_DIR) as a raw string literal: dextwin_render's built-in copy of shaders/, used where the
# shader directory is missing at run time. Run as `cmake -P` at build time, so a changed shader
# rebuilds the library.
set(body "")
set(entries "")
foreach(path IN LISTS SOURCES)
  file(RELATIVE_PATH name "${SHADER_DIR}" "${path}")
  file(READ "${path}" text)
  string(FIND "${text}" ")glsl\"" clash)
  if(NOT clash EQUAL -1)
    message(FATAL_ERROR "${name} contains the literal's delimiter )glsl\"")
  endif()
  string(MAKE_C_IDENTIFIER "k_${name}" id)
  string(APPEND body "constexpr std::string_view ${id} = R\"glsl(${text})glsl\";\n")
  string(APPEND entries "    {\"${name}\", ${id}},\n")
endforeach()
file(WRITE "${OUTPUT}.tmp" "// Generated from shaders/ by render/cmake/embed_shaders.cmake. Do not edit.
#include \"dextwin/render/builtin_shaders.h\"

namespace dextwin::render {
namespace {
${body}
constexpr BuiltinShader kShaders[] = {
${entries}};
}  // namespace

std::span<const BuiltinShader> builtinShaders() { return kShaders; }

}  // namespace dextwin::render
")
file(COPY_FILE "${OUTPUT}.tmp" "${OUTPUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUTPUT}.tmp")
