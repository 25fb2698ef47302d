// libFuzzer target: a SampleBatch as the ingest paths receive it — protobuf bytes (/ws/ingest,
// gRPC, journals) and protobuf JSON (REST) — decoded, encoded back and applied to a live session
// of a small block, which must refuse what is wrong and never crash on it.
#include "dextwin/sim/process/session.h"
#include "dextwin/sim/scene/sample_load.h"
#include "dextwin/sim/scene/scene_load.h"

#include <cstdint>
#include <cstdlib>
#include <string_view>

namespace {

constexpr const char* kScene = R"({"name": "block",
  "stock": {"box": {"min_mm": {"x": 0, "y": 0, "z": 0}, "max_mm": {"x": 20, "y": 20, "z": 10}}},
  "tools": [{"id": 1, "flat_end_mill": {"radius_mm": 2, "length_mm": 30}},
            {"id": 2, "ball_end_mill": {"radius_mm": 1.5, "length_mm": 30}}],
  "settings": {"resolution_mm": 1}})";

const dextwin::sim::Scene& scene() {
  static const dextwin::sim::Scene s = *dextwin::sim::loadSceneJson(kScene);
  return s;
}

void exercise(const dextwin::sim::SampleBatch& batch) {
  // Its bytes read back to the same bytes.
  const std::string bytes = dextwin::sim::serializeSampleBatch(batch);
  auto again = dextwin::sim::parseSampleBatch(bytes);
  if (!again || dextwin::sim::serializeSampleBatch(*again) != bytes) std::abort();
  auto session = dextwin::sim::Session::create(scene());
  if (!session) std::abort();
  const dextwin::sim::BatchOutcome first = session->apply(batch);
  // Applied twice: the second is a duplicate, or refused as the first was.
  const dextwin::sim::BatchOutcome second = session->apply(batch);
  if (first.accepted && !(second.accepted && second.duplicate)) std::abort();
  if (!first.accepted && (first.field.empty() || first.reason.empty())) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  if (auto batch = dextwin::sim::parseSampleBatch(bytes)) exercise(*batch);
  if (auto batch = dextwin::sim::loadSampleBatchJson(bytes)) exercise(*batch);
  return 0;
}
