// DataDirectory: the server's --data DIR, held by one process at a time — made when missing,
// locked (an flock on DIR/LOCK, which holds the owner's pid: a second server on the same
// directory is refused, naming it), its session journals listed. Internal to dextwin_server.
#pragma once

#include "dextwin/sim/core/error.h"

#include <filesystem>
#include <string>
#include <vector>

namespace dextwin::server {

class DataDirectory {
 public:
  // Errors name the directory and the reason (not a directory, not writable, in use).
  static sim::Result<DataDirectory> open(const std::filesystem::path& dir);
  DataDirectory(DataDirectory&& other) noexcept;
  DataDirectory& operator=(DataDirectory&& other) noexcept;
  DataDirectory(const DataDirectory&) = delete;
  DataDirectory& operator=(const DataDirectory&) = delete;
  ~DataDirectory();  // the lock let go

  const std::filesystem::path& path() const { return path_; }
  // The ids of the sessions with a journal here, sorted. The temporary files of journals whose
  // making never finished (their sessions were never acknowledged) are deleted on the way.
  std::vector<std::string> journals() const;

 private:
  DataDirectory(std::filesystem::path path, int lock_fd);
  std::filesystem::path path_;
  int lock_fd_ = -1;
};

}  // namespace dextwin::server
