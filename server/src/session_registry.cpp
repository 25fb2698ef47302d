#include "session_registry.h"

#include <algorithm>
#include <cctype>

namespace dextwin::server {
namespace {

bool validId(const std::string& id) {
  return !id.empty() && id.size() <= 64 && std::all_of(id.begin(), id.end(), [](unsigned char c) {
    return std::isalnum(c) || c == '_' || c == '-';
  });
}

}  // namespace

SessionRegistry::SessionRegistry(
    const RegistryOptions& options,
    std::function<void(const std::shared_ptr<SessionHost>&)> on_publish,
    std::function<void(const std::shared_ptr<SessionHost>&)> on_remove)
    : options_(options), on_publish_(std::move(on_publish)), on_remove_(std::move(on_remove)) {}

std::variant<std::shared_ptr<SessionHost>, ServiceError> SessionRegistry::create(
    std::string id, const sim::Scene& scene) {
  {
    std::lock_guard lock(mutex_);
    if (id.empty()) {
      do {
        id = "s" + std::to_string(next_id_++);
      } while (sessions_.contains(id));
    } else if (!validId(id)) {
      return ServiceError{400, "bad_id",
                          "id \"" + id + "\" must be 1 to 64 letters, digits, '_' or '-'", "id"};
    }
    if (sessions_.contains(id)) {
      return ServiceError{409, "session_exists", "a session \"" + id + "\" exists already", "id"};
    }
    if (sessions_.size() >= options_.max_sessions) {
      return ServiceError{429, "too_many_sessions",
                          std::to_string(sessions_.size()) + " sessions are open, the most this " +
                              "server takes (--max-sessions " +
                              std::to_string(options_.max_sessions) + ")",
                          ""};
    }
  }
  sim::SessionOptions session_options;
  session_options.threads = options_.threads;
  session_options.mesher.lod_errors_mm = options_.lod_errors_mm;
  session_options.mesher.cluster_chunks = options_.cluster_chunks;
  auto session = sim::Session::create(scene, session_options);
  if (!session) return ServiceError{400, "bad_scene", session.error().message, "scene"};
  auto host = std::make_shared<SessionHost>(id, scene, std::move(session).value(), options_.host);
  std::weak_ptr<SessionHost> weak = host;
  host->setPublishListener([this, weak] {
    if (auto h = weak.lock(); h && on_publish_) on_publish_(h);
  });
  std::lock_guard lock(mutex_);
  if (sessions_.contains(id)) {  // made meanwhile by another request
    return ServiceError{409, "session_exists", "a session \"" + id + "\" exists already", "id"};
  }
  sessions_.emplace(id, host);
  return host;
}

std::shared_ptr<SessionHost> SessionRegistry::find(const std::string& id) const {
  std::lock_guard lock(mutex_);
  const auto it = sessions_.find(id);
  return it == sessions_.end() ? nullptr : it->second;
}

std::vector<std::shared_ptr<SessionHost>> SessionRegistry::list() const {
  std::lock_guard lock(mutex_);
  std::vector<std::shared_ptr<SessionHost>> out;
  for (const auto& [id, host] : sessions_) out.push_back(host);
  return out;
}

bool SessionRegistry::remove(const std::string& id) {
  std::shared_ptr<SessionHost> host;
  {
    std::lock_guard lock(mutex_);
    const auto it = sessions_.find(id);
    if (it == sessions_.end()) return false;
    host = std::move(it->second);
    sessions_.erase(it);
  }
  if (on_remove_) on_remove_(host);
  host->stop();  // here, not on its writer when a callback lets go of the last reference
  return true;
}

void SessionRegistry::clear() {
  std::map<std::string, std::shared_ptr<SessionHost>> all;
  {
    std::lock_guard lock(mutex_);
    all.swap(sessions_);
  }
  for (auto& [id, host] : all) {
    host->setPublishListener(nullptr);
    if (on_remove_) on_remove_(host);
    host->stop();
  }
}

std::size_t SessionRegistry::size() const {
  std::lock_guard lock(mutex_);
  return sessions_.size();
}

}  // namespace dextwin::server
