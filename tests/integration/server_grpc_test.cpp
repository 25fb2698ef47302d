// The gRPC service dextwin.v1.Twin of the real dextwin-server (started as a program on ports it
// picks): the pocket streamed over Ingest cuts what an in-process session of the same batches
// cuts, snapshots wait for their version, bad input is refused naming the field while the session
// goes on, Frames streams the newest frames and ends with the session, and the server stops with
// streams open. Every call has a deadline.
#include "../support/server_process.h"

#include "dextwin/sim/process/figures.h"
#include "dextwin/sim/process/recording.h"
#include "dextwin/sim/process/session.h"
#include "dextwin/sim/scene/sample_load.h"
#include "dextwin/sim/scene/scene_load.h"
#include "dextwin/v1/twin.grpc.pb.h"

#include <google/protobuf/util/json_util.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <boost/json/parse.hpp>

#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace dextwin {
namespace {

namespace pb = dextwin::v1;
using namespace std::chrono_literals;
using SteadyClock = std::chrono::steady_clock;

constexpr double kResolutionMm = 0.5;  // coarse: the test is about the service, not the cut

std::chrono::system_clock::time_point in(std::chrono::milliseconds d) {
  return std::chrono::system_clock::now() + d;
}

// The pocket scene as the wire carries it, at kResolutionMm.
pb::Scene pocketProto() {
  std::ifstream file(std::string(DEXTWIN_SCENES_DIR) + "/pocket.json");
  std::stringstream text;
  text << file.rdbuf();
  pb::Scene scene;
  const auto status = google::protobuf::util::JsonStringToMessage(text.str(), &scene);
  EXPECT_TRUE(status.ok()) << status.ToString();
  scene.mutable_settings()->set_resolution_mm(kResolutionMm);
  return scene;
}

sim::Scene pocketScene() {
  auto scene = sim::sceneFromProto(pocketProto());
  EXPECT_TRUE(scene.ok()) << (scene.ok() ? "" : scene.error().message);
  return std::move(scene).value();
}

// The pocket's toolpaths as a machine streams them: 2 kHz samples, batches of 100.
std::vector<sim::SampleBatch> pocketBatches(const sim::Scene& scene) {
  sim::RecordOptions options;
  options.rate_hz = 2000;
  auto batches = sim::recordScene(scene, options);
  EXPECT_TRUE(batches.ok()) << (batches.ok() ? "" : batches.error().message);
  return std::move(batches).value();
}

pb::SampleBatch toProto(const sim::SampleBatch& batch) {
  pb::SampleBatch message;
  EXPECT_TRUE(message.ParseFromString(sim::serializeSampleBatch(batch)));
  return message;
}

std::vector<pb::SampleBatch> toProto(const std::vector<sim::SampleBatch>& batches) {
  std::vector<pb::SampleBatch> out;
  for (const auto& b : batches) out.push_back(toProto(b));
  return out;
}

bool isPng(const std::string& data) {
  static const std::string magic("\x89PNG\r\n\x1a\n", 8);
  return data.compare(0, magic.size(), magic) == 0;
}

bool isJpeg(const std::string& data) {
  return data.size() > 2 && static_cast<unsigned char>(data[0]) == 0xFF &&
         static_cast<unsigned char>(data[1]) == 0xD8;
}

struct IngestResult {
  std::vector<pb::BatchAck> acks;
  grpc::Status status;
};

class GrpcService : public ::testing::Test {
 protected:
  // Starts the server (its logs at debug level), with `extra` flags.
  void start(const std::vector<std::string>& extra = {}) {
    const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    std::vector<std::string> args{"--no-demo",   "--http",      "127.0.0.1:0", "--grpc",
                                  "127.0.0.1:0", "--log-level", "debug"};
    args.insert(args.end(), extra.begin(), extra.end());
    server_ = std::make_unique<test::ServerProcess>(
        DEXTWIN_SERVER, args, ::testing::TempDir() + "server_grpc_" + name + ".log",
        /*want_grpc=*/true);
    grpc::ChannelArguments channel_args;
    channel_args.SetMaxReceiveMessageSize(64 << 20);
    channel_ = grpc::CreateCustomChannel("127.0.0.1:" + std::to_string(server_->grpcPort()),
                                         grpc::InsecureChannelCredentials(), channel_args);
    stub_ = pb::Twin::NewStub(channel_);
  }

  void TearDown() override {
    if (HasFailure() && server_) std::cerr << "dextwin-server log:\n" << server_->log();
  }

  void createPocket(const std::string& id) {
    grpc::ClientContext context;
    context.set_deadline(in(60s));
    pb::CreateSessionRequest request;
    request.set_id(id);
    *request.mutable_scene() = pocketProto();
    pb::SessionInfo info;
    const grpc::Status status = stub_->CreateSession(&context, request, &info);
    ASSERT_TRUE(status.ok()) << status.error_message();
    EXPECT_EQ(info.id(), id);
  }

  // Streams `batches` over one Ingest call (the first message names the session, the others
  // `others` or nothing) and reads every ack.
  IngestResult ingest(const std::string& session, const std::vector<pb::SampleBatch>& batches,
                      const std::string& others = "", std::chrono::milliseconds deadline = 120s) {
    grpc::ClientContext context;
    context.set_deadline(in(deadline));
    auto stream = stub_->Ingest(&context);
    std::thread writer([&] {
      for (std::size_t i = 0; i < batches.size(); ++i) {
        pb::IngestRequest request;
        request.set_session_id(i == 0 ? session : others);
        *request.mutable_batch() = batches[i];
        if (!stream->Write(request)) break;
      }
      if (batches.empty()) {
        pb::IngestRequest request;
        request.set_session_id(session);
        stream->Write(request);
      }
      stream->WritesDone();
    });
    IngestResult result;
    pb::BatchAck ack;
    while (stream->Read(&ack)) result.acks.push_back(ack);
    writer.join();
    result.status = stream->Finish();
    return result;
  }

  std::string figuresJson(const std::string& session) {
    grpc::ClientContext context;
    context.set_deadline(in(60s));
    pb::FiguresRequest request;
    request.set_session_id(session);
    pb::FiguresResponse response;
    const grpc::Status status = stub_->Figures(&context, request, &response);
    EXPECT_TRUE(status.ok()) << status.error_message();
    return response.json();
  }

  grpc::Status snapshot(const std::string& session, std::uint64_t min_version,
                        std::uint32_t timeout_ms, pb::Image& image) {
    grpc::ClientContext context;
    context.set_deadline(in(30s));
    pb::SnapshotRequest request;
    request.set_session_id(session);
    request.mutable_view()->set_width(320);
    request.mutable_view()->set_height(240);
    request.set_min_version(min_version);
    request.set_timeout_ms(timeout_ms);
    return stub_->Snapshot(&context, request, &image);
  }

  std::unique_ptr<test::ServerProcess> server_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<pb::Twin::Stub> stub_;
};

// The whole pocket at 2 kHz over one stream, into a session that queues only 2 batches (the stream
// waits for room, unread, again and again): every batch accepted and acknowledged in order, and
// the session's figures are those of an in-process session of the same batches.
TEST_F(GrpcService, StreamedPocketCutsWhatAnInProcessSessionCuts) {
  ASSERT_NO_FATAL_FAILURE(start({"--session-queue", "2"}));
  ASSERT_NO_FATAL_FAILURE(createPocket("pocket"));
  const sim::Scene scene = pocketScene();
  const std::vector<sim::SampleBatch> batches = pocketBatches(scene);
  ASSERT_GT(batches.size(), 100u);

  const auto start = SteadyClock::now();
  const IngestResult result = ingest("pocket", toProto(batches));
  ASSERT_TRUE(result.status.ok()) << result.status.error_message();
  ASSERT_EQ(result.acks.size(), batches.size());
  std::uint64_t version = 0;
  for (std::size_t i = 0; i < batches.size(); ++i) {
    const pb::BatchAck& ack = result.acks[i];
    EXPECT_TRUE(ack.accepted()) << i << ": " << ack.field() << ": " << ack.reason();
    EXPECT_EQ(ack.sequence(), batches[i].sequence) << i;
    EXPECT_EQ(ack.durable_sequence(), batches[i].sequence) << i;
    EXPECT_GE(ack.version(), version) << i;
    version = ack.version();
  }
  std::cout << batches.size() << " batches ingested and acknowledged in "
            << std::chrono::duration<double>(SteadyClock::now() - start).count() << " s\n";

  auto offline = sim::Session::create(scene);
  ASSERT_TRUE(offline.ok()) << offline.error().message;
  std::size_t samples = 0;
  for (const sim::SampleBatch& b : batches) {
    const sim::BatchOutcome o = offline->apply(b);
    ASSERT_TRUE(o.accepted) << o.field << ": " << o.reason;
    samples += b.trajectory.size();
  }
  const boost::json::object expected = sim::figures(
      scene, offline->simulation(), nullptr, sim::ProcessAnalyses{}, 1, sim::FigureTimings{});
  const double expected_mm3 = expected.at("removed_volume_mm3").to_number<double>();

  const boost::json::value figures = boost::json::parse(figuresJson("pocket"));
  ASSERT_TRUE(figures.is_object());
  const double removed_mm3 = figures.at("removed_volume_mm3").to_number<double>();
  EXPECT_GT(expected_mm3, 0.0);
  EXPECT_NEAR(removed_mm3 / expected_mm3, 1.0, 1e-9) << removed_mm3 << " vs " << expected_mm3;
  EXPECT_EQ(figures.at("session").as_string(), "pocket");
  EXPECT_EQ(figures.at("trajectory_samples").to_number<std::uint64_t>(), samples);
  EXPECT_EQ(figures.at("version").to_number<std::uint64_t>(), version);

  grpc::ClientContext context;
  context.set_deadline(in(10s));
  pb::GetSessionRequest get;
  get.set_id("pocket");
  pb::SessionInfo info;
  ASSERT_TRUE(stub_->GetSession(&context, get, &info).ok());
  EXPECT_EQ(info.trajectory_samples(), samples);
  EXPECT_EQ(info.version(), version);  // (published before the figures were made)

  // The stream did wait for the queue (the server says so at debug level).
  const std::string log = server_->log();
  std::size_t waits = 0;
  for (std::size_t at = log.find("queue full"); at != std::string::npos;
       at = log.find("queue full", at + 1)) {
    ++waits;
  }
  std::cout << waits << " waits for the session's queue\n";
  EXPECT_GT(waits, 0u);
}

// A snapshot waits for its min_version and says which version it shows; one that cannot be
// reached in timeout_ms ends with DEADLINE_EXCEEDED at about that time.
TEST_F(GrpcService, SnapshotWaitsForItsVersion) {
  ASSERT_NO_FATAL_FAILURE(start());
  ASSERT_NO_FATAL_FAILURE(createPocket("pocket"));
  const std::vector<sim::SampleBatch> all = pocketBatches(pocketScene());
  const std::vector<sim::SampleBatch> first(all.begin(), all.begin() + 20);
  const IngestResult result = ingest("pocket", toProto(first));
  ASSERT_TRUE(result.status.ok()) << result.status.error_message();
  ASSERT_EQ(result.acks.size(), first.size());
  const std::uint64_t version = result.acks.back().version();

  pb::Image image;
  const grpc::Status status = snapshot("pocket", version, 0, image);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_TRUE(isPng(image.data()));
  EXPECT_EQ(image.format(), "png");
  EXPECT_GE(image.scene_version(), version);
  EXPECT_EQ(image.last_sequence(), first.back().sequence);

  const auto start = SteadyClock::now();
  pb::Image never;
  const grpc::Status late = snapshot("pocket", version + 1000000, 300, never);
  const double waited_s = std::chrono::duration<double>(SteadyClock::now() - start).count();
  EXPECT_EQ(late.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED) << late.error_message();
  EXPECT_NE(late.error_message().find("timed out"), std::string::npos) << late.error_message();
  EXPECT_GE(waited_s, 0.25);
  EXPECT_LT(waited_s, 5.0);

  pb::Image bad;
  grpc::ClientContext context;
  context.set_deadline(in(10s));
  pb::SnapshotRequest request;
  request.set_session_id("pocket");
  request.set_format("gif");
  const grpc::Status refused = stub_->Snapshot(&context, request, &bad);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(refused.error_message(), "format: \"gif\" is not png, jpg or exr");
}

// Unknown sessions, malformed streams, bad samples and sequence gaps are refused, naming what is
// wrong; the session takes the next good batch.
TEST_F(GrpcService, BadInputIsRefusedAndTheSessionGoesOn) {
  ASSERT_NO_FATAL_FAILURE(start());
  ASSERT_NO_FATAL_FAILURE(createPocket("pocket"));
  const std::vector<pb::SampleBatch> batches = toProto(pocketBatches(pocketScene()));

  {
    grpc::ClientContext context;
    context.set_deadline(in(10s));
    pb::GetSessionRequest request;
    request.set_id("nope");
    pb::SessionInfo info;
    const grpc::Status status = stub_->GetSession(&context, request, &info);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::NOT_FOUND);
    EXPECT_EQ(status.error_message(), "no session \"nope\"");
    const auto field = context.GetServerTrailingMetadata().find("dextwin-error-field");
    ASSERT_NE(field, context.GetServerTrailingMetadata().end());
    EXPECT_EQ(std::string(field->second.data(), field->second.size()), "id");
  }
  const IngestResult unknown = ingest("nope", {batches[0]}, "", 10s);
  EXPECT_EQ(unknown.status.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(unknown.status.error_message(), "no session \"nope\"");
  EXPECT_TRUE(unknown.acks.empty());

  const IngestResult unnamed = ingest("", {batches[0]}, "", 10s);
  EXPECT_EQ(unnamed.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(unnamed.status.error_message().find("session_id"), std::string::npos);

  {
    grpc::ClientContext context;
    context.set_deadline(in(10s));
    pb::CreateSessionRequest request;
    request.set_id("pocket");
    *request.mutable_scene() = pocketProto();
    pb::SessionInfo info;
    EXPECT_EQ(stub_->CreateSession(&context, request, &info).error_code(),
              grpc::StatusCode::ALREADY_EXISTS);
  }
  {
    grpc::ClientContext context;
    context.set_deadline(in(10s));
    pb::CreateSessionRequest request;
    request.set_id("broken");
    *request.mutable_scene() = pocketProto();
    request.mutable_scene()->mutable_settings()->set_resolution_mm(-1);
    pb::SessionInfo info;
    const grpc::Status status = stub_->CreateSession(&context, request, &info);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_TRUE(status.error_message().starts_with("scene.settings.resolution_mm: "))
        << status.error_message();
  }

  // Batch 1 good; batch 2 with a NaN position; batch 5 (a gap); on one stream, acked in order.
  pb::SampleBatch nan = batches[1];
  nan.mutable_trajectory(7)->mutable_position_mm()->set_x(std::numeric_limits<double>::quiet_NaN());
  const IngestResult mixed = ingest("pocket", {batches[0], nan, batches[4]}, "pocket", 30s);
  ASSERT_TRUE(mixed.status.ok()) << mixed.status.error_message();
  ASSERT_EQ(mixed.acks.size(), 3u);
  EXPECT_TRUE(mixed.acks[0].accepted());
  EXPECT_EQ(mixed.acks[0].sequence(), 1u);
  EXPECT_FALSE(mixed.acks[1].accepted());
  EXPECT_EQ(mixed.acks[1].sequence(), 2u);
  EXPECT_EQ(mixed.acks[1].field(), "trajectory[7].position_mm") << mixed.acks[1].reason();
  EXPECT_EQ(mixed.acks[1].first_rejected_index(), 7);
  EXPECT_NE(mixed.acks[1].reason().find("not finite"), std::string::npos);
  EXPECT_FALSE(mixed.acks[2].accepted());
  EXPECT_EQ(mixed.acks[2].sequence(), 5u);
  EXPECT_EQ(mixed.acks[2].field(), "sequence") << mixed.acks[2].reason();

  {
    grpc::ClientContext context;
    context.set_deadline(in(10s));
    pb::DeleteSessionRequest request;
    request.set_id("missing");
    pb::DeleteSessionResponse response;
    const grpc::Status status = stub_->DeleteSession(&context, request, &response);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::NOT_FOUND);
    EXPECT_EQ(status.error_message(), "no session \"missing\"");
  }

  // A stream that names another session later is refused; the ack owed goes out first.
  const IngestResult other = ingest("pocket", {batches[1], batches[2]}, "elsewhere", 30s);
  EXPECT_EQ(other.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(other.status.error_message().find("\"elsewhere\""), std::string::npos)
      << other.status.error_message();
  ASSERT_EQ(other.acks.size(), 1u);
  EXPECT_TRUE(other.acks[0].accepted()) << other.acks[0].field() << ": " << other.acks[0].reason();
  EXPECT_EQ(other.acks[0].sequence(), 2u);

  // The session goes on: the next batch is accepted; one seen already is acked as a duplicate.
  const IngestResult good = ingest("pocket", {batches[1], batches[2]}, "", 30s);
  ASSERT_TRUE(good.status.ok()) << good.status.error_message();
  ASSERT_EQ(good.acks.size(), 2u);
  EXPECT_TRUE(good.acks[0].accepted());
  EXPECT_TRUE(good.acks[0].duplicate());
  EXPECT_TRUE(good.acks[1].accepted()) << good.acks[1].field() << ": " << good.acks[1].reason();
  EXPECT_FALSE(good.acks[1].duplicate());
  EXPECT_EQ(good.acks[1].sequence(), 3u);
}

// A Frames stream gets the newest JPEG frames as the session is cut, numbered upwards, and ends
// when the session is deleted.
TEST_F(GrpcService, FramesStreamWhileBatchesComeIn) {
  ASSERT_NO_FATAL_FAILURE(start());
  ASSERT_NO_FATAL_FAILURE(createPocket("pocket"));
  const std::vector<pb::SampleBatch> batches = toProto(pocketBatches(pocketScene()));
  const std::vector<pb::SampleBatch> some(batches.begin(), batches.begin() + 150);

  grpc::ClientContext context;
  context.set_deadline(in(60s));
  pb::FramesRequest request;
  request.set_session_id("pocket");
  request.mutable_view()->set_width(320);
  request.mutable_view()->set_height(240);
  request.mutable_view()->set_view("top");
  auto frames = stub_->Frames(&context, request);
  pb::Frame frame;
  ASSERT_TRUE(frames->Read(&frame));  // the session as it is: the first frame
  std::vector<pb::Frame> got{frame};

  IngestResult fed;
  std::thread feeder([&] { fed = ingest("pocket", some); });
  const auto start = SteadyClock::now();
  while (got.size() < 2 || got.back().scene_version() <= got.front().scene_version()) {
    if (!frames->Read(&frame)) break;
    got.push_back(frame);
  }
  const double waited_s = std::chrono::duration<double>(SteadyClock::now() - start).count();
  feeder.join();
  ASSERT_TRUE(fed.status.ok()) << fed.status.error_message();
  ASSERT_GE(got.size(), 2u);
  EXPECT_GT(got.back().scene_version(), got.front().scene_version());
  EXPECT_LT(waited_s, 30.0);
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_TRUE(isJpeg(got[i].data())) << i;
    EXPECT_EQ(got[i].codec(), "jpeg");
    EXPECT_EQ(got[i].width(), 320u);
    EXPECT_EQ(got[i].height(), 240u);
    if (i > 0) {
      EXPECT_GT(got[i].frame_number(), got[i - 1].frame_number()) << i;
      EXPECT_GE(got[i].scene_version(), got[i - 1].scene_version()) << i;
    }
  }
  context.TryCancel();
  while (frames->Read(&frame)) {
  }
  EXPECT_EQ(frames->Finish().error_code(), grpc::StatusCode::CANCELLED);

  // Deleting the session ends its streams.
  grpc::ClientContext watch;
  watch.set_deadline(in(30s));
  auto second = stub_->Frames(&watch, request);
  ASSERT_TRUE(second->Read(&frame));
  {
    grpc::ClientContext del;
    del.set_deadline(in(10s));
    pb::DeleteSessionRequest remove;
    remove.set_id("pocket");
    pb::DeleteSessionResponse response;
    ASSERT_TRUE(stub_->DeleteSession(&del, remove, &response).ok());
  }
  while (second->Read(&frame)) {
  }
  const grpc::Status ended = second->Finish();
  EXPECT_EQ(ended.error_code(), grpc::StatusCode::NOT_FOUND) << ended.error_message();
  EXPECT_EQ(ended.error_message(), "session \"pocket\" was deleted");
}

// Streams cancelled midway (while waiting for a full queue), and a session deleted while it is fed
// and watched, leave the server serving.
TEST_F(GrpcService, SurvivesCancelledStreamsAndDeletedSessions) {
  ASSERT_NO_FATAL_FAILURE(start({"--session-queue", "2"}));
  ASSERT_NO_FATAL_FAILURE(createPocket("pocket"));
  ASSERT_NO_FATAL_FAILURE(createPocket("doomed"));
  const std::vector<pb::SampleBatch> batches = toProto(pocketBatches(pocketScene()));

  // Feeds `session` until the stream breaks, calling `on_ack(n)` after the n-th ack.
  const auto feed = [&](const std::string& session, grpc::ClientContext& context,
                        const std::function<void(std::size_t)>& on_ack) {
    auto stream = stub_->Ingest(&context);
    std::thread writer([&] {
      for (std::size_t i = 0; i < batches.size(); ++i) {
        pb::IngestRequest request;
        if (i == 0) request.set_session_id(session);
        *request.mutable_batch() = batches[i];
        if (!stream->Write(request)) break;
      }
      stream->WritesDone();
    });
    std::size_t acks = 0;
    pb::BatchAck ack;
    while (stream->Read(&ack)) on_ack(++acks);
    writer.join();
    return std::make_pair(acks, stream->Finish());
  };

  grpc::ClientContext watch;
  watch.set_deadline(in(60s));
  pb::FramesRequest request;
  request.set_session_id("doomed");
  request.mutable_view()->set_width(160);
  request.mutable_view()->set_height(120);
  auto frames = stub_->Frames(&watch, request);
  pb::Frame frame;
  EXPECT_TRUE(frames->Read(&frame));

  // One stream cancelled by its producer after 20 acks, with batches waiting for the queue.
  grpc::ClientContext cancelled;
  cancelled.set_deadline(in(60s));
  std::pair<std::size_t, grpc::Status> cancelled_result;
  std::thread a([&] {
    cancelled_result = feed("pocket", cancelled, [&](std::size_t n) {
      if (n == 20) cancelled.TryCancel();
    });
  });
  // One whose session is deleted after 10 acks (while it is watched).
  grpc::ClientContext orphan;
  orphan.set_deadline(in(60s));
  std::pair<std::size_t, grpc::Status> orphan_result;
  std::thread b([&] {
    orphan_result = feed("doomed", orphan, [&](std::size_t n) {
      if (n != 10) return;
      grpc::ClientContext context;
      context.set_deadline(in(10s));
      pb::DeleteSessionRequest remove;
      remove.set_id("doomed");
      pb::DeleteSessionResponse response;
      EXPECT_TRUE(stub_->DeleteSession(&context, remove, &response).ok());
    });
  });
  while (frames->Read(&frame)) {
  }
  EXPECT_EQ(frames->Finish().error_code(), grpc::StatusCode::NOT_FOUND);
  a.join();
  b.join();
  EXPECT_EQ(cancelled_result.second.error_code(), grpc::StatusCode::CANCELLED);
  EXPECT_LT(cancelled_result.first, batches.size());
  // The stream of the deleted session went on to its end (as /ws/ingest does).
  EXPECT_TRUE(orphan_result.second.ok()) << orphan_result.second.error_message();
  EXPECT_EQ(orphan_result.first, batches.size());

  // Serving still: the cancelled stream's session takes the batches after those it got.
  ASSERT_TRUE(server_->running());
  grpc::ClientContext context;
  context.set_deadline(in(10s));
  pb::ListSessionsResponse list;
  ASSERT_TRUE(stub_->ListSessions(&context, pb::ListSessionsRequest(), &list).ok());
  ASSERT_EQ(list.sessions_size(), 1);
  EXPECT_EQ(list.sessions(0).id(), "pocket");
  const IngestResult again = ingest("pocket", batches, "", 60s);
  ASSERT_TRUE(again.status.ok()) << again.status.error_message();
  ASSERT_EQ(again.acks.size(), batches.size());
  for (const pb::BatchAck& ack : again.acks) EXPECT_TRUE(ack.accepted()) << ack.reason();
  EXPECT_FALSE(again.acks.back().duplicate());
  EXPECT_EQ(server_->stop(std::chrono::seconds(20)), 0);
  EXPECT_FALSE(server_->killed());
}

// A bad view is refused with the REST text; the server stops promptly with streams open.
TEST_F(GrpcService, StopsWithStreamsOpen) {
  ASSERT_NO_FATAL_FAILURE(start());
  ASSERT_NO_FATAL_FAILURE(createPocket("pocket"));
  pb::FramesRequest request;
  request.set_session_id("pocket");
  request.mutable_view()->set_width(5);
  {
    grpc::ClientContext context;
    context.set_deadline(in(10s));
    auto refused = stub_->Frames(&context, request);
    pb::Frame frame;
    EXPECT_FALSE(refused->Read(&frame));
    const grpc::Status status = refused->Finish();
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_EQ(status.error_message(), "width: 5 is outside 16 ... 4096");
  }

  request.mutable_view()->set_width(320);
  request.mutable_view()->set_height(240);
  grpc::ClientContext context;
  context.set_deadline(in(60s));
  auto frames = stub_->Frames(&context, request);
  pb::Frame frame;
  ASSERT_TRUE(frames->Read(&frame));
  // An ingest stream left open too (it named its session and sent nothing more).
  grpc::ClientContext ingest_context;
  ingest_context.set_deadline(in(60s));
  auto ingest_stream = stub_->Ingest(&ingest_context);
  pb::IngestRequest hello;
  hello.set_session_id("pocket");
  ASSERT_TRUE(ingest_stream->Write(hello));

  const auto start = SteadyClock::now();
  const int exit_status = server_->stop(std::chrono::seconds(20));
  const double stop_s = std::chrono::duration<double>(SteadyClock::now() - start).count();
  EXPECT_FALSE(server_->killed());
  EXPECT_EQ(exit_status, 0);
  EXPECT_LT(stop_s, 10.0);
  while (frames->Read(&frame)) {
  }
  EXPECT_FALSE(frames->Finish().ok());
  ingest_stream->WritesDone();
  pb::BatchAck ack;
  while (ingest_stream->Read(&ack)) {
  }
  EXPECT_FALSE(ingest_stream->Finish().ok());
}

}  // namespace
}  // namespace dextwin

namespace dextwin {
namespace {

// With --token-file: calls without a token are UNAUTHENTICATED, a view token reads but may not
// ingest or create (PERMISSION_DENIED), a control token does everything.
TEST_F(GrpcService, ParamsAreListedAndSetAllOrNothing) {
  start();
  createPocket("look");
  const auto params = [&](pb::ParamsResponse& response) {
    grpc::ClientContext context;
    context.set_deadline(in(30s));
    pb::ParamsRequest request;
    request.set_session_id("look");
    return stub_->Params(&context, request, &response);
  };
  const auto setParams = [&](const std::string& json, pb::ParamsResponse& response) {
    grpc::ClientContext context;
    context.set_deadline(in(30s));
    pb::SetParamsRequest request;
    request.set_session_id("look");
    request.set_json(json);
    return stub_->SetParams(&context, request, &response);
  };
  pb::ParamsResponse listed;
  ASSERT_TRUE(params(listed).ok());
  const boost::json::value before = boost::json::parse(listed.json());
  EXPECT_EQ(before.at("materials").as_array()[0].at("name").as_string(), "stock");
  EXPECT_EQ(before.at("generation").to_number<std::uint64_t>(), 0u);

  pb::ParamsResponse reply;
  grpc::Status status =
      setParams(R"({"materials": {"stock": {"roughness": 0.2, "noise_octaves": 1.5}}})", reply);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(status.error_message().find("materials.stock.noise_octaves"), std::string::npos)
      << status.error_message();
  EXPECT_EQ(setParams("{", reply).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(setParams(R"({"materials": {"chrome": {}}})", reply).error_code(),
            grpc::StatusCode::NOT_FOUND);
  status = setParams(R"({"materials": {"stock": {"roughness": 0.2}}})", reply);
  ASSERT_TRUE(status.ok()) << status.error_message();
  const boost::json::value after = boost::json::parse(reply.json());
  EXPECT_EQ(after.at("generation").to_number<std::uint64_t>(), 1u);
  for (const auto& p : after.at("materials").as_array()[0].at("params").as_array()) {
    if (p.at("name").as_string() == "roughness") {
      EXPECT_NEAR(p.at("value").to_number<double>(), 0.2, 1e-6);
    }
  }

  // The environment travels in the same JSON: an unknown name is refused by field, with
  // nothing else of the body applied; procedural is there whatever is installed.
  status = setParams(R"({"environment": "nowhere", "frame": {"exposure": 2}})", reply);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(status.error_message().find("environment \"nowhere\""), std::string::npos)
      << status.error_message();
  status = setParams(R"({"environment": "procedural"})", reply);
  ASSERT_TRUE(status.ok()) << status.error_message();
  const boost::json::value chosen = boost::json::parse(reply.json());
  EXPECT_EQ(chosen.at("generation").to_number<std::uint64_t>(), 2u);
  EXPECT_EQ(chosen.at("environment").at("value").as_string(), "procedural");
  EXPECT_EQ(chosen.at("environment").at("options").as_array()[0].as_string(), "procedural");
  for (const auto& p : chosen.at("frame").at("params").as_array()) {
    if (p.at("name").as_string() == "exposure") {
      EXPECT_EQ(p.at("value").to_number<double>(), 1.0);
    }
  }
}

TEST_F(GrpcService, TokensGuardEveryCall) {
  const std::string path = ::testing::TempDir() + "grpc_tokens.txt";
  std::ofstream(path) << "control grpc-control-token-000111\nview grpc-view-token-222333444\n";
  start({"--token-file", path});
  const auto call = [&](const std::string& token) {
    grpc::ClientContext context;
    context.set_deadline(in(30s));
    if (!token.empty()) context.AddMetadata("authorization", "Bearer " + token);
    pb::ListSessionsResponse list;
    return stub_->ListSessions(&context, pb::ListSessionsRequest{}, &list).error_code();
  };
  EXPECT_EQ(call(""), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(call("grpc-view-token-22233344"), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(call("grpc-view-token-222333444"), grpc::StatusCode::OK);
  EXPECT_EQ(call("grpc-control-token-000111"), grpc::StatusCode::OK);

  const auto create = [&](const std::string& token, const std::string& id) {
    grpc::ClientContext context;
    context.set_deadline(in(60s));
    context.AddMetadata("authorization", "Bearer " + token);
    pb::CreateSessionRequest request;
    request.set_id(id);
    *request.mutable_scene() = pocketProto();
    pb::SessionInfo info;
    return stub_->CreateSession(&context, request, &info).error_code();
  };
  EXPECT_EQ(create("grpc-view-token-222333444", "v"), grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_EQ(create("grpc-control-token-000111", "c"), grpc::StatusCode::OK);

  // Ingest with a view token: refused before any batch is read.
  grpc::ClientContext context;
  context.set_deadline(in(30s));
  context.AddMetadata("authorization", "Bearer grpc-view-token-222333444");
  auto stream = stub_->Ingest(&context);
  pb::IngestRequest request;
  request.set_session_id("c");
  stream->Write(request);
  stream->WritesDone();
  pb::BatchAck ack;
  EXPECT_FALSE(stream->Read(&ack));
  EXPECT_EQ(stream->Finish().error_code(), grpc::StatusCode::PERMISSION_DENIED);
}

}  // namespace
}  // namespace dextwin
