// GlObject: each kind is made, moved, released, adopted and deleted as its owner says.
#include "gl_object.h"

#include "gl_test.h"

#include <gtest/gtest.h>

#include <type_traits>

namespace dextwin::render {
namespace {

static_assert(!std::is_copy_constructible_v<Buffer> && !std::is_copy_assignable_v<Buffer>);
static_assert(std::is_nothrow_move_constructible_v<Buffer> &&
              std::is_nothrow_move_assignable_v<Buffer>);
static_assert(std::is_same_v<Sync::Handle, GLsync>);

TEST(GlObject, DefaultHoldsNothingWithoutAContext) {
  const Buffer buffer;  // no context is current here: no GL call may be made
  EXPECT_EQ(buffer.get(), 0u);
  EXPECT_FALSE(buffer);
  const Sync sync;
  EXPECT_EQ(sync.get(), nullptr);
  Texture moved_into = Texture{};
  EXPECT_FALSE(moved_into);
}

// One kind's life: create, move (source at 0), move-assign (old object deleted), destroy.
template <typename Object, typename IsFn, typename... Args>
void checkLifecycle(IsFn is_object, Args... create_args) {
  typename Object::Handle name{};
  {
    Object a = Object::create(create_args...);
    ASSERT_TRUE(a);
    name = a.get();
    EXPECT_EQ(is_object(name), GL_TRUE);

    Object b = std::move(a);
    EXPECT_EQ(a.get(), typename Object::Handle{});  // NOLINT(bugprone-use-after-move)
    EXPECT_FALSE(a);                                // NOLINT(bugprone-use-after-move)
    EXPECT_EQ(b.get(), name);
    EXPECT_EQ(is_object(name), GL_TRUE);

    Object c = Object::create(create_args...);
    const typename Object::Handle replaced = c.get();
    c = std::move(b);  // deletes what c held
    EXPECT_EQ(c.get(), name);
    EXPECT_EQ(b.get(), typename Object::Handle{});  // NOLINT(bugprone-use-after-move)
    EXPECT_EQ(is_object(replaced), GL_FALSE);
  }
  EXPECT_EQ(is_object(name), GL_FALSE);  // deleted with its last owner
  EXPECT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));
}

class GlObjectGl : public test::GlTest {};

TEST_F(GlObjectGl, BufferLifecycle) {
  checkLifecycle<Buffer>(glIsBuffer);
}
TEST_F(GlObjectGl, VertexArrayLifecycle) {
  checkLifecycle<VertexArray>(glIsVertexArray);
}
TEST_F(GlObjectGl, TextureLifecycle) {
  checkLifecycle<Texture>(glIsTexture, GL_TEXTURE_2D);
}
TEST_F(GlObjectGl, FramebufferLifecycle) {
  checkLifecycle<Framebuffer>(glIsFramebuffer);
}
TEST_F(GlObjectGl, RenderbufferLifecycle) {
  checkLifecycle<Renderbuffer>(glIsRenderbuffer);
}
TEST_F(GlObjectGl, ShaderLifecycle) {
  checkLifecycle<Shader>(glIsShader, GL_FRAGMENT_SHADER);
}
TEST_F(GlObjectGl, ProgramLifecycle) {
  checkLifecycle<Program>(glIsProgram);
}
TEST_F(GlObjectGl, QueryLifecycle) {
  checkLifecycle<Query>(glIsQuery, GL_TIME_ELAPSED);
}
TEST_F(GlObjectGl, SyncLifecycle) {
  checkLifecycle<Sync>(glIsSync);
}

TEST_F(GlObjectGl, ReleaseGivesTheNameUpAndAdoptTakesItBack) {
  GLuint name = 0;
  {
    Buffer owner = Buffer::create();
    name = owner.release();
    EXPECT_FALSE(owner);
  }
  EXPECT_EQ(glIsBuffer(name), GL_TRUE);  // released, so not deleted
  {
    const Buffer adopted = Buffer::adopt(name);
    EXPECT_EQ(adopted.get(), name);
  }
  EXPECT_EQ(glIsBuffer(name), GL_FALSE);

  Texture texture = Texture::create(GL_TEXTURE_2D);
  const GLuint first = texture.get();
  texture.reset();
  EXPECT_FALSE(texture);
  EXPECT_EQ(glIsTexture(first), GL_FALSE);
  EXPECT_EQ(glGetError(), static_cast<GLenum>(GL_NO_ERROR));
}

TEST_F(GlObjectGl, ASyncSignalsAfterFinish) {
  const Sync fence = Sync::create();
  ASSERT_TRUE(fence);
  const GLenum waited = glClientWaitSync(fence.get(), GL_SYNC_FLUSH_COMMANDS_BIT, 1'000'000'000);
  EXPECT_TRUE(waited == GL_ALREADY_SIGNALED || waited == GL_CONDITION_SATISFIED) << waited;
}

}  // namespace
}  // namespace dextwin::render
