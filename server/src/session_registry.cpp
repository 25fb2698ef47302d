#include "session_registry.h"

#include "dextwin/sim/scene/recording_file.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <chrono>

namespace dextwin::server {
namespace {

bool validId(const std::string& id) {
  return !id.empty() && id.size() <= 64 && std::all_of(id.begin(), id.end(), [](unsigned char c) {
    return std::isalnum(c) || c == '_' || c == '-';
  });
}

sim::SessionOptions sessionOptions(const RegistryOptions& options) {
  sim::SessionOptions session_options;
  session_options.threads = options.threads;
  session_options.mesher.lod_errors_mm = options.lod_errors_mm;
  session_options.mesher.cluster_chunks = options.cluster_chunks;
  return session_options;
}

std::int64_t unixNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

SessionRegistry::SessionRegistry(
    const RegistryOptions& options,
    std::function<void(const std::shared_ptr<SessionHost>&)> on_publish,
    std::function<void(const std::shared_ptr<SessionHost>&)> on_remove)
    : options_(options), on_publish_(std::move(on_publish)), on_remove_(std::move(on_remove)) {}

std::variant<std::shared_ptr<SessionHost>, ServiceError> SessionRegistry::create(
    std::string id, const sim::Scene& scene, std::string_view scene_json) {
  std::filesystem::path data_dir;
  {
    std::lock_guard lock(mutex_);
    if (id.empty()) {
      do {
        id = "s" + std::to_string(next_id_++);
      } while (sessions_.contains(id) || making_.contains(id));
    } else if (!validId(id)) {
      return ServiceError{400, "bad_id",
                          "id \"" + id + "\" must be 1 to 64 letters, digits, '_' or '-'", "id"};
    }
    if (sessions_.contains(id) || making_.contains(id)) {
      return ServiceError{409, "session_exists", "a session \"" + id + "\" exists already", "id"};
    }
    const std::size_t open = sessions_.size() + making_.size();
    if (open >= options_.max_sessions) {
      return ServiceError{429, "too_many_sessions",
                          std::to_string(open) + " sessions are open, the most this " +
                              "server takes (--max-sessions " +
                              std::to_string(options_.max_sessions) + ")",
                          ""};
    }
    making_.insert(id);
    if (data_) data_dir = data_->path();
  }
  // The id is this call's until it is registered or given up.
  const auto giveUp = [&](ServiceError e) {
    std::lock_guard lock(mutex_);
    making_.erase(id);
    return e;
  };
  auto session = sim::Session::create(scene, sessionOptions(options_));
  if (!session) return giveUp({400, "bad_scene", session.error().message, "scene"});
  HostJournal journal;
  if (!data_dir.empty()) {
    auto start = sim::encodeRecordingStart(scene_json, unixNowNs());
    if (!start) return giveUp({400, "bad_scene", start.error().message, "scene"});
    journal.path = journalPath(data_dir, id);
    journal.policy = options_.sync;
    auto made = Journal::create(journal.path, *start, options_.sync, options_.host.metrics);
    if (!made) {
      spdlog::error("session {} not made: {}", id, made.error().message);
      return giveUp({500, "journal_failed", "the session's journal: " + made.error().message, ""});
    }
    journal.open = std::move(made).value();
  }
  auto host = std::make_shared<SessionHost>(id, scene, std::move(session).value(), options_.host,
                                            std::move(journal));
  listen(host);
  std::lock_guard lock(mutex_);
  making_.erase(id);
  sessions_.emplace(id, host);
  return host;
}

std::size_t SessionRegistry::recover(DataDirectory data) {
  const std::vector<std::string> ids = data.journals();
  std::size_t recovered = 0;
  for (const std::string& id : ids) {
    const std::filesystem::path path = journalPath(data.path(), id);
    // Kept, not deleted: a person may still read what is in it.
    const auto setAside = [&](const std::string& why) {
      std::filesystem::path aside = path;
      aside += ".unreadable";
      std::error_code ec;
      std::filesystem::rename(path, aside, ec);
      spdlog::error("{}: {}; not recovered, renamed {}{}", path.string(), why, aside.string(),
                    ec ? " (failed: " + ec.message() + ")" : std::string());
    };
    if (!validId(id)) {
      setAside("\"" + id + "\" is not a session id");
      continue;
    }
    auto bytes = sim::readRecordingBytes(path.string());
    if (!bytes) {
      spdlog::error("{}: not recovered: {}", path.string(), bytes.error().message);
      continue;
    }
    auto shared = std::make_shared<const std::string>(std::move(bytes).value());
    auto reader = sim::RecordingReader::open(*shared);
    if (!reader) {
      setAside(reader.error().message);
      continue;
    }
    auto session = sim::Session::create(reader->scene(), sessionOptions(options_));
    if (!session) {
      setAside("its scene: " + session.error().message);
      continue;
    }
    HostJournal journal;
    journal.recovered = shared;
    journal.path = path;
    journal.policy = options_.sync;
    auto host = std::make_shared<SessionHost>(id, std::move(*reader).takeScene(),
                                              std::move(session).value(), options_.host,
                                              std::move(journal));
    listen(host);
    std::lock_guard lock(mutex_);
    sessions_.emplace(id, std::move(host));
    ++recovered;
  }
  std::lock_guard lock(mutex_);
  if (sessions_.size() > options_.max_sessions) {
    spdlog::warn("{} sessions recovered, more than --max-sessions {}: none is made until fewer",
                 sessions_.size(), options_.max_sessions);
  }
  data_ = std::move(data);
  return recovered;
}

bool SessionRegistry::recovering() const {
  std::lock_guard lock(mutex_);
  return std::any_of(sessions_.begin(), sessions_.end(),
                     [](const auto& entry) { return !entry.second->recovered(); });
}

void SessionRegistry::listen(const std::shared_ptr<SessionHost>& host) {
  std::weak_ptr<SessionHost> weak = host;
  host->setPublishListener([this, weak] {
    if (auto h = weak.lock(); h && on_publish_) on_publish_(h);
  });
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
  // Here, not on its writer when a callback lets go of the last reference.
  if (sim::Status s = host->deleteJournal(); !s) {
    spdlog::error("session {} deleted, but: {}", id, s.error().message);
  }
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
