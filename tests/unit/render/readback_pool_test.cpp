// ReadbackPool: pooled PBO readback against the synchronous readRgba8 / readRgbaFloat bit for
// bit, rows top-first, more readbacks in flight than buffers under both policies, storage reuse,
// the GL state left behind, and the errors.
#include "dextwin/render/readback_pool.h"

#include "dextwin/render/offscreen_target.h"
#include "gl_test.h"
#include "shader_compile.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace dextwin::render {
namespace {

class ReadbackPoolGl : public test::GlTest {};

OffscreenTarget makeTarget(int w, int h, int samples, ColorFormat color = ColorFormat::Rgba8) {
  Result<OffscreenTarget> target = OffscreenTarget::create({w, h, samples, color});
  EXPECT_TRUE(target.ok()) << target.error().message;
  return std::move(target).value();
}

ReadbackPool makePool(const ReadbackSettings& settings = {}) {
  Result<ReadbackPool> pool = ReadbackPool::create(settings);
  EXPECT_TRUE(pool.ok()) << pool.error().message;
  return std::move(pool).value();
}

// A full-screen triangle whose colour is a function of the window pixel (x, y), y up:
// R = x mod 256, G = y mod 256, B = (x + 3y + seed) mod 256 (in 8-bit levels), A = 255 - seed;
// `scale` multiplies all four for float targets (beyond 1 and negative when asked).
constexpr const char* kFragment = R"(#version 430 core
uniform int u_seed;
uniform float u_scale;
out vec4 colour;
void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  vec4 levels = vec4(p.x & 255, p.y & 255, (p.x + 3 * p.y + u_seed) & 255, 255 - u_seed);
  colour = u_scale * levels / 255.0;
}
)";

class PatternDrawer {
 public:
  PatternDrawer() {
    const std::array<ShaderSource, 2> stages{
        {{GL_VERTEX_SHADER, test::kFullScreenTriangleVertex}, {GL_FRAGMENT_SHADER, kFragment}}};
    Result<Program> p = buildProgram(stages, "readback pattern");
    EXPECT_TRUE(p.ok()) << p.error().message;
    if (p.ok()) program_ = std::move(p).value();
    vao_ = VertexArray::create();
  }
  void draw(const OffscreenTarget& target, int seed, float scale = 1.0f) const {
    target.bindForDrawing();
    glClearColor(0, 0, 0, 0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glUseProgram(program_.get());
    glUniform1i(glGetUniformLocation(program_.get(), "u_seed"), seed);
    glUniform1f(glGetUniformLocation(program_.get(), "u_scale"), scale);
    glBindVertexArray(vao_.get());
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glBindVertexArray(0);
    glUseProgram(0);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
  }

 private:
  Program program_;
  VertexArray vao_;
};

// The pattern's expected RGBA8 value at image row `row` (top-first), column x.
std::array<std::uint8_t, 4> expected(int x, int row, int height, int seed) {
  const int y = height - 1 - row;
  return {static_cast<std::uint8_t>(x & 255), static_cast<std::uint8_t>(y & 255),
          static_cast<std::uint8_t>((x + 3 * y + seed) & 255),
          static_cast<std::uint8_t>(255 - seed)};
}

// Pixels of an RGBA8 frame that differ from the pattern drawn with `seed`.
std::size_t patternMismatches(const Frame& f, int seed) {
  std::size_t wrong = 0;
  for (int row = 0; row < f.height_px; ++row) {
    for (int x = 0; x < f.width_px; ++x) {
      const std::uint8_t* p = &f.rgba8[(static_cast<std::size_t>(row) * f.width_px + x) * 4];
      const auto e = expected(x, row, f.height_px, seed);
      wrong += p[0] != e[0] || p[1] != e[1] || p[2] != e[2] || p[3] != e[3];
    }
  }
  return wrong;
}

TEST_F(ReadbackPoolGl, MatchesTheSynchronousReadBitForBitRowsTopFirst) {
  const PatternDrawer drawer;
  ReadbackPool pool = makePool();
  for (const int samples : {1, 4}) {
    const OffscreenTarget target = makeTarget(96, 40, samples);
    drawer.draw(target, 17);
    std::vector<std::uint8_t> sync;
    target.readRgba8(sync);
    Result<ReadbackTicket> ticket = pool.begin(target);
    ASSERT_TRUE(ticket.ok()) << ticket.error().message;
    Result<PooledFrame> frame = pool.finish(*ticket);
    ASSERT_TRUE(frame.ok()) << frame.error().message;
    const Frame& f = **frame;
    ASSERT_EQ(f.type, PixelType::Rgba8);
    ASSERT_EQ(f.width_px, 96);
    ASSERT_EQ(f.height_px, 40);
    EXPECT_EQ(f.rgba8, sync) << samples << " samples";
    // Row 0 is the top: window row 39 (G = 39), not 0.
    EXPECT_EQ(f.rgba8[1], 39);
    EXPECT_EQ(f.rgba8[f.rgba8.size() - 4 + 1], 0);
    EXPECT_EQ(patternMismatches(f, 17), 0u) << samples << " samples";
  }
  EXPECT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));
}

TEST_F(ReadbackPoolGl, FloatReadbackMatchesReadRgbaFloat) {
  const PatternDrawer drawer;
  ReadbackPool pool = makePool();
  const OffscreenTarget target = makeTarget(50, 30, 1, ColorFormat::Rgba32F);
  drawer.draw(target, 5, -3.5f);  // negative and beyond 1: kept by a float target
  std::vector<float> sync;
  target.readRgbaFloat(sync);
  Result<ReadbackTicket> ticket = pool.begin(target, PixelType::RgbaFloat);
  ASSERT_TRUE(ticket.ok()) << ticket.error().message;
  Result<PooledFrame> frame = pool.finish(*ticket);
  ASSERT_TRUE(frame.ok()) << frame.error().message;
  ASSERT_EQ((*frame)->type, PixelType::RgbaFloat);
  EXPECT_EQ((*frame)->rgba_float, sync);
  // Top-left pixel: x = 0, y = 29: G = -3.5 * 29 / 255.
  EXPECT_FLOAT_EQ((*frame)->rgba_float[1], -3.5f * 29.0f / 255.0f);

  // RGBA8 from the float target clamps, as the synchronous read does.
  std::vector<std::uint8_t> sync8;
  target.readRgba8(sync8);
  Result<ReadbackTicket> t8 = pool.begin(target, PixelType::Rgba8);
  ASSERT_TRUE(t8.ok());
  Result<PooledFrame> f8 = pool.finish(*t8);
  ASSERT_TRUE(f8.ok());
  EXPECT_EQ((*f8)->rgba8, sync8);
  EXPECT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));
}

TEST_F(ReadbackPoolGl, MoreReadbacksThanBuffersWaitForTheOldest) {
  const PatternDrawer drawer;
  ReadbackPool pool = makePool({.buffers = 2});
  const OffscreenTarget target = makeTarget(64, 48, 1);
  std::vector<ReadbackTicket> tickets;
  for (int i = 0; i < 5; ++i) {
    drawer.draw(target, i * 10);
    Result<ReadbackTicket> t = pool.begin(target);
    ASSERT_TRUE(t.ok()) << t.error().message;
    tickets.push_back(*t);
    EXPECT_LE(pool.inFlight(), 2u);
  }
  EXPECT_EQ(pool.pending(), 5u);
  EXPECT_EQ(pool.inFlight(), 2u);
  // Out of order: the last first, then the rest.
  Result<PooledFrame> last = pool.finish(tickets[4]);
  ASSERT_TRUE(last.ok()) << last.error().message;
  EXPECT_EQ(patternMismatches(**last, 40), 0u);
  for (int i = 0; i < 4; ++i) {
    Result<PooledFrame> f = pool.finish(tickets[static_cast<std::size_t>(i)]);
    ASSERT_TRUE(f.ok()) << f.error().message;
    EXPECT_EQ(patternMismatches(**f, i * 10), 0u) << "frame " << i;
  }
  EXPECT_EQ(pool.pending(), 0u);
  EXPECT_EQ(pool.inFlight(), 0u);
  EXPECT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));
}

TEST_F(ReadbackPoolGl, RefusePolicyReturnsAnErrorWhenAllBuffersAreInFlight) {
  const PatternDrawer drawer;
  ReadbackPool pool = makePool({.buffers = 2, .when_full = ReadbackSettings::FullPolicy::Refuse});
  const OffscreenTarget target = makeTarget(32, 16, 1);
  drawer.draw(target, 1);
  Result<ReadbackTicket> a = pool.begin(target);
  Result<ReadbackTicket> b = pool.begin(target);
  ASSERT_TRUE(a.ok() && b.ok());
  Result<ReadbackTicket> c = pool.begin(target);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().message.find("all 2 pixel buffers are in flight"), std::string::npos)
      << c.error().message;
  ASSERT_TRUE(pool.finish(*a).ok());
  Result<ReadbackTicket> d = pool.begin(target);
  ASSERT_TRUE(d.ok()) << d.error().message;
  EXPECT_TRUE(pool.finish(*b).ok());
  EXPECT_TRUE(pool.finish(*d).ok());
}

TEST_F(ReadbackPoolGl, TryFinishNeverWaitsAndTicketsAreTakenOnce) {
  const PatternDrawer drawer;
  ReadbackPool pool = makePool();
  const OffscreenTarget target = makeTarget(40, 20, 4);
  drawer.draw(target, 3);
  Result<ReadbackTicket> t = pool.begin(target);
  ASSERT_TRUE(t.ok());
  glFinish();  // now the fence has signalled: tryFinish must hand the frame over
  Result<std::optional<PooledFrame>> got = pool.tryFinish(*t);
  ASSERT_TRUE(got.ok()) << got.error().message;
  ASSERT_TRUE(got->has_value());
  EXPECT_EQ(patternMismatches(***got, 3), 0u);

  Result<std::optional<PooledFrame>> again = pool.tryFinish(*t);
  ASSERT_FALSE(again.ok());
  EXPECT_NE(
      again.error().message.find("readback ticket " + std::to_string(t->id) + " is not pending"),
      std::string::npos)
      << again.error().message;
  EXPECT_FALSE(pool.finish(*t).ok());
  EXPECT_FALSE(pool.finish(ReadbackTicket{999}).ok());

  // A poll loop ends with the frame (tryFinish flushes, so the fence does signal).
  drawer.draw(target, 4);
  Result<ReadbackTicket> u = pool.begin(target);
  ASSERT_TRUE(u.ok());
  std::optional<PooledFrame> frame;
  for (int i = 0; i < 100000 && !frame; ++i) {
    Result<std::optional<PooledFrame>> r = pool.tryFinish(*u);
    ASSERT_TRUE(r.ok()) << r.error().message;
    frame = *r;
  }
  ASSERT_TRUE(frame.has_value());
  EXPECT_EQ(patternMismatches(**frame, 4), 0u);
}

TEST_F(ReadbackPoolGl, ReleasedFramesHandTheirStorageBack) {
  const PatternDrawer drawer;
  ReadbackPool pool = makePool();
  const OffscreenTarget target = makeTarget(64, 32, 1);
  drawer.draw(target, 2);
  Result<ReadbackTicket> t = pool.begin(target);
  ASSERT_TRUE(t.ok());
  Result<PooledFrame> first = pool.finish(*t);
  ASSERT_TRUE(first.ok());
  const std::uint8_t* storage = (*first)->rgba8.data();
  first = Error{"released"};  // drop the only reference
  EXPECT_EQ(pool.framesFree(), 1u);
  for (int i = 0; i < 10; ++i) {
    drawer.draw(target, i);
    Result<ReadbackTicket> next = pool.begin(target);
    ASSERT_TRUE(next.ok());
    Result<PooledFrame> frame = pool.finish(*next);
    ASSERT_TRUE(frame.ok());
    EXPECT_EQ((*frame)->rgba8.data(), storage) << "frame " << i;
    EXPECT_EQ(patternMismatches(**frame, i), 0u) << "frame " << i;
  }
  EXPECT_EQ(pool.framesAllocated(), 1u);

  // A frame held while another is read gets a second storage; a smaller target reuses a larger
  // frame's storage.
  Result<ReadbackTicket> a = pool.begin(target);
  Result<PooledFrame> held = pool.finish(*a);
  ASSERT_TRUE(held.ok());
  Result<ReadbackTicket> b = pool.begin(target);
  Result<PooledFrame> other = pool.finish(*b);
  ASSERT_TRUE(other.ok());
  EXPECT_NE((*held)->rgba8.data(), (*other)->rgba8.data());
  EXPECT_EQ(pool.framesAllocated(), 2u);
  other = Error{"released"};
  const OffscreenTarget small = makeTarget(16, 8, 1);
  drawer.draw(small, 9);
  Result<ReadbackTicket> s = pool.begin(small);
  Result<PooledFrame> small_frame = pool.finish(*s);
  ASSERT_TRUE(small_frame.ok());
  EXPECT_EQ((*small_frame)->width_px, 16);
  EXPECT_EQ((*small_frame)->rgba8.size(), 16u * 8u * 4u);
  EXPECT_EQ(patternMismatches(**small_frame, 9), 0u);
  EXPECT_EQ(pool.framesAllocated(), 2u);
}

TEST_F(ReadbackPoolGl, FramesOutliveThePoolAndLargerTargetsGrowTheBuffers) {
  const PatternDrawer drawer;
  PooledFrame kept;
  {
    ReadbackPool pool = makePool({.buffers = 1});
    const OffscreenTarget small = makeTarget(20, 10, 1);
    const OffscreenTarget large = makeTarget(200, 100, 1);
    drawer.draw(small, 6);
    Result<ReadbackTicket> a = pool.begin(small);
    ASSERT_TRUE(a.ok());
    Result<PooledFrame> fa = pool.finish(*a);
    ASSERT_TRUE(fa.ok());
    EXPECT_EQ(patternMismatches(**fa, 6), 0u);
    drawer.draw(large, 7);
    Result<ReadbackTicket> b = pool.begin(large);
    ASSERT_TRUE(b.ok());
    Result<PooledFrame> fb = pool.finish(*b);
    ASSERT_TRUE(fb.ok());
    EXPECT_EQ(patternMismatches(**fb, 7), 0u);
    kept = *fb;
  }
  ASSERT_EQ(kept->width_px, 200);
  EXPECT_EQ(patternMismatches(*kept, 7), 0u);
  kept.reset();  // the pool is gone: the storage is simply freed (ASan checks)
  EXPECT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));
}

TEST_F(ReadbackPoolGl, BeginLeavesTheStateItFound) {
  const PatternDrawer drawer;
  ReadbackPool pool = makePool();
  const OffscreenTarget target = makeTarget(32, 32, 4);
  const OffscreenTarget other = makeTarget(8, 8, 1);
  drawer.draw(target, 0);
  const Buffer pack = Buffer::create();
  glNamedBufferData(pack.get(), 64, nullptr, GL_STREAM_READ);
  glBindBuffer(GL_PIXEL_PACK_BUFFER, pack.get());
  glBindFramebuffer(GL_READ_FRAMEBUFFER, other.resolvedFramebuffer());
  glPixelStorei(GL_PACK_ALIGNMENT, 8);
  glPixelStorei(GL_PACK_ROW_LENGTH, 3);
  Result<ReadbackTicket> t = pool.begin(target);
  ASSERT_TRUE(t.ok());
  GLint read = 0, bound = 0, alignment = 0, row_length = 0;
  glGetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &read);
  glGetIntegerv(GL_PIXEL_PACK_BUFFER_BINDING, &bound);
  glGetIntegerv(GL_PACK_ALIGNMENT, &alignment);
  glGetIntegerv(GL_PACK_ROW_LENGTH, &row_length);
  EXPECT_EQ(static_cast<GLuint>(read), other.resolvedFramebuffer());
  EXPECT_EQ(static_cast<GLuint>(bound), pack.get());
  EXPECT_EQ(alignment, 8);
  EXPECT_EQ(row_length, 3);
  glBindBuffer(GL_PIXEL_PACK_BUFFER, 0);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glPixelStorei(GL_PACK_ROW_LENGTH, 0);
  Result<PooledFrame> f = pool.finish(*t);
  ASSERT_TRUE(f.ok());
  EXPECT_EQ(patternMismatches(**f, 0), 0u);
  EXPECT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));
}

TEST(ReadbackPool, SettingsErrorsNameTheFieldAndValue) {
  const auto message = [](const ReadbackSettings& s) {
    Result<ReadbackPool> p = ReadbackPool::create(s);
    return p.ok() ? std::string("(ok)") : p.error().message;
  };
  EXPECT_EQ(message({.buffers = 0}), "readback buffers 0 is outside 1..16");
  EXPECT_EQ(message({.free_frames = -1}), "readback free_frames -1 is outside 0..64");
  EXPECT_EQ(message({.wait_timeout_ms = 0}), "readback wait_timeout_ms 0 is outside 1..60000");
  EXPECT_EQ(message({}), "(ok)");  // no GL needed until begin()
}

}  // namespace
}  // namespace dextwin::render
