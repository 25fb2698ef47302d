#include "gbuffer.h"

#include "dextwin/render/offscreen_target.h"

#include <string>

namespace dextwin::render {

Result<GBuffer> GBuffer::create(int width_px, int height_px) {
  const std::string who =
      "surface buffers " + std::to_string(width_px) + "x" + std::to_string(height_px);
  if (width_px <= 0 || height_px <= 0) {
    return Error{who + ": width_px and height_px must be positive"};
  }
  GBuffer g;
  g.width_px_ = width_px;
  g.height_px_ = height_px;
  const auto makeTexture = [](int w, int h) {
    Texture t = Texture::create(GL_TEXTURE_2D);
    glTextureStorage2D(t.get(), 1, GL_RGBA32F, w, h);
    glTextureParameteri(t.get(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(t.get(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTextureParameteri(t.get(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTextureParameteri(t.get(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    return t;
  };
  g.position_ = makeTexture(width_px, height_px);
  g.normal_ = makeTexture(width_px, height_px);
  g.depth_stencil_ = Renderbuffer::create();
  glNamedRenderbufferStorage(g.depth_stencil_.get(), GL_DEPTH32F_STENCIL8, width_px, height_px);

  g.surfaces_fbo_ = Framebuffer::create();
  const GLuint fbo = g.surfaces_fbo_.get();
  glNamedFramebufferTexture(fbo, GL_COLOR_ATTACHMENT0, g.position_.get(), 0);
  glNamedFramebufferTexture(fbo, GL_COLOR_ATTACHMENT1, g.normal_.get(), 0);
  const GLenum buffers[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2};
  glNamedFramebufferDrawBuffers(fbo, 2, buffers);
  glNamedFramebufferRenderbuffer(fbo, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER,
                                 g.depth_stencil_.get());
  g.shading_fbo_ = Framebuffer::create();
  glNamedFramebufferRenderbuffer(g.shading_fbo_.get(), GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER,
                                 g.depth_stencil_.get());

  if (const GLenum error = glGetError(); error != GL_NO_ERROR) {
    return Error{who + ": " + glErrorName(error) + " while making their textures and framebuffer"};
  }
  if (const GLenum status = glCheckNamedFramebufferStatus(fbo, GL_FRAMEBUFFER);
      status != GL_FRAMEBUFFER_COMPLETE) {
    return Error{who + ": the framebuffer is incomplete: " + framebufferStatusName(status)};
  }
  return g;
}

Status GBuffer::bindForSurfaces(bool patch_coordinates) {
  if (patch_coordinates && !patch_) {
    // Made the first time a frame has a planar patch in view.
    patch_ = Texture::create(GL_TEXTURE_2D);
    glTextureStorage2D(patch_.get(), 1, GL_RGBA32F, width_px_, height_px_);
    glTextureParameteri(patch_.get(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(patch_.get(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glNamedFramebufferTexture(surfaces_fbo_.get(), GL_COLOR_ATTACHMENT2, patch_.get(), 0);
    if (const GLenum status = glCheckNamedFramebufferStatus(surfaces_fbo_.get(), GL_FRAMEBUFFER);
        status != GL_FRAMEBUFFER_COMPLETE) {
      return Error{"surface buffers " + std::to_string(width_px_) + "x" +
                   std::to_string(height_px_) + ": with the patch buffer the framebuffer is " +
                   "incomplete: " + framebufferStatusName(status)};
    }
  }
  const GLenum buffers[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2};
  glNamedFramebufferDrawBuffers(surfaces_fbo_.get(), patch_coordinates ? 3 : 2, buffers);
  glBindFramebuffer(GL_FRAMEBUFFER, surfaces_fbo_.get());
  glViewport(0, 0, width_px_, height_px_);
  return {};
}

Status GBuffer::bindForShading(GLuint color_texture) {
  // Attached every time: a texture name can be deleted and reused between frames.
  glNamedFramebufferTexture(shading_fbo_.get(), GL_COLOR_ATTACHMENT0, color_texture, 0);
  if (const GLenum status = glCheckNamedFramebufferStatus(shading_fbo_.get(), GL_FRAMEBUFFER);
      status != GL_FRAMEBUFFER_COMPLETE) {
    return Error{"surface buffers " + std::to_string(width_px_) + "x" + std::to_string(height_px_) +
                 ": the shading framebuffer with colour texture " + std::to_string(color_texture) +
                 " is incomplete: " + framebufferStatusName(status)};
  }
  glBindFramebuffer(GL_FRAMEBUFFER, shading_fbo_.get());
  glViewport(0, 0, width_px_, height_px_);
  return {};
}

void GBuffer::bindTextures() const {
  glBindTextureUnit(kPositionUnit, position_.get());
  glBindTextureUnit(kNormalUnit, normal_.get());
  glBindTextureUnit(kPatchUnit, patch_.get());
}

}  // namespace dextwin::render
