// OffscreenTarget: where a frame is drawn without a window: a multisampled colour + depth
// framebuffer of width x height pixels, resolved into a single-sample colour texture and read back.
//
// Draw after bindForDrawing(); resolve() blits the samples into the resolved texture (what later
// passes and encoders sample); readRgba8 / readRgbaFloat resolve and then read the whole frame,
// rows top-first (row 0 is the top of the image, unlike GL's bottom-up window coordinates).
// Readback is synchronous (glReadPixels into client memory); reading through pooled pixel buffer
// objects, so that encoding never waits on drawing, is left for a later step.
//
// Needs the context current (egl_context.h); the GL objects belong to it.
#pragma once

#include "dextwin/render/error.h"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace dextwin::render {

enum class ColorFormat { Rgba8, Rgba16F, Rgba32F };

// "RGBA8", "RGBA16F", "RGBA32F".
const char* colorFormatName(ColorFormat format);

// The name of a glCheckFramebufferStatus result ("GL_FRAMEBUFFER_INCOMPLETE_MULTISAMPLE"); the
// code is a GLenum (unsigned int).
std::string framebufferStatusName(unsigned int status);
// The name of a glGetError code ("GL_INVALID_OPERATION").
std::string glErrorName(unsigned int error);

struct TargetSettings {
  int width_px = 0;
  int height_px = 0;
  int samples = 4;  // per pixel; 1 draws straight into the resolved framebuffer (no multisampling)
  ColorFormat color = ColorFormat::Rgba8;
};

class OffscreenTarget {
 public:
  // Makes the framebuffers. Errors name the setting at fault (size or samples beyond what the
  // context allows, with its limit) or the framebuffer and its incomplete status.
  static Result<OffscreenTarget> create(const TargetSettings& settings);

  OffscreenTarget(OffscreenTarget&&) noexcept;
  OffscreenTarget& operator=(OffscreenTarget&&) noexcept;
  ~OffscreenTarget();

  // Binds the drawing framebuffer (multisampled, or the resolved one for 1 sample) to
  // GL_FRAMEBUFFER and sets the viewport to the whole target.
  void bindForDrawing() const;
  // Blits the colour samples into the resolved texture (a no-op for 1 sample). Leaves the
  // framebuffer bindings as they were.
  void resolve() const;
  // Resolves and reads the frame as 8-bit RGBA (float formats clamp to [0, 1] and round):
  // width * height * 4 bytes, rows top-first. Leaves the read framebuffer, pixel pack buffer and
  // pack alignment as they were.
  void readRgba8(std::vector<std::uint8_t>& out) const;
  // The same as float RGBA: width * height * 4 floats (RGBA8 reads as c / 255).
  void readRgbaFloat(std::vector<float>& out) const;

  int width() const { return settings_.width_px; }
  int height() const { return settings_.height_px; }
  int samples() const { return settings_.samples; }
  ColorFormat colorFormat() const { return settings_.color; }
  // The GL names (GLuint) of its framebuffers and resolved colour texture, for code that draws
  // or reads with GL itself.
  unsigned int drawFramebuffer() const;
  unsigned int resolvedFramebuffer() const;
  unsigned int resolvedColorTexture() const;

 private:
  struct Impl;  // offscreen_target.cpp: the renderbuffers, texture and framebuffers
  OffscreenTarget();
  void read(unsigned int type, void* pixels, std::size_t pixel_bytes) const;

  TargetSettings settings_;  // samples: what GL gave (it may round a count up)
  std::unique_ptr<Impl> impl_;
};

}  // namespace dextwin::render
