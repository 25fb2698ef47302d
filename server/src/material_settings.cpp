#include "material_settings.h"

#include "dextwin/render/parameter_values.h"
#include "dextwin/sim/core/format.h"

#include <algorithm>

namespace dextwin::server {
namespace {

using render::ParameterScope;
using render::ParamInfo;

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
  if (v.is_bool()) return v.as_bool() ? 1.0 : 0.0;
  return std::nullopt;
}

ServiceError badParam(const std::string& field, const std::string& message) {
  return {400, "bad_param", message, field};
}

boost::json::value jsonValue(const ParamInfo& p, const std::vector<double>& v) {
  const auto one = [&](double x) -> boost::json::value {
    if (p.type == render::ParameterType::Int) return static_cast<std::int64_t>(x);
    if (p.type == render::ParameterType::Bool) return x != 0.0;
    return x;
  };
  if (v.size() == 1) return one(v[0]);
  boost::json::array a;
  for (double x : v) a.push_back(one(x));
  return a;
}

boost::json::value bound(const std::optional<double>& b) {
  return b ? boost::json::value(*b) : boost::json::value(nullptr);
}

boost::json::object describe(const ParamInfo& p, const std::vector<double>& value) {
  return {{"name", p.name},
          {"type", render::paramTypeName(p.type)},
          {"min", bound(p.min)},
          {"max", bound(p.max)},
          {"label", p.label},
          {"default", jsonValue(p, p.default_value)},
          {"value", jsonValue(p, value)}};
}

// A value as given: one number (a bool counts as 0 or 1) or an array of them.
std::optional<ServiceError> numbersOf(const boost::json::value& value, const std::string& field,
                                      std::vector<double>& numbers) {
  if (const auto n = number(value)) {
    numbers.push_back(*n);
  } else if (value.is_array()) {
    for (const boost::json::value& x : value.as_array()) {
      const auto n2 = number(x);
      if (!n2) return badParam(field, field + ": expected numbers");
      numbers.push_back(*n2);
    }
  } else {
    return badParam(field, field + ": expected a number or [x, y, ...]");
  }
  return std::nullopt;
}

// Checks `given` (an object of parameters of `scope`) into `next`; `prefix` is "materials.NAME"
// or "frame".
std::optional<ServiceError> checkAll(const boost::json::value& given, ParameterScope scope,
                                     const render::ParameterSchema& schema,
                                     const std::string& prefix,
                                     std::map<std::string, std::vector<double>>& next) {
  if (!given.is_object()) return badParam(prefix, prefix + ": expected an object of parameters");
  for (const auto& [param_view, value] : given.as_object()) {
    const std::string field = prefix + "." + std::string(param_view);
    const ParamInfo* info = schema.find(scope, param_view);
    if (!info) {
      return badParam(field, field +
                                 (scope == ParameterScope::Frame ? ": not a frame parameter"
                                                                 : ": not a material parameter") +
                                 " (GET lists them)");
    }
    std::vector<double> numbers;
    if (auto bad = numbersOf(value, field, numbers)) return bad;
    if (auto s = render::checkParamValue(*info, numbers); !s) {
      return badParam(field, prefix + "." + s.error().message);
    }
    next[std::string(param_view)] = std::move(numbers);
  }
  return std::nullopt;
}

}  // namespace

MaterialSettings::MaterialSettings(std::shared_ptr<spdlog::logger> logger, std::string session,
                                   EnvironmentOptions environment)
    : logger_(std::move(logger)),
      session_(std::move(session)),
      environment_directories_(std::move(environment.directories)),
      environment_(environment.value.empty()
                       ? render::defaultEnvironment(environment_directories_).name
                       : std::move(environment.value)) {}

EnvironmentRequest MaterialSettings::environment() const {
  std::lock_guard lock(mutex_);
  return {environment_, environment_request_};
}

void MaterialSettings::environmentOutcome(std::uint64_t request, const std::string& shown,
                                          const std::string& error) {
  std::lock_guard lock(mutex_);
  if (request != environment_request_) return;  // a newer request is on its way
  environment_error_ = error;
  if (!error.empty()) environment_ = shown;
}

void MaterialSettings::reconcileLocked(const ShaderParameters& params) const {
  if (params.revision <= reconciled_) return;
  reconciled_ = params.revision;
  bool changed = false;
  const auto note = [&](const std::string& field, const std::string& what) {
    changed = true;
    if (logger_)
      logger_->warn("session {}: shader reload (parameter list revision {}): {} {}", session_,
                    params.revision, field, what);
  };
  const auto bring = [&](Values& values, ParameterScope scope, const std::string& prefix) {
    for (auto it = values.begin(); it != values.end();) {
      const std::string field = prefix + "." + it->first;
      const ParamInfo* info = params.schema.find(scope, it->first);
      if (!info) {
        note(field, "dropped: the shaders no longer declare an annotated u_" + it->first);
        it = values.erase(it);
        continue;
      }
      if (it->second.size() != render::componentCount(info->type)) {
        note(field, "dropped: it is a " + std::string(render::paramTypeName(info->type)) + " now");
        it = values.erase(it);
        continue;
      }
      if (!render::checkParamValue(*info, it->second)) {
        std::vector<double> clamped = render::clampParamValue(*info, it->second);
        std::string from, to;
        for (std::size_t i = 0; i < clamped.size(); ++i) {
          from += (i ? ", " : "") + sim::formatNumber(it->second[i]);
          to += (i ? ", " : "") + sim::formatNumber(clamped[i]);
        }
        note(field, "clamped from " + from + " to " + to + " (its range changed)");
        it->second = std::move(clamped);
      }
      ++it;
    }
  };
  for (auto it = set_.begin(); it != set_.end();) {
    bring(it->second, ParameterScope::Material, "materials." + it->first);
    it = it->second.empty() ? set_.erase(it) : std::next(it);
  }
  bring(frame_, ParameterScope::Frame, "frame");
  if (changed) generation_.fetch_add(1, std::memory_order_acq_rel);
}

boost::json::object MaterialSettings::list(const ShaderParameters& params, const sim::Scene& scene,
                                           std::span<const sim::CutRecord> records,
                                           render::FrameSettings frame) const {
  render::MaterialTable table = defaults(scene, records);
  apply(params, table, frame);
  const std::vector<const ParamInfo*> material_params =
      params.schema.inScope(ParameterScope::Material);
  boost::json::array materials;
  for (const render::Material& m : table.materials()) {
    boost::json::array list;
    for (const ParamInfo* p : material_params)
      list.push_back(describe(*p, render::materialParamValue(m, *p)));
    materials.push_back(boost::json::object{{"name", m.name}, {"params", std::move(list)}});
  }
  boost::json::array frame_list;
  for (const ParamInfo* p : params.schema.inScope(ParameterScope::Frame))
    frame_list.push_back(describe(*p, render::frameParamValue(frame, *p)));
  // The directories are listed outside the lock (the render thread takes it every draw).
  const std::vector<render::EnvironmentSource> installed =
      render::installedEnvironments(environment_directories_);
  std::string value, error;
  {
    std::lock_guard lock(mutex_);
    value = environment_;
    error = environment_error_;
  }
  boost::json::array options;
  bool listed = false;
  for (const render::EnvironmentSource& e : installed) {
    listed = listed || e.name == value;
    options.push_back(boost::json::string(e.name));
  }
  if (!listed) options.push_back(boost::json::string(value));  // a file, as given
  boost::json::object environment{
      {"value", value}, {"options", std::move(options)}, {"label", "Environment"}};
  if (!error.empty()) environment["error"] = error;
  return {{"generation", generation()},
          {"shader_revision", params.revision},
          {"materials", std::move(materials)},
          {"frame", boost::json::object{{"params", std::move(frame_list)}}},
          {"environment", std::move(environment)}};
}

std::optional<ServiceError> MaterialSettings::update(const boost::json::value& body,
                                                     const ShaderParameters& params,
                                                     const sim::Scene& scene,
                                                     std::span<const sim::CutRecord> records) {
  const boost::json::object* o = body.if_object();
  const boost::json::value* given = o ? o->if_contains("materials") : nullptr;
  const boost::json::value* given_frame = o ? o->if_contains("frame") : nullptr;
  const boost::json::value* given_environment = o ? o->if_contains("environment") : nullptr;
  if ((!given && !given_frame && !given_environment) || (given && !given->is_object())) {
    return badParam("materials",
                    "materials: expected an object {\"NAME\": {\"PARAM\": value}} (and/or "
                    "\"frame\": {\"PARAM\": value}, \"environment\": \"NAME\"; GET lists them)");
  }
  // The environment is looked up before the lock: the directories are fixed, and a listing
  // should not hold up the render thread.
  std::optional<render::EnvironmentSource> next_environment;
  if (given_environment) {
    const boost::json::string* value = given_environment->if_string();
    if (!value) {
      return badParam("environment",
                      "environment: expected a name or the path of an image file (GET lists the "
                      "names)");
    }
    auto source = render::resolveEnvironment(std::string_view(*value), environment_directories_);
    if (!source) return badParam("environment", source.error().message);
    next_environment = std::move(source).value();
  }
  render::MaterialTable table = defaults(scene, records);
  std::lock_guard lock(mutex_);
  reconcileLocked(params);
  std::map<std::string, Values> next = set_;
  Values next_frame = frame_;
  if (given) {
    for (const auto& [name_view, material_params] : given->as_object()) {
      const std::string name(name_view);
      const std::string field = "materials." + name;
      const auto& all = table.materials();
      const auto material = std::find_if(all.begin(), all.end(),
                                         [&](const render::Material& m) { return m.name == name; });
      if (material == all.end()) {
        std::string known;
        for (const render::Material& m : all) known += (known.empty() ? "" : ", ") + m.name;
        return ServiceError{
            404, "no_material",
            field + ": the session has no material \"" + name + "\" (it has " + known + ")", field};
      }
      if (auto bad =
              checkAll(material_params, ParameterScope::Material, params.schema, field, next[name]))
        return bad;
    }
  }
  if (given_frame) {
    if (auto bad =
            checkAll(*given_frame, ParameterScope::Frame, params.schema, "frame", next_frame))
      return bad;
  }
  set_ = std::move(next);
  frame_ = std::move(next_frame);
  if (next_environment) {
    environment_ = std::move(next_environment->name);
    environment_error_.clear();
    ++environment_request_;
  }
  generation_.fetch_add(1, std::memory_order_acq_rel);
  return std::nullopt;
}

void MaterialSettings::apply(const ShaderParameters& params, render::MaterialTable& table,
                             render::FrameSettings& frame) const {
  std::lock_guard lock(mutex_);
  reconcileLocked(params);
  for (const auto& [param, value] : frame_) {
    // Reconciled with this list: every name is in it, with its number of components.
    if (const ParamInfo* info = params.schema.find(ParameterScope::Frame, param))
      render::setFrameParam(frame, *info, value);
  }
  if (set_.empty()) return;
  for (std::uint32_t i = 0; i < table.materials().size(); ++i) {
    render::Material& m = table.material(i);
    const auto it = set_.find(m.name);
    if (it == set_.end()) continue;
    for (const auto& [param, value] : it->second) {
      if (const ParamInfo* info = params.schema.find(ParameterScope::Material, param))
        render::setMaterialParam(m, *info, value);
    }
  }
}

}  // namespace dextwin::server
