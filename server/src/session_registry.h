// SessionRegistry: the server's sessions by id — created from a scene, listed, found, deleted —
// with a bound on how many may be open, and with a data directory their journals: a session made
// gets its journal (its scene in the header) before it is acknowledged, one deleted loses it, and
// recover() brings back every session the directory holds. Thread-safe. Internal to
// dextwin_server.
#pragma once

#include "data_directory.h"
#include "journal.h"
#include "service_error.h"
#include "session_host.h"

#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace dextwin::server {

struct RegistryOptions {
  std::size_t max_sessions = 32;
  int threads = 1;  // per session: its cutting and meshing
  // The surface the renderer draws: levels of detail (mm) and cluster tiers (chunks per side).
  // None by default: a live session re-meshes after every batch, and a cluster is made again
  // whenever one of its chunks changes (seconds for a tier of 16³ chunks), which a 2 kHz stream
  // cannot wait for.
  std::vector<double> lod_errors_mm;
  std::vector<int> cluster_chunks;
  HostOptions host;
  SyncPolicy sync;  // the journals' (with a data directory)
};

class SessionRegistry {
 public:
  // `on_publish(host)` runs on a session's writer after each publish; `on_remove(host)` when a
  // session is deleted.
  SessionRegistry(const RegistryOptions& options,
                  std::function<void(const std::shared_ptr<SessionHost>&)> on_publish,
                  std::function<void(const std::shared_ptr<SessionHost>&)> on_remove);

  // An id is 1 to 64 of [A-Za-z0-9_-]; empty: one is made ("s1", "s2", ...). The session starts
  // from the scene's raw stock (its own processes are not run: samples cut it).
  // `scene_json` is `scene` in the protobuf JSON mapping: what the journal's header keeps.
  std::variant<std::shared_ptr<SessionHost>, ServiceError> create(std::string id,
                                                                  const sim::Scene& scene,
                                                                  std::string_view scene_json);
  // Takes the data directory: from now on sessions are journaled there. Every journal in it
  // becomes a session again, which replays it on its writer (recovering() until all have); a
  // journal that cannot be read is renamed *.unreadable and logged. The sessions recovered.
  std::size_t recover(DataDirectory data);
  bool recovering() const;
  std::shared_ptr<SessionHost> find(const std::string& id) const;
  std::vector<std::shared_ptr<SessionHost>> list() const;
  bool remove(const std::string& id);
  // Removes every session, after stopping their publish notifications (for shutdown).
  void clear();
  std::size_t size() const;

 private:
  // `on_publish_` runs after each of the host's publishes (the host held weakly).
  void listen(const std::shared_ptr<SessionHost>& host);

  RegistryOptions options_;
  std::function<void(const std::shared_ptr<SessionHost>&)> on_publish_;
  std::function<void(const std::shared_ptr<SessionHost>&)> on_remove_;
  mutable std::mutex mutex_;
  std::map<std::string, std::shared_ptr<SessionHost>> sessions_;
  std::set<std::string> making_;  // ids being made (their journals being written)
  std::optional<DataDirectory> data_;
  std::uint64_t next_id_ = 1;
};

}  // namespace dextwin::server
