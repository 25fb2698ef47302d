// ParameterSchema: the shader parameters a client may set on what FrameRenderer draws — every
// annotated uniform of its programs (ShaderLibrary::declaredParameters), each either per material
// or once for the whole frame (@frame) — under their public names, and the check of a value
// against one. It is what the service's /params lists: a shader author who annotates a new
// uniform adds a parameter, with no C++ change.
#pragma once

#include "dextwin/render/error.h"
#include "dextwin/render/shader_library.h"

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace dextwin::render {

// One settable parameter.
struct ParamInfo {
  std::string name;     // public: the uniform's name without its "u_" prefix, "roughness"
  std::string uniform;  // "u_roughness"
  ParameterType type = ParameterType::Float;
  ParameterScope scope = ParameterScope::Material;
  std::optional<double> min, max;     // each component's (the uniform's unit); a colour without an
                                      // annotated range is 0 ... 1; none: any finite number
  std::string label;                  // what a person sees, from @label (may be empty)
  std::vector<double> default_value;  // the shader's, one number per component
  bool operator==(const ParamInfo&) const = default;
};

// The public name of a uniform: its name without a leading "u_".
std::string paramName(std::string_view uniform);
// How many numbers a value has: 1 (float, int, bool), 2, 3 (vec3, colour), 4 (vec4, colour4).
std::size_t componentCount(ParameterType type);
// The type's name on the wire: "float", "int", "bool", "vec2", "vec3", "vec4", "color" (linear
// RGB, a vec3 annotated @color), "color4" (linear RGBA).
std::string_view paramTypeName(ParameterType type);
// Checks a value: the number of components, each finite and in range, whole for an int, 0 or 1
// for a bool. Errors name the parameter and, for a vector, the component: "roughness: 1.5 is
// outside 0.02 ... 1", "base_color[1]: -0.5 is outside 0 ... 1".
Status checkParamValue(const ParamInfo& param, std::span<const double> value);
// The value moved into the range, component by component (ints and bools rounded); the size
// must be componentCount(param.type).
std::vector<double> clampParamValue(const ParamInfo& param, std::vector<double> value);

class ParameterSchema {
 public:
  ParameterSchema() = default;
  // The annotated uniforms of `programs`, merged by uniform name (the same uniform in several
  // programs is one parameter). Errors: a program's files do not read or expand, or two
  // programs declare a uniform with different types, scopes, ranges, labels or defaults (naming
  // both).
  static Result<ParameterSchema> of(ShaderLibrary& shaders, std::span<const ProgramSpec> programs);
  explicit ParameterSchema(std::vector<ParamInfo> params);

  // Every parameter: the material ones first, then the frame's, each by name.
  std::span<const ParamInfo> params() const { return params_; }
  std::vector<const ParamInfo*> inScope(ParameterScope scope) const;
  const ParamInfo* find(ParameterScope scope, std::string_view name) const;
  bool operator==(const ParameterSchema&) const = default;

 private:
  std::vector<ParamInfo> params_;
};

}  // namespace dextwin::render
