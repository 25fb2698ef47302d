#include "data_directory.h"

#include "journal.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <string_view>
#include <system_error>
#include <utility>

namespace dextwin::server {

sim::Result<DataDirectory> DataDirectory::open(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec)
    return sim::Error{"--data " + dir.string() + ": cannot make the directory: " + ec.message()};
  if (!std::filesystem::is_directory(dir, ec)) {
    return sim::Error{"--data " + dir.string() + ": not a directory"};
  }
  const std::filesystem::path lock_path = dir / "LOCK";
  const int fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) {
    return sim::Error{"--data " + dir.string() + ": cannot open " + lock_path.string() + ": " +
                      std::generic_category().message(errno)};
  }
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    char owner[32] = {};
    const ssize_t n = ::pread(fd, owner, sizeof owner - 1, 0);
    ::close(fd);
    if (error == EWOULDBLOCK) {
      return sim::Error{"--data " + dir.string() + ": in use by another dextwin-server (pid " +
                        std::string(owner, n > 0 ? static_cast<std::size_t>(n) : 0) + ")"};
    }
    return sim::Error{"--data " + dir.string() + ": cannot lock " + lock_path.string() + ": " +
                      std::generic_category().message(error)};
  }
  const std::string pid = std::to_string(::getpid());
  if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, pid.data(), pid.size(), 0) < 0) {
    const int error = errno;
    ::close(fd);
    return sim::Error{"--data " + dir.string() +
                      ": not writable: " + std::generic_category().message(error)};
  }
  return DataDirectory(dir, fd);
}

DataDirectory::DataDirectory(std::filesystem::path path, int lock_fd)
    : path_(std::move(path)), lock_fd_(lock_fd) {}

DataDirectory::DataDirectory(DataDirectory&& other) noexcept
    : path_(std::move(other.path_)), lock_fd_(std::exchange(other.lock_fd_, -1)) {}

DataDirectory& DataDirectory::operator=(DataDirectory&& other) noexcept {
  if (this != &other) {
    if (lock_fd_ >= 0) ::close(lock_fd_);
    path_ = std::move(other.path_);
    lock_fd_ = std::exchange(other.lock_fd_, -1);
  }
  return *this;
}

DataDirectory::~DataDirectory() {
  if (lock_fd_ >= 0) ::close(lock_fd_);  // closing lets go of the flock
}

std::vector<std::string> DataDirectory::journals() const {
  std::vector<std::string> ids;
  const std::string temporary_suffix = std::string(kJournalSuffix) + ".tmp";
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(path_, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.ends_with(temporary_suffix)) {
      std::filesystem::remove(entry.path(), ec);
      continue;
    }
    if (name.ends_with(kJournalSuffix) && entry.is_regular_file(ec)) {
      ids.push_back(name.substr(0, name.size() - kJournalSuffix.size()));
    }
  }
  std::sort(ids.begin(), ids.end());
  return ids;
}

}  // namespace dextwin::server
