// Demo: the embedded demo of dextwin-server — a session "demo" of the pocket scene, fed by a
// recording of its toolpath (2 kHz samples at 3000 mm/min, 50 ms a batch) at machine speed, in a
// loop: when the pocket is finished it rests a few seconds, and a fresh session starts it again.
// Internal to dextwin_server.
#pragma once

#include "session_registry.h"

#include <spdlog/logger.h>

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

namespace dextwin::server {

class Demo {
 public:
  // Errors: the embedded scene does not load or cannot be recorded.
  static sim::Result<std::unique_ptr<Demo>> start(SessionRegistry& registry,
                                                  std::shared_ptr<spdlog::logger> logger,
                                                  std::string id = "demo");
  ~Demo();  // stops feeding (the session stays until the registry is cleared)

 private:
  Demo(SessionRegistry& registry, std::shared_ptr<spdlog::logger> logger, std::string id,
       sim::Scene scene, std::string scene_json, std::vector<sim::SampleBatch> batches);
  void run();
  // Sleeps until `when` or until stopped; false when stopped.
  bool sleepUntil(Clock::time_point when);

  SessionRegistry& registry_;
  std::shared_ptr<spdlog::logger> logger_;
  std::string id_;
  sim::Scene scene_;
  std::string scene_json_;  // what a journal keeps
  std::vector<sim::SampleBatch> batches_;
  std::mutex mutex_;
  std::condition_variable stop_;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace dextwin::server
