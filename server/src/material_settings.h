// MaterialSettings: the shader parameters a session's viewers have set — per material by name,
// and the frame's — validated against the renderer's parameter list (ShaderParameters: every
// annotated uniform of its shaders, render/parameter_schema.h), kept across new cut materials,
// renderer rebuilds and shader reloads; and the session's environment (a name or an image file,
// render/environment_source.h). The JSON of GET|PUT /api/v1/sessions/{id}/params and gRPC's
// Params/SetParams. Thread-safe: the front ends write it, the render thread applies it to the
// materials, frame settings and environment it draws with. Internal to dextwin_server.
#pragma once

#include "service_error.h"

#include "dextwin/render/environment_source.h"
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
#include <filesystem>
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

// Where a session's environment comes from: what it starts with and where names are looked up.
struct EnvironmentOptions {
  // kProceduralEnvironment, a name installed in `directories`, or an image file (taken as it
  // is: the server checked it at start-up); empty: render::defaultEnvironment(directories).
  std::string value;
  std::vector<std::filesystem::path> directories = render::defaultEnvironmentDirectories();
};

// The environment the render thread is asked for: the value, and the request it belongs to
// (rising with every update that names one; 0 for the one the session started with).
struct EnvironmentRequest {
  std::string value;
  std::uint64_t request = 0;
};

class MaterialSettings {
 public:
  // `logger` (null: none) hears what a shader reload did to the values set; `session` names
  // the session there.
  explicit MaterialSettings(std::shared_ptr<spdlog::logger> logger = nullptr,
                            std::string session = {}, EnvironmentOptions environment = {});

  // {"generation": N, "shader_revision": R, "materials": [{"name", "params": [{"name", "type",
  // "min", "max", "label", "default", "value"}]}], "frame": {"params": [...]}, "environment":
  // {"value", "options", "label", and "error" when the last one asked for could not be made}}:
  // every material the session's surfaces have now (the stock, and one per process, tool and
  // tooth that has cut), each material parameter with its current value; the frame's parameters
  // once; the environment, with kProceduralEnvironment and every one installed as options (and
  // the value, when it is a file, last).
  // `frame`: the frame's settings before anything set (the scene's legend ranges).
  boost::json::object list(const ShaderParameters& params, const sim::Scene& scene,
                           std::span<const sim::CutRecord> records,
                           render::FrameSettings frame = {}) const;
  // Body {"materials": {"NAME": {"PARAM": number | [x, y, ...] | bool}}, "frame": {"PARAM":
  // ...}, "environment": "NAME" | "FILE"} (any part may be left out, not all): all of it
  // applied, or none (an error naming the field: "materials.stock.roughness: 1.5 is outside
  // 0.02 ... 1", "environment \"indoor\": no such environment; installed: procedural, ...").
  std::optional<ServiceError> update(const boost::json::value& body, const ShaderParameters& params,
                                     const sim::Scene& scene,
                                     std::span<const sim::CutRecord> records);
  // Sets what was set on the materials of `table` that carry those names, and on `frame`.
  void apply(const ShaderParameters& params, render::MaterialTable& table,
             render::FrameSettings& frame) const;
  // Rises with every update, and when a shader reload changed a value set (a frame drawn with
  // an older one is drawn again).
  std::uint64_t generation() const { return generation_.load(std::memory_order_acquire); }

  // The environment its frames should show now (the render thread's, before each draw).
  EnvironmentRequest environment() const;
  // Where names are looked up (fixed at construction).
  const std::vector<std::filesystem::path>& environmentDirectories() const {
    return environment_directories_;
  }
  // The render thread's answer to `request`: `shown` is the environment it draws with now, and
  // `error` why the one asked for could not be made ("": it was). A failure of the newest
  // request puts `shown` back as the value and keeps the error for list(); an answer to an
  // older request (another came meanwhile) changes nothing.
  void environmentOutcome(std::uint64_t request, const std::string& shown,
                          const std::string& error);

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
  const std::vector<std::filesystem::path> environment_directories_;
  std::string environment_;  // as set (a name, or a file as given), or as shown after a failure
  std::uint64_t environment_request_ = 0;
  std::string environment_error_;  // the newest request's failure
};

}  // namespace dextwin::server
