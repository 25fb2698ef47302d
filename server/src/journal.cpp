#include "journal.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <system_error>
#include <utility>
#include <vector>

namespace dextwin::server {
namespace {

using Clock = std::chrono::steady_clock;

std::string reason(int error) {
  return std::generic_category().message(error);
}

// Writes all of `data` at `offset`; the errno of the failure, or 0.
int writeAll(int fd, std::string_view data, std::uint64_t offset) {
  while (!data.empty()) {
    const ssize_t n = ::pwrite(fd, data.data(), data.size(), static_cast<off_t>(offset));
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    if (n == 0) return EIO;
    data.remove_prefix(static_cast<std::size_t>(n));
    offset += static_cast<std::uint64_t>(n);
  }
  return 0;
}

int syncData(int fd) {
  for (;;) {
    if (::fdatasync(fd) == 0) return 0;
    if (errno != EINTR) return errno;
  }
}

// Syncs the directory holding `path`, so that a file made, renamed or deleted in it stays so.
sim::Status syncDirectory(const std::filesystem::path& path) {
  const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : ".";
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return sim::Error{dir.string() + ": cannot open the directory: " + reason(errno)};
  const int rc = ::fsync(fd) == 0 ? 0 : errno;
  ::close(fd);
  if (rc != 0) return sim::Error{dir.string() + ": fsync of the directory failed: " + reason(rc)};
  return {};
}

}  // namespace

sim::Result<SyncPolicy> parseSyncPolicy(std::string_view text) {
  if (text == "batch") return SyncPolicy{};
  if (text == "none") return SyncPolicy{SyncPolicy::Mode::None, {}};
  constexpr std::string_view kInterval = "interval:";
  if (text.starts_with(kInterval)) {
    const std::string_view ms = text.substr(kInterval.size());
    long value = 0;
    const auto [end, ec] = std::from_chars(ms.data(), ms.data() + ms.size(), value);
    if (ec == std::errc{} && end == ms.data() + ms.size() && value >= 1 && value <= 60000) {
      return SyncPolicy{SyncPolicy::Mode::Interval, std::chrono::milliseconds(value)};
    }
    return sim::Error{"--sync " + std::string(text) +
                      ": the interval must be a whole number of milliseconds, 1 ... 60000"};
  }
  return sim::Error{"--sync " + std::string(text) + ": expected batch, interval:MS or none"};
}

std::string describe(const SyncPolicy& policy) {
  switch (policy.mode) {
    case SyncPolicy::Mode::Batch:
      return "batch";
    case SyncPolicy::Mode::Interval:
      return "interval:" + std::to_string(policy.interval.count());
    case SyncPolicy::Mode::None:
      return "none";
  }
  return "batch";
}

std::filesystem::path journalPath(const std::filesystem::path& data_dir, std::string_view id) {
  return data_dir / (std::string(id) + std::string(kJournalSuffix));
}

sim::Result<std::unique_ptr<Journal>> Journal::create(const std::filesystem::path& path,
                                                      std::string_view start,
                                                      const SyncPolicy& policy, Metrics* metrics) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec)) return sim::Error{path.string() + ": exists"};
  std::filesystem::path temporary = path;
  temporary += ".tmp";
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return sim::Error{temporary.string() + ": cannot create: " + reason(errno)};
  int rc = writeAll(fd, start, 0);
  if (rc == 0) rc = syncData(fd);
  if (rc == 0 && ::rename(temporary.c_str(), path.c_str()) != 0) rc = errno;
  if (rc != 0) {
    ::close(fd);
    ::unlink(temporary.c_str());
    return sim::Error{path.string() + ": cannot write the journal's start: " + reason(rc)};
  }
  if (sim::Status s = syncDirectory(path); !s) {
    ::close(fd);
    return s.error();
  }
  if (metrics) metrics->journal_bytes += start.size();
  return std::unique_ptr<Journal>(new Journal(path, fd, start.size(), policy, metrics));
}

sim::Result<std::unique_ptr<Journal>> Journal::reopen(const std::filesystem::path& path,
                                                      std::uint64_t valid_bytes,
                                                      const SyncPolicy& policy, Metrics* metrics) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0) return sim::Error{path.string() + ": cannot open for appending: " + reason(errno)};
  struct stat st {};
  int rc = ::fstat(fd, &st) == 0 ? 0 : errno;
  if (rc == 0 && static_cast<std::uint64_t>(st.st_size) != valid_bytes) {
    rc = ::ftruncate(fd, static_cast<off_t>(valid_bytes)) == 0 ? syncData(fd) : errno;
  }
  if (rc != 0) {
    ::close(fd);
    return sim::Error{path.string() + ": cannot cut the journal to its " +
                      std::to_string(valid_bytes) + " valid bytes: " + reason(rc)};
  }
  return std::unique_ptr<Journal>(new Journal(path, fd, valid_bytes, policy, metrics));
}

Journal::Journal(std::filesystem::path path, int fd, std::uint64_t bytes, const SyncPolicy& policy,
                 Metrics* metrics)
    : path_(std::move(path)), policy_(policy), metrics_(metrics), fd_(fd), bytes_(bytes) {
  if (policy_.mode != SyncPolicy::Mode::None) syncer_ = std::thread([this] { syncLoop(); });
}

Journal::~Journal() {
  close();
}

std::uint64_t Journal::bytes() const {
  std::lock_guard lock(mutex_);
  return bytes_;
}

sim::Status Journal::append(std::string_view record) {
  std::uint64_t at = 0;
  {
    std::lock_guard lock(mutex_);
    if (failed_) return sim::Error{*failed_};
    if (fd_ < 0) return sim::Error{path_.string() + ": the journal is closed"};
    at = bytes_;
  }
  // Only the one writer changes the file's length, so the write needs no lock (the sync thread's
  // fdatasync may run meanwhile: it covers what was written before it started).
  const int rc = writeAll(fd_, record, at);
  if (rc != 0) {
    if (metrics_) ++metrics_->journal_failures;
    std::string message = path_.string() + ": writing " + std::to_string(record.size()) +
                          " bytes at byte " + std::to_string(at) + " failed: " + reason(rc);
    if (::ftruncate(fd_, static_cast<off_t>(at)) != 0) {
      std::lock_guard lock(mutex_);
      failed_ = message + "; cutting it back failed too (" + reason(errno) +
                "): the journal takes no more batches until the server restarts";
      return sim::Error{*failed_};
    }
    return sim::Error{message + "; nothing of the batch was kept"};
  }
  {
    std::lock_guard lock(mutex_);
    bytes_ = at + record.size();
    ++records_written_;
  }
  if (metrics_) metrics_->journal_bytes += record.size();
  return {};
}

void Journal::whenDurable(Durable done) {
  std::unique_lock lock(mutex_);
  if (failed_) {
    const sim::Error error{*failed_};
    lock.unlock();
    done(error);
    return;
  }
  if (policy_.mode != SyncPolicy::Mode::Batch || records_synced_ >= records_written_) {
    lock.unlock();
    done({});
    return;
  }
  waiters_.push_back({records_written_, std::move(done)});
  lock.unlock();
  wake_.notify_one();
}

void Journal::syncLoop() {
  const bool batch = policy_.mode == SyncPolicy::Mode::Batch;
  std::unique_lock lock(mutex_);
  for (;;) {
    if (batch) {
      wake_.wait(lock, [&] { return stopping_ || !waiters_.empty(); });
    } else {
      wake_.wait_for(lock, policy_.interval, [&] { return stopping_; });
    }
    const bool last = stopping_;
    if (records_synced_ < records_written_ && !failed_) {
      const std::uint64_t target = records_written_;
      lock.unlock();
      const auto t0 = Clock::now();
      const int rc = syncData(fd_);
      const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
      lock.lock();
      if (metrics_) {
        ++metrics_->journal_syncs;
        metrics_->journal_sync_seconds.observe(seconds);
      }
      if (rc == 0) {
        records_synced_ = target;
      } else {
        if (metrics_) ++metrics_->journal_failures;
        // After a failed fdatasync the kernel may have dropped the pages it could not write:
        // what the file holds is unknown, so nothing more is taken (recovery reads what is there).
        failed_ = path_.string() + ": fdatasync failed: " + reason(rc) +
                  ": the journal takes no more batches until the server restarts";
      }
    }
    std::vector<Waiter> ready;
    while (!waiters_.empty() && (failed_ || waiters_.front().records <= records_synced_)) {
      ready.push_back(std::move(waiters_.front()));
      waiters_.pop_front();
    }
    const std::optional<std::string> failed = failed_;
    lock.unlock();
    for (Waiter& w : ready) {
      if (failed) {
        w.done(sim::Error{*failed});
      } else {
        w.done({});
      }
    }
    lock.lock();
    if (last && waiters_.empty()) return;
  }
}

void Journal::close() {
  {
    std::lock_guard lock(mutex_);
    if (fd_ < 0) return;
    stopping_ = true;
  }
  wake_.notify_all();
  if (syncer_.joinable()) syncer_.join();
  if (policy_.mode == SyncPolicy::Mode::None) (void)syncData(fd_);  // an orderly stop keeps all
  std::lock_guard lock(mutex_);
  ::close(fd_);
  fd_ = -1;
}

sim::Status Journal::remove() {
  close();
  if (::unlink(path_.c_str()) != 0 && errno != ENOENT) {
    return sim::Error{path_.string() + ": cannot delete the journal: " + reason(errno)};
  }
  return syncDirectory(path_);
}

}  // namespace dextwin::server
