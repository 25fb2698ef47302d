// ServerProcess: a real dextwin-server started by a test on 127.0.0.1, on ports it picks itself
// (port 0), stopped (SIGTERM, then SIGKILL after a bound) when the object goes. The ports are read
// from the lines the server prints on stdout:
//   dextwin-server listening on http://127.0.0.1:PORT/   (https:// with --tls-cert)
//   dextwin-server gRPC on 127.0.0.1:PORT            (only when it serves gRPC)
// Its stderr (the logs) goes to a file the test names, for the failure message.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace dextwin::test {

class ServerProcess {
 public:
  // Starts `binary` with `args` (add "--http", "127.0.0.1:0" yourself) and waits, at most
  // `startup`, until it printed its HTTP port (and its gRPC port when `want_grpc`).
  ServerProcess(const std::string& binary, const std::vector<std::string>& args,
                const std::string& log_path, bool want_grpc = false,
                std::chrono::milliseconds startup = std::chrono::seconds(60))
      : log_path_(log_path) {
    int out[2];
    if (pipe(out) != 0) throw std::runtime_error("pipe failed");
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, out[1], STDOUT_FILENO);
    posix_spawn_file_actions_addclose(&actions, out[0]);
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, log_path.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    std::vector<std::string> all{binary};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    const int rc = posix_spawn(&pid_, binary.c_str(), &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    close(out[1]);
    if (rc != 0) {
      close(out[0]);
      throw std::runtime_error("cannot start " + binary);
    }
    stdout_fd_ = out[0];
    const auto deadline = std::chrono::steady_clock::now() + startup;
    while (http_port_ == 0 || (want_grpc && grpc_port_ == 0)) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0 || !readLine(left)) {
        stop();
        throw std::runtime_error("dextwin-server did not report its ports; stdout:\n" + output_ +
                                 "\nlog:\n" + log());
      }
    }
  }
  ~ServerProcess() { stop(); }
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;

  std::uint16_t httpPort() const { return http_port_; }
  std::uint16_t grpcPort() const { return grpc_port_; }
  pid_t pid() const { return pid_; }
  bool running() const {
    if (pid_ <= 0) return false;
    int status = 0;
    return waitpid(pid_, &status, WNOHANG) == 0;
  }
  // Its resident memory (VmRSS, KiB), or -1 when it is not running.
  long rssKiB() const {
    std::ifstream in("/proc/" + std::to_string(pid_) + "/status");
    std::string line;
    while (std::getline(in, line)) {
      if (line.starts_with("VmRSS:")) return std::stol(line.substr(6));
    }
    return -1;
  }
  std::string log() const {
    std::ifstream in(log_path_);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

  // SIGTERM, then SIGKILL when it has not exited within `grace`. The exit status, or -1.
  int stop(std::chrono::milliseconds grace = std::chrono::seconds(20)) {
    if (pid_ <= 0) return exit_status_;
    kill(pid_, SIGTERM);
    const auto deadline = std::chrono::steady_clock::now() + grace;
    int status = 0;
    for (;;) {
      const pid_t r = waitpid(pid_, &status, WNOHANG);
      if (r == pid_) break;
      if (std::chrono::steady_clock::now() > deadline) {
        kill(pid_, SIGKILL);
        waitpid(pid_, &status, 0);
        killed_ = true;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    pid_ = -1;
    if (stdout_fd_ >= 0) close(stdout_fd_);
    stdout_fd_ = -1;
    exit_status_ = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return exit_status_;
  }
  bool killed() const { return killed_; }  // it did not stop within the grace

 private:
  bool readLine(std::chrono::milliseconds timeout) {
    pollfd p{stdout_fd_, POLLIN, 0};
    if (poll(&p, 1, static_cast<int>(timeout.count())) <= 0) return false;
    char buffer[512];
    const ssize_t n = read(stdout_fd_, buffer, sizeof buffer);
    if (n <= 0) return false;
    output_.append(buffer, static_cast<std::size_t>(n));
    parsePorts();
    return true;
  }
  void parsePorts() {
    const auto portAfter = [&](const std::string& marker) -> std::uint16_t {
      const std::size_t at = output_.find(marker);
      if (at == std::string::npos) return 0;
      std::size_t i = at + marker.size();
      std::uint32_t port = 0;
      while (i < output_.size() && output_[i] >= '0' && output_[i] <= '9')
        port = port * 10 + static_cast<std::uint32_t>(output_[i++] - '0');
      if (i >= output_.size()) return 0;  // the number may go on in the next read
      return static_cast<std::uint16_t>(port);
    };
    if (http_port_ == 0) http_port_ = portAfter("listening on http://127.0.0.1:");
    if (http_port_ == 0) http_port_ = portAfter("listening on https://127.0.0.1:");
    if (grpc_port_ == 0) grpc_port_ = portAfter("gRPC on 127.0.0.1:");
  }

  std::string log_path_;
  pid_t pid_ = -1;
  int stdout_fd_ = -1;
  std::string output_;
  std::uint16_t http_port_ = 0;
  std::uint16_t grpc_port_ = 0;
  int exit_status_ = -1;
  bool killed_ = false;
};

}  // namespace dextwin::test
