// MaterialSettings: the shader parameters a session's viewers have set — per material by name,
// and the frame's — validated against the renderer's parameter list (ShaderParameters: every
// annotated uniform of its shaders, render/parameter_schema.h), kept across new cut materials,
// renderer rebuilds and shader reloads; the JSON of GET|PUT /api/v1/sessions/{id}/params and
// gRPC's Params/SetParams. Thread-safe: the front ends write it, the render thread applies it to
// the materials and frame settings it draws with. Internal to dextwin_server.
#pragma once

#include "service_error.h"

#include "dextwin/render/frame_settings.h"
#include "dextwin/render/material.h"
#include "dextwin/render/parameter_schema.h"
#include "dextwin/sim/kernel/tri_dexel.h"
#include "dextwin/sim/process/scene.h"

#include <spdlog/logger.h>
#include <boost/json/object.hpp>
#include <boost/json/value.hpp>

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace dextwin::server {

// The parameter list the renderer serves now (FrameRenderer::parameterSchema of its shader
// library) and its revision: 1 for the list read at start, one more each time a shader reload
// changed it.
struct ShaderParameters {
  render::ParameterSchema schema;
  std::uint64_t revision = 1;
};

class MaterialSettings {
 public:
  // `logger` (null: none) hears what a shader reload did to the values set; `session` names
  // the session there.
  explicit MaterialSettings(std::shared_ptr<spdlog::logger> logger = nullptr,
                            std::string session = {});

  // {"generation": N, "shader_revision": R, "materials": [{"name", "params": [{"name", "type",
  // "min", "max", "label", "default", "value"}]}], "frame": {"params": [...]}}: every material
  // the session's surfaces have now (the stock, and one per process, tool and tooth that has
  // cut), each material parameter with its current value; the frame's parameters once.
  // `frame`: the frame's settings before anything set (the scene's legend ranges).
  boost::json::object list(const ShaderParameters& params, const sim::Scene& scene,
                           std::span<const sim::CutRecord> records,
                           render::FrameSettings frame = {}) const;
  // Body {"materials": {"NAME": {"PARAM": number | [x, y, ...] | bool}}, "frame": {"PARAM":
  // ...}} (either part may be left out): all of it applied, or none (an error naming the field:
  // "materials.stock.roughness: 1.5 is outside 0.02 ... 1").
  std::optional<ServiceError> update(const boost::json::value& body, const ShaderParameters& params,
                                     const sim::Scene& scene,
                                     std::span<const sim::CutRecord> records);
  // Sets what was set on the materials of `table` that carry those names, and on `frame`.
  void apply(const ShaderParameters& params, render::MaterialTable& table,
             render::FrameSettings& frame) const;
  // Rises with every update, and when a shader reload changed a value set (a frame drawn with
  // an older one is drawn again).
  std::uint64_t generation() const { return generation_.load(std::memory_order_acquire); }

 private:
  using Values = std::map<std::string, std::vector<double>>;  // parameter -> value
  // Brings what was set up to a newer parameter list: a value whose parameter is gone, or whose
  // type has another number of components, is dropped; one outside its new range (or no longer
  // whole for an int) is clamped into it. Each is logged. Holds mutex_.
  void reconcileLocked(const ShaderParameters& params) const;

  std::shared_ptr<spdlog::logger> logger_;
  std::string session_;
  mutable std::mutex mutex_;
  // What was set, checked against the list of revision reconciled_; reconcileLocked() (in const
  // readers too) brings it up to a newer list.
  mutable std::map<std::string, Values> set_;  // material name -> what was set
  mutable Values frame_;
  mutable std::uint64_t reconciled_ = 0;
  mutable std::atomic<std::uint64_t> generation_{0};
};

}  // namespace dextwin::server
