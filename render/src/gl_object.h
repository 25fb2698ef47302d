// GlObject: a move-only owner of one OpenGL object name (buffer, vertex array, texture,
// framebuffer, renderbuffer, shader, program, query) or fence (GLsync).
//
// Ownership is explicit, after Magnum's GL wrappers:
// - `Buffer{}` holds nothing (name 0) and makes no GL call: the "no create" state, also what a
//   moved-from object holds;
// - `Buffer::create()` makes a new object (DSA `glCreate*`, so the object exists at once and no
//   binding changes);
// - `Buffer::adopt(name)` takes ownership of a name made elsewhere;
// - `release()` gives the name up without deleting it; `reset()` deletes now.
// Copying is not possible; moving transfers the name and leaves the source at 0.
//
// Threading: GL calls go to the context current on the calling thread. Create, use and destroy
// (or release) every object on the thread that has its context current (EglContext), while that
// context (or one sharing its objects) is current; deleting 0 is never sent to GL.
#pragma once

#include "gl.h"

#include <utility>

namespace dextwin::render {

template <typename Policy>
class GlObject {
 public:
  using Handle = typename Policy::Handle;

  GlObject() noexcept = default;  // holds no object; no GL call
  ~GlObject() { reset(); }

  GlObject(const GlObject&) = delete;
  GlObject& operator=(const GlObject&) = delete;
  GlObject(GlObject&& other) noexcept : handle_(std::exchange(other.handle_, Handle{})) {}
  GlObject& operator=(GlObject&& other) noexcept {
    if (this != &other) reset(std::exchange(other.handle_, Handle{}));
    return *this;
  }

  // A new object; the arguments are those of the policy's create (a texture's target, a shader's
  // stage, a query's target). Holds 0 if GL refused (glCreateShader with a bad stage).
  template <typename... Args>
  [[nodiscard]] static GlObject create(Args... args) {
    return adopt(Policy::create(args...));
  }
  // Takes ownership of `handle`, which must be 0 or a live object of this kind.
  [[nodiscard]] static GlObject adopt(Handle handle) noexcept {
    GlObject object;
    object.handle_ = handle;
    return object;
  }

  Handle get() const noexcept { return handle_; }
  explicit operator bool() const noexcept { return handle_ != Handle{}; }

  // Gives the name up without deleting it; this object then holds 0.
  [[nodiscard]] Handle release() noexcept { return std::exchange(handle_, Handle{}); }
  // Deletes the held object (if any) and holds `handle` instead.
  void reset(Handle handle = Handle{}) noexcept {
    const Handle old = std::exchange(handle_, handle);
    if (old != Handle{}) Policy::destroy(old);
  }

 private:
  Handle handle_{};
};

// The policies: how each kind is made and deleted.
namespace gl_policy {

struct Buffer {
  using Handle = GLuint;
  static Handle create() {
    Handle h = 0;
    glCreateBuffers(1, &h);
    return h;
  }
  static void destroy(Handle h) { glDeleteBuffers(1, &h); }
};

struct VertexArray {
  using Handle = GLuint;
  static Handle create() {
    Handle h = 0;
    glCreateVertexArrays(1, &h);
    return h;
  }
  static void destroy(Handle h) { glDeleteVertexArrays(1, &h); }
};

struct Texture {
  using Handle = GLuint;
  static Handle create(GLenum target) {  // GL_TEXTURE_2D, GL_TEXTURE_2D_MULTISAMPLE, ...
    Handle h = 0;
    glCreateTextures(target, 1, &h);
    return h;
  }
  static void destroy(Handle h) { glDeleteTextures(1, &h); }
};

struct Framebuffer {
  using Handle = GLuint;
  static Handle create() {
    Handle h = 0;
    glCreateFramebuffers(1, &h);
    return h;
  }
  static void destroy(Handle h) { glDeleteFramebuffers(1, &h); }
};

struct Renderbuffer {
  using Handle = GLuint;
  static Handle create() {
    Handle h = 0;
    glCreateRenderbuffers(1, &h);
    return h;
  }
  static void destroy(Handle h) { glDeleteRenderbuffers(1, &h); }
};

struct Shader {
  using Handle = GLuint;
  static Handle create(GLenum stage) { return glCreateShader(stage); }  // GL_VERTEX_SHADER, ...
  static void destroy(Handle h) { glDeleteShader(h); }
};

struct Program {
  using Handle = GLuint;
  static Handle create() { return glCreateProgram(); }
  static void destroy(Handle h) { glDeleteProgram(h); }
};

struct Query {
  using Handle = GLuint;
  static Handle create(GLenum target) {  // GL_TIME_ELAPSED, GL_SAMPLES_PASSED, ...
    Handle h = 0;
    glCreateQueries(target, 1, &h);
    return h;
  }
  static void destroy(Handle h) { glDeleteQueries(1, &h); }
};

struct Sync {
  using Handle = GLsync;
  // A fence after the commands issued so far (glFenceSync(GL_SYNC_GPU_COMMANDS_COMPLETE)).
  static Handle create() { return glFenceSync(GL_SYNC_GPU_COMMANDS_COMPLETE, 0); }
  static void destroy(Handle h) { glDeleteSync(h); }
};

}  // namespace gl_policy

using Buffer = GlObject<gl_policy::Buffer>;
using VertexArray = GlObject<gl_policy::VertexArray>;
using Texture = GlObject<gl_policy::Texture>;
using Framebuffer = GlObject<gl_policy::Framebuffer>;
using Renderbuffer = GlObject<gl_policy::Renderbuffer>;
using Shader = GlObject<gl_policy::Shader>;
using Program = GlObject<gl_policy::Program>;
using Query = GlObject<gl_policy::Query>;
using Sync = GlObject<gl_policy::Sync>;  // Sync::create() inserts a fence

}  // namespace dextwin::render
