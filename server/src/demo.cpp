#include "demo.h"

#include "assets.h"

#include "dextwin/sim/process/recording.h"
#include "dextwin/sim/scene/scene_load.h"

#include <boost/json/parse.hpp>
#include <boost/json/serialize.hpp>

namespace dextwin::server {
namespace {

constexpr std::chrono::seconds kRest{4};  // the finished pocket is shown this long
// The demo's lattice: coarser than the scene's 0.1 mm, so that a machine without a GPU starts it
// in about a second and keeps up with 2 kHz samples (the walls and floor stay exact: dual
// contouring places them from the dexels' hermite data).
constexpr double kDemoResolutionMm = 0.25;

}  // namespace

sim::Result<std::unique_ptr<Demo>> Demo::start(SessionRegistry& registry,
                                               std::shared_ptr<spdlog::logger> logger,
                                               std::string id) {
  boost::json::value json = boost::json::parse(demoSceneJson());
  json.as_object()["settings"].as_object()["resolution_mm"] = kDemoResolutionMm;
  std::string scene_json = boost::json::serialize(json);
  auto scene = sim::loadSceneJson(scene_json);
  if (!scene) return sim::Error{"the demo scene: " + scene.error().message};
  sim::RecordOptions options;
  options.producer_id = "demo";
  auto batches = sim::recordScene(*scene, options);
  if (!batches) return sim::Error{"the demo recording: " + batches.error().message};
  return std::unique_ptr<Demo>(new Demo(registry, std::move(logger), std::move(id),
                                        std::move(scene).value(), std::move(scene_json),
                                        std::move(batches).value()));
}

Demo::Demo(SessionRegistry& registry, std::shared_ptr<spdlog::logger> logger, std::string id,
           sim::Scene scene, std::string scene_json, std::vector<sim::SampleBatch> batches)
    : registry_(registry),
      logger_(std::move(logger)),
      id_(std::move(id)),
      scene_(std::move(scene)),
      scene_json_(std::move(scene_json)),
      batches_(std::move(batches)) {
  thread_ = std::thread([this] { run(); });
}

Demo::~Demo() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  stop_.notify_all();
  thread_.join();
}

bool Demo::sleepUntil(Clock::time_point when) {
  std::unique_lock lock(mutex_);
  return !stop_.wait_until(lock, when, [&] { return stopping_; });
}

void Demo::run() {
  for (std::uint64_t round = 1;; ++round) {
    registry_.remove(id_);
    auto made = registry_.create(id_, scene_, scene_json_);
    if (auto* e = std::get_if<ServiceError>(&made)) {
      logger_->error("demo: session {} not made: {}", id_, e->message);
      return;
    }
    const auto host = std::get<std::shared_ptr<SessionHost>>(made);
    logger_->info("demo: round {}: {} batches of the {} scene", round, batches_.size(),
                  scene_.name);
    const Clock::time_point start = Clock::now();
    const std::int64_t t0 = batches_.front().trajectory.front().time_ns;
    for (const sim::SampleBatch& recorded : batches_) {
      // At machine speed: a batch goes when its last sample has been measured.
      const std::int64_t t = recorded.trajectory.back().time_ns - t0;
      if (!sleepUntil(start + std::chrono::nanoseconds(t))) return;
      sim::SampleBatch batch = recorded;
      while (!host->submit(std::move(batch), Clock::now(), {})) {  // full: wait for the writer
        if (host->stopped()) break;  // deleted (by a client): the next round makes it again
        if (!sleepUntil(Clock::now() + std::chrono::milliseconds(5))) return;
      }
    }
    if (!sleepUntil(Clock::now() + kRest)) return;
  }
}

}  // namespace dextwin::server
