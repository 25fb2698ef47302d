#include "dextwin/render/offscreen_target.h"

#include "gl_object.h"
#include "pixel_store.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cstdio>
#include <type_traits>
#include <vector>

namespace dextwin::render {

// The public header names GL's codes and object names as unsigned int.
static_assert(std::is_same_v<GLenum, unsigned int> && std::is_same_v<GLuint, unsigned int>);

struct OffscreenTarget::Impl {
  Renderbuffer msaa_color;  // 0 for 1 sample
  Renderbuffer depth;       // multisampled with msaa_fbo, else attached to resolved_fbo
  Texture resolved_color;
  Framebuffer msaa_fbo;  // 0 for 1 sample
  Framebuffer resolved_fbo;
};

namespace {

GLenum internalFormat(ColorFormat format) {
  switch (format) {
    case ColorFormat::Rgba8:
      return GL_RGBA8;
    case ColorFormat::Rgba16F:
      return GL_RGBA16F;
    case ColorFormat::Rgba32F:
      return GL_RGBA32F;
  }
  return GL_RGBA8;
}

constexpr GLenum kDepthFormat = GL_DEPTH_COMPONENT32F;

std::string hex(GLenum value) {
  std::array<char, 16> buf{};
  std::snprintf(buf.data(), buf.size(), "0x%04x", value);
  return buf.data();
}

GLint glInteger(GLenum name) {
  GLint value = 0;
  glGetIntegerv(name, &value);
  return value;
}

// The most samples GL supports for `format` in a renderbuffer.
GLint maxSamples(GLenum format) {
  GLint count = 0;
  glGetInternalformativ(GL_RENDERBUFFER, format, GL_NUM_SAMPLE_COUNTS, 1, &count);
  if (count <= 0) return 1;
  std::vector<GLint> samples(static_cast<std::size_t>(count));
  glGetInternalformativ(GL_RENDERBUFFER, format, GL_SAMPLES, count, samples.data());
  return std::max(1, *std::max_element(samples.begin(), samples.end()));
}

}  // namespace

std::string glErrorName(GLenum error) {
  switch (error) {
    case GL_INVALID_ENUM:
      return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE:
      return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION:
      return "GL_INVALID_OPERATION";
    case GL_INVALID_FRAMEBUFFER_OPERATION:
      return "GL_INVALID_FRAMEBUFFER_OPERATION";
    case GL_OUT_OF_MEMORY:
      return "GL_OUT_OF_MEMORY";
    default:
      return "GL error " + hex(error);
  }
}

const char* colorFormatName(ColorFormat format) {
  switch (format) {
    case ColorFormat::Rgba8:
      return "RGBA8";
    case ColorFormat::Rgba16F:
      return "RGBA16F";
    case ColorFormat::Rgba32F:
      return "RGBA32F";
  }
  return "?";
}

std::string framebufferStatusName(GLenum status) {
  switch (status) {
    case GL_FRAMEBUFFER_COMPLETE:
      return "GL_FRAMEBUFFER_COMPLETE";
    case GL_FRAMEBUFFER_UNDEFINED:
      return "GL_FRAMEBUFFER_UNDEFINED";
    case GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT:
      return "GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT";
    case GL_FRAMEBUFFER_INCOMPLETE_MISSING_ATTACHMENT:
      return "GL_FRAMEBUFFER_INCOMPLETE_MISSING_ATTACHMENT";
    case GL_FRAMEBUFFER_INCOMPLETE_DRAW_BUFFER:
      return "GL_FRAMEBUFFER_INCOMPLETE_DRAW_BUFFER";
    case GL_FRAMEBUFFER_INCOMPLETE_READ_BUFFER:
      return "GL_FRAMEBUFFER_INCOMPLETE_READ_BUFFER";
    case GL_FRAMEBUFFER_UNSUPPORTED:
      return "GL_FRAMEBUFFER_UNSUPPORTED";
    case GL_FRAMEBUFFER_INCOMPLETE_MULTISAMPLE:
      return "GL_FRAMEBUFFER_INCOMPLETE_MULTISAMPLE";
    case GL_FRAMEBUFFER_INCOMPLETE_LAYER_TARGETS:
      return "GL_FRAMEBUFFER_INCOMPLETE_LAYER_TARGETS";
    case 0:
      return "0 (glCheckFramebufferStatus failed)";
    default:
      return "framebuffer status " + hex(status);
  }
}

Result<OffscreenTarget> OffscreenTarget::create(const TargetSettings& settings) {
  const std::string who = "offscreen target " + std::to_string(settings.width_px) + "x" +
                          std::to_string(settings.height_px) + " " +
                          colorFormatName(settings.color) + " with " +
                          std::to_string(settings.samples) + " samples";
  if (settings.width_px <= 0 || settings.height_px <= 0) {
    return Error{who + ": width_px and height_px must be positive"};
  }
  if (settings.samples < 1) return Error{who + ": samples must be at least 1"};
  const GLint max_size =
      std::min({glInteger(GL_MAX_TEXTURE_SIZE), glInteger(GL_MAX_RENDERBUFFER_SIZE),
                glInteger(GL_MAX_FRAMEBUFFER_WIDTH), glInteger(GL_MAX_FRAMEBUFFER_HEIGHT)});
  if (settings.width_px > max_size || settings.height_px > max_size) {
    return Error{who + ": larger than this context allows (" + std::to_string(max_size) +
                 " pixels a side)"};
  }
  const GLenum color_format = internalFormat(settings.color);
  if (settings.samples > 1) {
    const GLint max = std::min(maxSamples(color_format), maxSamples(kDepthFormat));
    if (settings.samples > max) {
      return Error{who + ": samples above this context's limit of " + std::to_string(max) +
                   " for " + colorFormatName(settings.color) + " with 32-bit float depth"};
    }
  }

  OffscreenTarget target;
  target.settings_ = settings;
  target.impl_ = std::make_unique<Impl>();
  Impl& t = *target.impl_;
  const GLsizei w = settings.width_px;
  const GLsizei h = settings.height_px;

  t.resolved_color = Texture::create(GL_TEXTURE_2D);
  glTextureStorage2D(t.resolved_color.get(), 1, color_format, w, h);
  glTextureParameteri(t.resolved_color.get(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTextureParameteri(t.resolved_color.get(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTextureParameteri(t.resolved_color.get(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTextureParameteri(t.resolved_color.get(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  t.resolved_fbo = Framebuffer::create();
  glNamedFramebufferTexture(t.resolved_fbo.get(), GL_COLOR_ATTACHMENT0, t.resolved_color.get(), 0);

  t.depth = Renderbuffer::create();
  if (settings.samples > 1) {
    t.msaa_color = Renderbuffer::create();
    glNamedRenderbufferStorageMultisample(t.msaa_color.get(), settings.samples, color_format, w, h);
    glNamedRenderbufferStorageMultisample(t.depth.get(), settings.samples, kDepthFormat, w, h);
    GLint granted = 0;
    glGetNamedRenderbufferParameteriv(t.msaa_color.get(), GL_RENDERBUFFER_SAMPLES, &granted);
    target.settings_.samples = granted > 0 ? granted : settings.samples;
    t.msaa_fbo = Framebuffer::create();
    glNamedFramebufferRenderbuffer(t.msaa_fbo.get(), GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                                   t.msaa_color.get());
    glNamedFramebufferRenderbuffer(t.msaa_fbo.get(), GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER,
                                   t.depth.get());
  } else {
    glNamedRenderbufferStorage(t.depth.get(), kDepthFormat, w, h);
    glNamedFramebufferRenderbuffer(t.resolved_fbo.get(), GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER,
                                   t.depth.get());
  }

  if (const GLenum error = glGetError(); error != GL_NO_ERROR) {
    return Error{who + ": " + glErrorName(error) + " while making its textures and framebuffers"};
  }
  const auto check = [&](const Framebuffer& fbo, const char* which) -> Status {
    if (!fbo) return {};
    const GLenum status = glCheckNamedFramebufferStatus(fbo.get(), GL_FRAMEBUFFER);
    if (status == GL_FRAMEBUFFER_COMPLETE) return {};
    return Error{who + ": the " + which +
                 " framebuffer is incomplete: " + framebufferStatusName(status)};
  };
  if (Status s = check(t.msaa_fbo, "multisampled"); !s) return s.error();
  if (Status s = check(t.resolved_fbo, "resolved"); !s) return s.error();
  return target;
}

OffscreenTarget::OffscreenTarget() = default;
OffscreenTarget::OffscreenTarget(OffscreenTarget&&) noexcept = default;
OffscreenTarget& OffscreenTarget::operator=(OffscreenTarget&&) noexcept = default;
OffscreenTarget::~OffscreenTarget() = default;

GLuint OffscreenTarget::drawFramebuffer() const {
  return impl_->msaa_fbo ? impl_->msaa_fbo.get() : impl_->resolved_fbo.get();
}

GLuint OffscreenTarget::resolvedFramebuffer() const {
  return impl_->resolved_fbo.get();
}

GLuint OffscreenTarget::resolvedColorTexture() const {
  return impl_->resolved_color.get();
}

void OffscreenTarget::bindForDrawing() const {
  glBindFramebuffer(GL_FRAMEBUFFER, drawFramebuffer());
  glViewport(0, 0, settings_.width_px, settings_.height_px);
}

void OffscreenTarget::resolve() const {
  if (!impl_->msaa_fbo) return;
  // The scissor test clips blits too; a resolve is always of the whole frame.
  const bool scissor = glIsEnabled(GL_SCISSOR_TEST) == GL_TRUE;
  if (scissor) glDisable(GL_SCISSOR_TEST);
  const GLint w = settings_.width_px;
  const GLint h = settings_.height_px;
  glBlitNamedFramebuffer(impl_->msaa_fbo.get(), impl_->resolved_fbo.get(), 0, 0, w, h, 0, 0, w, h,
                         GL_COLOR_BUFFER_BIT, GL_NEAREST);
  if (scissor) glEnable(GL_SCISSOR_TEST);
}

void OffscreenTarget::read(GLenum type, void* pixels, std::size_t pixel_bytes) const {
  resolve();
  {
    const PackState pack(impl_->resolved_fbo.get(), 0);
    glReadPixels(0, 0, settings_.width_px, settings_.height_px, GL_RGBA, type, pixels);
  }
  const std::size_t w = static_cast<std::size_t>(settings_.width_px);
  const std::size_t h = static_cast<std::size_t>(settings_.height_px);

  // GL's rows run bottom-up; images run top-down.
  const std::size_t row_bytes = w * pixel_bytes;
  auto* bytes = static_cast<std::uint8_t*>(pixels);
  for (std::size_t top = 0, bottom = h - 1; top < bottom; ++top, --bottom) {
    std::swap_ranges(bytes + top * row_bytes, bytes + (top + 1) * row_bytes,
                     bytes + bottom * row_bytes);
  }
}

void OffscreenTarget::readRgba8(std::vector<std::uint8_t>& out) const {
  out.resize(static_cast<std::size_t>(settings_.width_px) * settings_.height_px * 4);
  read(GL_UNSIGNED_BYTE, out.data(), 4);
}

void OffscreenTarget::readRgbaFloat(std::vector<float>& out) const {
  out.resize(static_cast<std::size_t>(settings_.width_px) * settings_.height_px * 4);
  read(GL_FLOAT, out.data(), 4 * sizeof(float));
}

}  // namespace dextwin::render
