#include "dextwin/render/parameter_values.h"

#include <cmath>

namespace dextwin::render {
namespace {

// The field behind a name (const for a const material), or null.
template <typename M>
auto floatField(M& m, std::string_view name) -> decltype(&m.ambient) {
  if (name == "ambient") return &m.ambient;
  if (name == "diffuse") return &m.diffuse;
  if (name == "specular") return &m.specular;
  if (name == "shininess") return &m.shininess;
  if (name == "reflection") return &m.reflection;
  if (name == "roughness") return &m.roughness;
  if (name == "noise_amplitude") return &m.noise_amplitude;
  if (name == "ra_um") return &m.ra_um;
  return nullptr;
}

template <typename M>
auto vec3Field(M& m, std::string_view name) -> decltype(&m.base_color) {
  if (name == "base_color") return &m.base_color;
  if (name == "tag_color") return &m.tag_color;
  if (name == "f0") return &m.f0;
  if (name == "noise_wavelength_mm") return &m.noise_wavelength_mm;
  return nullptr;
}

template <typename F>
auto frameFloat(F& f, std::string_view name) -> decltype(&f.exposure) {
  if (name == "exposure") return &f.exposure;
  if (name == "normal_length_mm") return &f.normal_length_mm;
  return nullptr;
}

template <typename F>
auto frameVec2(F& f, std::string_view name) -> decltype(&f.height_range_um) {
  if (name == "height_range_um") return &f.height_range_um;
  if (name == "ra_range_um") return &f.ra_range_um;
  return nullptr;
}

// What uniform_values holds for the parameter, else its default.
std::vector<double> setOrDefault(const std::map<std::string, std::vector<float>>& values,
                                 const ParamInfo& param) {
  const auto it = values.find(param.name);
  if (it == values.end() || it->second.size() != componentCount(param.type))
    return param.default_value;
  return {it->second.begin(), it->second.end()};
}

std::vector<float> floats(std::span<const double> value) {
  return {value.begin(), value.end()};
}

glm::vec3 vec3Of(std::span<const double> value) {
  return glm::vec3(glm::dvec3(value[0], value[1], value[2]));
}

}  // namespace

bool isMaterialField(std::string_view name) {
  const Material m;
  return name == "noise_octaves" || floatField(m, name) || vec3Field(m, name);
}

bool isFrameField(std::string_view name) {
  const FrameSettings f;
  return frameFloat(f, name) || frameVec2(f, name);
}

std::vector<double> materialParamValue(const Material& material, const ParamInfo& param) {
  const std::size_t n = componentCount(param.type);
  if (param.name == "noise_octaves" && n == 1) return {static_cast<double>(material.noise_octaves)};
  if (const float* f = floatField(material, param.name); f && n == 1) return {*f};
  if (const glm::vec3* v = vec3Field(material, param.name); v && n == 3) return {v->x, v->y, v->z};
  return setOrDefault(material.uniform_values, param);
}

std::vector<double> frameParamValue(const FrameSettings& frame, const ParamInfo& param) {
  const std::size_t n = componentCount(param.type);
  if (const float* f = frameFloat(frame, param.name); f && n == 1) return {*f};
  if (const glm::vec2* v = frameVec2(frame, param.name); v && n == 2) return {v->x, v->y};
  return setOrDefault(frame.uniform_values, param);
}

void setMaterialParam(Material& material, const ParamInfo& param, std::span<const double> value) {
  const std::size_t n = componentCount(param.type);
  if (value.size() != n) return;
  if (param.name == "noise_octaves" && n == 1) {
    material.noise_octaves = static_cast<int>(std::lround(value[0]));
  } else if (float* f = floatField(material, param.name); f && n == 1) {
    *f = static_cast<float>(value[0]);
  } else if (glm::vec3* v = vec3Field(material, param.name); v && n == 3) {
    *v = vec3Of(value);
  } else {
    material.uniform_values[param.name] = floats(value);
  }
}

void setFrameParam(FrameSettings& frame, const ParamInfo& param, std::span<const double> value) {
  const std::size_t n = componentCount(param.type);
  if (value.size() != n) return;
  if (float* f = frameFloat(frame, param.name); f && n == 1) {
    *f = static_cast<float>(value[0]);
  } else if (glm::vec2* v = frameVec2(frame, param.name); v && n == 2) {
    *v = glm::vec2(glm::dvec2(value[0], value[1]));
  } else {
    frame.uniform_values[param.name] = floats(value);
  }
}

}  // namespace dextwin::render
