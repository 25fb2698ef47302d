// Parameter values on what a frame is drawn with: a parameter (parameter_schema.h) set by name
// lands in the Material's field of that name (for a frame parameter, FrameSettings') where there
// is one, else among its uniform_values, which the renderer sets on the uniform of that name;
// and reads back the same way (field, else what was set, else the shader's default).
#pragma once

#include "dextwin/render/frame_settings.h"
#include "dextwin/render/material.h"
#include "dextwin/render/parameter_schema.h"

#include <span>
#include <string_view>
#include <vector>

namespace dextwin::render {

// Whether a Material (FrameSettings) field stands behind a parameter name: "roughness",
// "base_color", ... ("exposure", "height_range_um", ...).
bool isMaterialField(std::string_view name);
bool isFrameField(std::string_view name);

// The parameter's value on the material (frame): its field, else its uniform_values entry, else
// the parameter's default.
std::vector<double> materialParamValue(const Material& material, const ParamInfo& param);
std::vector<double> frameParamValue(const FrameSettings& frame, const ParamInfo& param);

// Sets it, unchecked (checkParamValue first): the field, else the uniform_values entry.
// `value` has componentCount(param.type) numbers.
void setMaterialParam(Material& material, const ParamInfo& param, std::span<const double> value);
void setFrameParam(FrameSettings& frame, const ParamInfo& param, std::span<const double> value);

}  // namespace dextwin::render
