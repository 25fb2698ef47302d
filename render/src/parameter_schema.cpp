#include "dextwin/render/parameter_schema.h"

#include "dextwin/sim/core/format.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <map>

namespace dextwin::render {
namespace {

bool isColor(ParameterType type) {
  return type == ParameterType::Color3 || type == ParameterType::Color4;
}

bool whole(ParameterType type) {
  return type == ParameterType::Int || type == ParameterType::Bool;
}

// The double a person wrote for a float the shader parser read: 0.02f is 0.0199999995529651 as a
// double, but its shortest text "0.02" reads back as the double 0.02.
double decimal(float f) {
  std::array<char, 32> text{};
  const auto written = std::to_chars(text.data(), text.data() + text.size(), f);
  double d = f;
  std::from_chars(text.data(), written.ptr, d);
  return d;
}

ParamInfo infoOf(const ShaderParameter& p) {
  ParamInfo info;
  info.name = paramName(p.name);
  info.uniform = p.name;
  info.type = p.type;
  info.scope = p.scope;
  if (p.min) info.min = decimal(*p.min);
  if (p.max) info.max = decimal(*p.max);
  if (isColor(p.type) && !p.min && !p.max) {
    info.min = 0.0;
    info.max = 1.0;
  }
  if (p.type == ParameterType::Bool) {
    info.min = 0.0;
    info.max = 1.0;
  }
  info.label = p.label;
  for (float f : p.default_value) info.default_value.push_back(decimal(f));
  return info;
}

std::string scopeName(ParameterScope scope) {
  return scope == ParameterScope::Frame ? "frame" : "material";
}

}  // namespace

std::string paramName(std::string_view uniform) {
  if (uniform.substr(0, 2) == "u_" && uniform.size() > 2) uniform.remove_prefix(2);
  return std::string(uniform);
}

std::size_t componentCount(ParameterType type) {
  switch (type) {
    case ParameterType::Vec2:
      return 2;
    case ParameterType::Vec3:
    case ParameterType::Color3:
      return 3;
    case ParameterType::Vec4:
    case ParameterType::Color4:
      return 4;
    case ParameterType::Float:
    case ParameterType::Int:
    case ParameterType::Bool:
      break;
  }
  return 1;
}

std::string_view paramTypeName(ParameterType type) {
  // The shader library's names, but for a colour: "color", what /params has always said.
  return type == ParameterType::Color3 ? "color" : parameterTypeName(type);
}

Status checkParamValue(const ParamInfo& param, std::span<const double> value) {
  const std::size_t n = componentCount(param.type);
  if (value.size() != n) {
    return Error{param.name + ": expected " +
                 (n == 1 ? std::string("one number") : std::to_string(n) + " numbers") + ", got " +
                 std::to_string(value.size())};
  }
  for (std::size_t i = 0; i < n; ++i) {
    const double x = value[i];
    const std::string where = n == 1 ? param.name : param.name + "[" + std::to_string(i) + "]";
    if (!std::isfinite(x)) return Error{where + ": " + sim::formatNumber(x) + " is not finite"};
    if ((param.min && x < *param.min) || (param.max && x > *param.max)) {
      const std::string low = param.min ? sim::formatNumber(*param.min) : "-inf";
      const std::string high = param.max ? sim::formatNumber(*param.max) : "inf";
      return Error{where + ": " + sim::formatNumber(x) + " is outside " + low + " ... " + high};
    }
    if (whole(param.type) && x != std::floor(x)) {
      return Error{where + ": " + sim::formatNumber(x) + " is not a whole number"};
    }
  }
  return {};
}

std::vector<double> clampParamValue(const ParamInfo& param, std::vector<double> value) {
  for (double& x : value) {
    if (param.min) x = std::max(x, *param.min);
    if (param.max) x = std::min(x, *param.max);
    if (whole(param.type)) x = std::round(x);
  }
  return value;
}

ParameterSchema::ParameterSchema(std::vector<ParamInfo> params) : params_(std::move(params)) {
  std::sort(params_.begin(), params_.end(), [](const ParamInfo& a, const ParamInfo& b) {
    if (a.scope != b.scope) return a.scope == ParameterScope::Material;
    return a.name < b.name;
  });
}

Result<ParameterSchema> ParameterSchema::of(ShaderLibrary& shaders,
                                            std::span<const ProgramSpec> programs) {
  std::vector<ParamInfo> params;
  std::map<std::string, std::string> declared_in;  // uniform -> the program that declared it
  for (const ProgramSpec& spec : programs) {
    Result<std::vector<ShaderParameter>> declared = shaders.declaredParameters(spec);
    if (!declared) return declared.error();
    for (const ShaderParameter& p : *declared) {
      ParamInfo info = infoOf(p);
      const auto same = std::find_if(params.begin(), params.end(),
                                     [&](const ParamInfo& x) { return x.uniform == p.name; });
      if (same == params.end()) {
        declared_in[p.name] = spec.label;
        params.push_back(std::move(info));
      } else if (*same != info) {
        return Error{"uniform " + p.name + " is declared differently in programs '" +
                     declared_in[p.name] + "' and '" + spec.label + "' (a " +
                     std::string(paramTypeName(same->type)) + " of the " + scopeName(same->scope) +
                     " there, a " + std::string(paramTypeName(info.type)) + " of the " +
                     scopeName(info.scope) + " here, or another range, label or default)"};
      }
    }
  }
  return ParameterSchema(std::move(params));
}

std::vector<const ParamInfo*> ParameterSchema::inScope(ParameterScope scope) const {
  std::vector<const ParamInfo*> out;
  for (const ParamInfo& p : params_)
    if (p.scope == scope) out.push_back(&p);
  return out;
}

const ParamInfo* ParameterSchema::find(ParameterScope scope, std::string_view name) const {
  for (const ParamInfo& p : params_)
    if (p.scope == scope && p.name == name) return &p;
  return nullptr;
}

}  // namespace dextwin::render
