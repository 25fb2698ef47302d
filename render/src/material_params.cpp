#include "dextwin/render/material_params.h"

#include "dextwin/sim/core/format.h"

#include <array>
#include <cmath>

namespace dextwin::render {
namespace {

constexpr std::array<ParamInfo, 12> kParams{{
    {"base_color", ParamType::Color, 0, 1, "Base colour (Phong diffuse, tool view), linear RGB"},
    {"tag_color", ParamType::Color, 0, 1, "Colour in the by-tool view, linear RGB"},
    {"ambient", ParamType::Float, 0, 1, "Ambient factor (metal view)"},
    {"diffuse", ParamType::Float, 0, 1, "Diffuse factor (metal view)"},
    {"specular", ParamType::Float, 0, 4, "Specular factor (metal view)"},
    {"shininess", ParamType::Float, 1, 2000, "Blinn-Phong exponent (metal view)"},
    {"reflection", ParamType::Float, 0, 1, "Environment reflection blended in (metal view)"},
    {"f0", ParamType::Color, 0, 1, "Reflectance at normal incidence F0 (pbr view), linear RGB"},
    {"roughness", ParamType::Float, 0.02, 1, "GGX roughness (pbr view; alpha = r^2)"},
    {"noise_wavelength_mm", ParamType::Vec3, 0.001, 100,
     "Noise wavelength along x, y, z, mm (first octave)"},
    {"noise_amplitude", ParamType::Float, 0, 2, "Noise normal slope amplitude (0: none)"},
    {"noise_octaves", ParamType::Int, 0, 8, "Noise octaves"},
}};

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

std::size_t components(ParamType type) {
  return type == ParamType::Color || type == ParamType::Vec3 ? 3 : 1;
}

}  // namespace

std::span<const ParamInfo> materialParams() {
  return kParams;
}

const ParamInfo* findMaterialParam(std::string_view name) {
  for (const ParamInfo& p : kParams)
    if (p.name == name) return &p;
  return nullptr;
}

std::string_view paramTypeName(ParamType type) {
  switch (type) {
    case ParamType::Float:
      return "float";
    case ParamType::Int:
      return "int";
    case ParamType::Color:
      return "color";
    case ParamType::Vec3:
      return "vec3";
  }
  return "float";
}

std::vector<double> paramValue(const Material& material, const ParamInfo& param) {
  if (param.name == "noise_octaves") return {static_cast<double>(material.noise_octaves)};
  if (const float* f = floatField(material, param.name)) return {static_cast<double>(*f)};
  if (const glm::vec3* v = vec3Field(material, param.name)) return {v->x, v->y, v->z};
  return {};
}

Status setParamValue(Material& material, const ParamInfo& param, std::span<const double> value) {
  const std::string name(param.name);
  const std::size_t n = components(param.type);
  if (value.size() != n) {
    return Error{name + ": expected " + (n == 1 ? std::string("one number") : "three numbers") +
                 ", got " + std::to_string(value.size())};
  }
  for (std::size_t i = 0; i < n; ++i) {
    const double x = value[i];
    const std::string where = n == 1 ? name : name + "[" + std::to_string(i) + "]";
    if (!std::isfinite(x) || x < param.min || x > param.max) {
      return Error{where + ": " + sim::formatNumber(x) + " is outside " +
                   sim::formatNumber(param.min) + " ... " + sim::formatNumber(param.max)};
    }
    if (param.type == ParamType::Int && x != std::floor(x)) {
      return Error{where + ": " + sim::formatNumber(x) + " is not a whole number"};
    }
  }
  if (param.name == "noise_octaves") {
    material.noise_octaves = static_cast<int>(value[0]);
  } else if (float* f = floatField(material, param.name)) {
    *f = static_cast<float>(value[0]);
  } else if (glm::vec3* v = vec3Field(material, param.name)) {
    *v = glm::vec3(glm::dvec3(value[0], value[1], value[2]));
  }
  return {};
}

}  // namespace dextwin::render
