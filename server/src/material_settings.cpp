#include "material_settings.h"

#include "dextwin/render/material_params.h"

#include <algorithm>

namespace dextwin::server {
namespace {

// The materials a session's renderer makes for these records, with their default values.
render::MaterialTable defaults(const sim::Scene& scene, std::span<const sim::CutRecord> records) {
  render::MaterialTable table(render::stockMaterial());
  render::CutMaterials cuts({}, render::Metal::Steel);
  cuts.assign(table, scene, records);
  return table;
}

std::optional<double> number(const boost::json::value& v) {
  if (v.is_double()) return v.as_double();
  if (v.is_int64()) return static_cast<double>(v.as_int64());
  if (v.is_uint64()) return static_cast<double>(v.as_uint64());
  return std::nullopt;
}

ServiceError badParam(const std::string& field, const std::string& message) {
  return {400, "bad_param", message, field};
}

}  // namespace

boost::json::object MaterialSettings::list(const sim::Scene& scene,
                                           std::span<const sim::CutRecord> records) const {
  render::MaterialTable table = defaults(scene, records);
  apply(table);
  boost::json::array materials;
  for (const render::Material& m : table.materials()) {
    boost::json::array params;
    for (const render::ParamInfo& p : render::materialParams()) {
      const std::vector<double> v = render::paramValue(m, p);
      boost::json::value value;
      if (v.size() == 1) {
        value = p.type == render::ParamType::Int ? boost::json::value(static_cast<int>(v[0]))
                                                 : boost::json::value(v[0]);
      } else {
        value = boost::json::array(v.begin(), v.end());
      }
      params.push_back(boost::json::object{{"name", p.name},
                                           {"type", render::paramTypeName(p.type)},
                                           {"min", p.min},
                                           {"max", p.max},
                                           {"label", p.label},
                                           {"value", std::move(value)}});
    }
    materials.push_back(boost::json::object{{"name", m.name}, {"params", std::move(params)}});
  }
  return {{"generation", generation()}, {"materials", std::move(materials)}};
}

std::optional<ServiceError> MaterialSettings::update(const boost::json::value& body,
                                                     const sim::Scene& scene,
                                                     std::span<const sim::CutRecord> records) {
  const boost::json::object* o = body.if_object();
  const boost::json::value* given = o ? o->if_contains("materials") : nullptr;
  if (!given || !given->is_object()) {
    return badParam(
        "materials",
        "materials: expected an object {\"NAME\": {\"PARAM\": value}} (GET lists them)");
  }
  render::MaterialTable table = defaults(scene, records);
  std::lock_guard lock(mutex_);
  std::map<std::string, Values> next = set_;
  for (const auto& [name_view, params] : given->as_object()) {
    const std::string name(name_view);
    const std::string field = "materials." + name;
    const auto& all = table.materials();
    auto material = std::find_if(all.begin(), all.end(),
                                 [&](const render::Material& m) { return m.name == name; });
    if (material == all.end()) {
      std::string known;
      for (const render::Material& m : all) known += (known.empty() ? "" : ", ") + m.name;
      return ServiceError{
          404, "no_material",
          field + ": the session has no material \"" + name + "\" (it has " + known + ")", field};
    }
    if (!params.is_object()) return badParam(field, field + ": expected an object of parameters");
    render::Material probe = *material;
    for (const auto& [param_view, value] : params.as_object()) {
      const std::string param_field = field + "." + std::string(param_view);
      const render::ParamInfo* info = render::findMaterialParam(param_view);
      if (!info) {
        return badParam(param_field, param_field + ": not a material parameter");
      }
      std::vector<double> numbers;
      if (const auto n = number(value)) {
        numbers.push_back(*n);
      } else if (value.is_array()) {
        for (const boost::json::value& x : value.as_array()) {
          const auto n2 = number(x);
          if (!n2) return badParam(param_field, param_field + ": expected numbers");
          numbers.push_back(*n2);
        }
      } else {
        return badParam(param_field, param_field + ": expected a number or [x, y, z]");
      }
      if (auto s = render::setParamValue(probe, *info, numbers); !s) {
        return badParam(param_field, field + "." + s.error().message);
      }
      next[name][std::string(param_view)] = std::move(numbers);
    }
  }
  set_ = std::move(next);
  generation_.fetch_add(1, std::memory_order_acq_rel);
  return std::nullopt;
}

void MaterialSettings::apply(render::MaterialTable& table) const {
  std::lock_guard lock(mutex_);
  if (set_.empty()) return;
  for (std::uint32_t i = 0; i < table.materials().size(); ++i) {
    render::Material& m = table.material(i);
    const auto it = set_.find(m.name);
    if (it == set_.end()) continue;
    for (const auto& [param, value] : it->second) {
      // Checked when set: this cannot fail.
      (void)render::setParamValue(m, *render::findMaterialParam(param), value);
    }
  }
}

}  // namespace dextwin::server
