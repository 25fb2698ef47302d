// MaterialSettings: the shader parameters a session's viewers have set, per material by name
// (render/material_params.h lists them), kept across new cut materials and renderer rebuilds;
// the JSON of GET|PUT /api/v1/sessions/{id}/params and gRPC's Params/SetParams. Thread-safe: the
// front ends write it, the render thread applies it to the materials it draws with. Internal to
// dextwin_server.
#pragma once

#include "service_error.h"

#include "dextwin/render/material.h"
#include "dextwin/sim/kernel/tri_dexel.h"
#include "dextwin/sim/process/scene.h"

#include <boost/json/object.hpp>
#include <boost/json/value.hpp>

#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace dextwin::server {

class MaterialSettings {
 public:
  // {"generation": N, "materials": [{"name", "params": [{"name", "type", "min", "max", "label",
  // "value"}]}]}: every material the session's surfaces have now (the stock, and one per
  // process, tool and tooth that has cut), each parameter with its current value.
  boost::json::object list(const sim::Scene& scene, std::span<const sim::CutRecord> records) const;
  // Body {"materials": {"NAME": {"PARAM": number | [r, g, b]}}}: all of it applied, or none
  // (an error naming the field: "materials.stock.roughness: 1.5 is outside 0.02 ... 1").
  std::optional<ServiceError> update(const boost::json::value& body, const sim::Scene& scene,
                                     std::span<const sim::CutRecord> records);
  // Sets what was set on the materials of `table` that carry those names.
  void apply(render::MaterialTable& table) const;
  // Rises with every update (a frame drawn with an older one is drawn again).
  std::uint64_t generation() const { return generation_.load(std::memory_order_acquire); }

 private:
  using Values = std::map<std::string, std::vector<double>>;  // parameter -> value
  mutable std::mutex mutex_;
  std::map<std::string, Values> set_;  // material name -> what was set
  std::atomic<std::uint64_t> generation_{0};
};

}  // namespace dextwin::server
