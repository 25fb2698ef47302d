// dextwin-server with --tls-cert/--tls-key, as a program on 127.0.0.1: HTTPS, WSS and gRPC over
// TLS serve what they serve in the clear (a recording replayed by `dextwin replay --ca-file`
// over WSS, a viewer's frames over WSS, the figures over HTTPS, sessions over gRPC with TLS), and
// every refusal holds: plain HTTP to the TLS port (400 tls_required), a client that does not trust
// the certificate, a host name the certificate does not name, an insecure gRPC channel, and bad
// --tls-cert/--tls-key pairs at start. The certificates are throwaway ones made by `openssl`.
#include "server_client.h"

#include "dextwin/sim/process/recording.h"
#include "dextwin/sim/scene/recording_file.h"
#include "dextwin/sim/scene/scene_load.h"
#include "dextwin/v1/twin.grpc.pb.h"
#include "frame_header.h"
#include "server_process.h"

#include <arpa/inet.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>
#include <boost/json/parse.hpp>
#include <boost/json/serialize.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

namespace dextwin {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;
namespace pb = dextwin::v1;

constexpr double kH = 0.5;  // mm: a coarse pocket (a fast test on 2 cores)

std::string readFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int run(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("dextwin-tls-test-" + std::to_string(getpid()));
  fs::create_directories(dir);
  return dir / name;
}

// A self-signed P-256 certificate for 127.0.0.1 (its only name), valid for two days.
void makeCertificate(const std::string& name) {
  const std::string command =
      "openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -days 2 "
      "-subj /CN=127.0.0.1 -addext subjectAltName=IP:127.0.0.1 -keyout " +
      scratch(name + ".key").string() + " -out " + scratch(name + ".pem").string() + " 2> " +
      scratch(name + ".openssl.log").string();
  ASSERT_EQ(run(command), 0) << "openssl (.ci/install-deps installs it): "
                             << readFile(scratch(name + ".openssl.log"));
}

std::string pocketJson() {
  boost::json::value v = boost::json::parse(readFile(fs::path(DEXTWIN_SCENES_DIR) / "pocket.json"));
  v.as_object()["settings"].as_object()["resolutionMm"] = kH;
  return boost::json::serialize(v);
}

// Connects to 127.0.0.1:port, sends `bytes`, closes (waiting at most 2 s for the server's end).
void sendRaw(std::uint16_t port, const std::string& bytes) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(port);
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  timeval wait{2, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &wait, sizeof wait);
  if (connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) == 0) {
    (void)send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL);
    shutdown(fd, SHUT_WR);
    char sink[4096];
    while (recv(fd, sink, sizeof sink, 0) > 0) {
    }
  }
  close(fd);
}

class ServerTls : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    makeCertificate("server");
    makeCertificate("other");  // a second identity: its key does not match server.pem
  }
  void SetUp() override {
    server_ = std::make_unique<test::ServerProcess>(
        DEXTWIN_SERVER,
        std::vector<std::string>{"--no-demo", "--http", "127.0.0.1:0", "--grpc", "127.0.0.1:0",
                                 "--tls-cert", scratch("server.pem").string(), "--tls-key",
                                 scratch("server.key").string()},
        scratch("server.log").string(), /*want_grpc=*/true);
    url_.host = "127.0.0.1";
    url_.port = std::to_string(server_->httpPort());
    url_.tls = true;
    url_.ca_file = scratch("server.pem").string();
  }
  void TearDown() override {
    if (HasFailure()) std::cerr << "dextwin-server log:\n" << server_->log() << "\n";
    EXPECT_EQ(server_->stop(), 0) << "dextwin-server's exit status";
  }
  cli::HttpReply request(const cli::ServerUrl& url, const std::string& method,
                         const std::string& target, const std::string& body = "") {
    auto r = cli::httpRequest(url, method, target, body, 30s);
    EXPECT_TRUE(r.ok()) << method << " " << target << ": " << r.error.message;
    return r.ok() ? *r.value : cli::HttpReply{};
  }

  std::unique_ptr<test::ServerProcess> server_;
  cli::ServerUrl url_;
};

TEST_F(ServerTls, ServesHttpsWssAndGrpcOverTls) {
  // A recording of the pocket's first 40 batches, replayed by the CLI over WSS.
  auto scene = sim::loadSceneJson(pocketJson());
  ASSERT_TRUE(scene) << scene.error().message;
  sim::RecordOptions options;
  options.producer_id = "tls";
  auto batches = sim::recordScene(*scene, options);
  ASSERT_TRUE(batches) << batches.error().message;
  batches->resize(40);
  const fs::path recording = scratch("pocket.dxrec");
  ASSERT_TRUE(sim::writeRecording(recording.string(), pocketJson(), 0, *batches));

  const cli::HttpReply made = request(url_, "POST", "/api/v1/sessions",
                                      "{\"id\":\"pocket\",\"scene\":" + pocketJson() + "}");
  ASSERT_EQ(made.status, 201) << made.body;
  auto viewer = cli::ViewerStream::open(url_, "pocket", "&width=160&height=90", 30s);
  ASSERT_TRUE(viewer.ok()) << viewer.error.message;

  const std::string https = "https://127.0.0.1:" + url_.port;
  const std::string replay = std::string(DEXTWIN_CLI) + " replay " + recording.string() +
                             " --session pocket --speed max --server " + https;
  EXPECT_EQ(run(replay + " --ca-file " + scratch("server.pem").string() + " > " +
                scratch("replay.out").string() + " 2>&1"),
            0)
      << readFile(scratch("replay.out"));
  // Without the CA the CLI cannot reach a server it trusts: exit 3, saying why.
  EXPECT_EQ(run(replay + " > " + scratch("untrusted.out").string() + " 2>&1"), 3);
  EXPECT_NE(readFile(scratch("untrusted.out")).find("certificate verify failed"), std::string::npos)
      << readFile(scratch("untrusted.out"));

  // (The last ack may come before the state showing it is published: wait for its sequence.)
  boost::json::value session;
  const auto published = std::chrono::steady_clock::now() + 30s;
  do {
    const cli::HttpReply info = request(url_, "GET", "/api/v1/sessions/pocket");
    ASSERT_EQ(info.status, 200) << info.body;
    session = boost::json::parse(info.body);
  } while (session.at("last_sequence").to_number<std::uint64_t>() != batches->back().sequence &&
           std::chrono::steady_clock::now() < published);
  EXPECT_EQ(session.at("last_sequence").to_number<std::uint64_t>(), batches->back().sequence);
  std::uint64_t samples = 0;
  for (const auto& b : *batches) samples += b.trajectory.size();
  EXPECT_EQ(session.at("trajectory_samples").to_number<std::uint64_t>(), samples);
  const cli::HttpReply figures = request(url_, "GET", "/api/v1/sessions/pocket/figures");
  ASSERT_EQ(figures.status, 200) << figures.body;
  EXPECT_GT(boost::json::parse(figures.body).at("removed_volume_mm3").to_number<double>(), 100.0);

  // The viewer over WSS: a frame showing the last batch arrives.
  std::uint64_t shown = 0;
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  while (shown < batches->back().sequence && std::chrono::steady_clock::now() < deadline) {
    std::string bytes;
    const cli::ClientError e = viewer.value->receive(bytes);
    ASSERT_TRUE(e.message.empty()) << e.message;
    auto header = server::readFrameHeader(
        std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
    ASSERT_TRUE(header) << "a frame of " << bytes.size() << " bytes without its header";
    EXPECT_EQ(header->width, 160u);
    shown = header->last_sequence;
  }
  EXPECT_EQ(shown, batches->back().sequence);

  // gRPC over TLS, trusting the certificate: the same session.
  grpc::SslCredentialsOptions trust;
  trust.pem_root_certs = readFile(scratch("server.pem"));
  auto channel = grpc::CreateChannel("127.0.0.1:" + std::to_string(server_->grpcPort()),
                                     grpc::SslCredentials(trust));
  auto stub = pb::Twin::NewStub(channel);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + 30s);
  pb::GetSessionRequest get;
  get.set_id("pocket");
  pb::SessionInfo got;
  const grpc::Status status = stub->GetSession(&context, get, &got);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(got.trajectory_samples(), samples);
}

TEST_F(ServerTls, RefusesWhatIsNotTrustedTls) {
  // Plain HTTP to the TLS port: a plain answer that says to use TLS.
  cli::ServerUrl plain = url_;
  plain.tls = false;
  const cli::HttpReply refused = request(plain, "GET", "/healthz");
  EXPECT_EQ(refused.status, 400);
  EXPECT_NE(refused.body.find("\"tls_required\""), std::string::npos) << refused.body;
  auto ws = cli::ViewerStream::open(plain, "none", "", 10s);
  EXPECT_FALSE(ws.ok());

  // A client that trusts only the system's CAs, or another certificate, refuses the server.
  for (const std::string& ca : {std::string(), scratch("other.pem").string()}) {
    cli::ServerUrl untrusted = url_;
    untrusted.ca_file = ca;
    auto r = cli::httpRequest(untrusted, "GET", "/healthz", "", 10s);
    ASSERT_FALSE(r.ok()) << "trusted with --ca-file \"" << ca << "\"";
    EXPECT_NE(r.error.message.find("certificate verify failed"), std::string::npos)
        << r.error.message;
  }
  // A name the certificate does not carry (it names 127.0.0.1 only).
  cli::ServerUrl by_name = url_;
  by_name.host = "localhost";
  auto named = cli::httpRequest(by_name, "GET", "/healthz", "", 10s);
  if (named.ok() || named.error.message.find("cannot resolve") == std::string::npos) {
    ASSERT_FALSE(named.ok()) << "localhost accepted for a certificate of 127.0.0.1";
    EXPECT_NE(named.error.message.find("certificate verify failed"), std::string::npos)
        << named.error.message;
  }
  // Bytes that start like a TLS record, or not, and then go wrong: each connection is dropped
  // or answered, and the server goes on.
  std::mt19937 random(12);
  for (int i = 0; i < 40; ++i) {
    std::string bytes(1 + random() % 600, '\0');
    for (char& b : bytes) b = static_cast<char>(random());
    if (i % 2 == 0) bytes.replace(0, std::min<std::size_t>(3, bytes.size()), "\x16\x03\x01");
    sendRaw(static_cast<std::uint16_t>(std::stoi(url_.port)), bytes);
  }
  // A trusting client gets through, and the server went on serving.
  EXPECT_EQ(request(url_, "GET", "/healthz").status, 200);

  // gRPC: an insecure channel to the TLS port fails; so does one that trusts another certificate.
  const std::string target = "127.0.0.1:" + std::to_string(server_->grpcPort());
  grpc::SslCredentialsOptions other;
  other.pem_root_certs = readFile(scratch("other.pem"));
  for (const auto& credentials :
       {grpc::InsecureChannelCredentials(), grpc::SslCredentials(other)}) {
    auto stub = pb::Twin::NewStub(grpc::CreateChannel(target, credentials));
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + 5s);
    pb::ListSessionsRequest list;
    pb::ListSessionsResponse sessions;
    const grpc::Status status = stub->ListSessions(&context, list, &sessions);
    EXPECT_FALSE(status.ok());
    EXPECT_TRUE(status.error_code() == grpc::StatusCode::UNAVAILABLE ||
                status.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED)
        << status.error_code() << " " << status.error_message();
  }
}

// Bad pairs stop the server at start, naming the flag and the file.
TEST(ServerTlsStart, RefusesBadCertificatePairs) {
  makeCertificate("start");
  makeCertificate("mismatch");
  const fs::path not_pem = scratch("not.pem");
  std::ofstream(not_pem) << "hello\n";
  struct Case {
    std::vector<std::string> flags;
    std::string expected;
  };
  const std::vector<Case> cases{
      {{"--tls-cert", scratch("start.pem").string()},
       "--tls-cert " + scratch("start.pem").string() + ": needs --tls-key"},
      {{"--tls-key", scratch("start.key").string()},
       "--tls-key " + scratch("start.key").string() + ": needs --tls-cert"},
      {{"--tls-cert", not_pem.string(), "--tls-key", scratch("start.key").string()},
       "--tls-cert " + not_pem.string() + ": no PEM certificate"},
      {{"--tls-cert", scratch("start.pem").string(), "--tls-key", scratch("start.pem").string()},
       "--tls-key " + scratch("start.pem").string() + ": no PEM private key"},
      {{"--tls-cert", scratch("start.pem").string(), "--tls-key", scratch("mismatch.key").string()},
       "--tls-key " + scratch("mismatch.key").string() + ": does not match the certificate"},
  };
  for (const Case& c : cases) {
    std::string command = std::string(DEXTWIN_SERVER) + " --no-demo --no-grpc --http 127.0.0.1:0";
    for (const std::string& f : c.flags) command += " " + f;
    const fs::path out = scratch("start.out");
    command += " > " + out.string() + " 2>&1";
    EXPECT_EQ(run(command), 1) << command << "\n" << readFile(out);
    EXPECT_NE(readFile(out).find(c.expected), std::string::npos)
        << "expected \"" << c.expected << "\" in:\n"
        << readFile(out);
  }
}

}  // namespace
}  // namespace dextwin
