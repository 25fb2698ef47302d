// MaterialParams: the parameters of a Material a user may set while watching — each field the
// shaders read, by name, with its type, range, unit and label — and setting one by name with its
// range checked. The service's /params lists and sets these per material.
#pragma once

#include "dextwin/render/error.h"
#include "dextwin/render/material.h"

#include <span>
#include <string_view>
#include <vector>

namespace dextwin::render {

enum class ParamType {
  Float,  // one number
  Int,    // one whole number
  Color,  // linear RGB, each 0 ... 1
  Vec3,   // three numbers, each in the range
};

struct ParamInfo {
  std::string_view name;  // as Material's field: "roughness", "base_color", ...
  ParamType type = ParamType::Float;
  double min = 0, max = 1;  // each component's
  std::string_view label;   // what a person sees, with the unit
};

// Every settable parameter, in a stable order (the one a UI shows).
std::span<const ParamInfo> materialParams();
const ParamInfo* findMaterialParam(std::string_view name);
std::string_view paramTypeName(ParamType type);  // "float", "int", "color", "vec3"

// The parameter's value: one number, or three.
std::vector<double> paramValue(const Material& material, const ParamInfo& param);
// Sets it; errors name the parameter, the value and the range, and leave the material as it was.
Status setParamValue(Material& material, const ParamInfo& param, std::span<const double> value);

}  // namespace dextwin::render
