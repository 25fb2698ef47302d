// GBuffer: the surface buffers of the deferred path (FrameRenderer, ShadingPath::Deferred).
//
// The first pass (shaders/gbuffer.frag) draws the chunk meshes once with a cheap shader that
// stores what each pixel sees of the surface; the second (shaders/surface_deferred.frag) shades
// each covered pixel exactly once. On llvmpipe this pays because the look is expensive and the
// triangles are small: a whole-part frame of the turning scene shades 4x4-pixel blocks of which
// about one lane in seven is covered, so the forward pass runs the look about seven times per
// visible pixel, the deferred one once.
//
// Single-sample, width x height:
//   0  RGBA32F  position (mm, relative to the camera target), footprint (mm)
//   1  RGBA32F  normal (towards the viewer's side, not unit), planar patch u (mm)
//   2  RGBA32F  planar patch v (mm), planar patch tangent; written only where the frame asks for
//               patch coordinates (a planar height patch in view), and made the first time
//   So 40 bytes a pixel, 56 with buffer 2: 37 MB at 1280x720, 52 MB with buffer 2.
//   depth and stencil: DEPTH32F_STENCIL8; the stencil holds the material slot (1...255) of each
//   pixel, 0 where nothing was drawn.
//
// Needs the context current; its GL objects belong to it (gl_object.h).
#pragma once

#include "dextwin/render/error.h"
#include "gl_object.h"

namespace dextwin::render {

class GBuffer {
 public:
  // Errors name the size, or the framebuffer and its incomplete status.
  static Result<GBuffer> create(int width_px, int height_px);

  GBuffer(GBuffer&&) noexcept = default;
  GBuffer& operator=(GBuffer&&) noexcept = default;

  int width() const { return width_px_; }
  int height() const { return height_px_; }

  // Binds the first pass's framebuffer (buffers 0 and 1, buffer 2 too with `patch_coordinates`,
  // made then if it does not exist yet, and the depth-stencil buffer) to GL_FRAMEBUFFER and sets
  // the viewport to the whole buffer. Errors: the framebuffer with buffer 2 is incomplete.
  Status bindForSurfaces(bool patch_coordinates);
  // Binds a framebuffer of `color_texture` (a single-sample texture of this size: the target's
  // resolved colour) with this depth-stencil buffer, for the second pass, and sets the viewport.
  // Errors: the framebuffer is incomplete (a texture of another size or format).
  Status bindForShading(GLuint color_texture);
  // Binds the buffers as textures to units UNIT_GBUFFER_POSITION ... (shaders/common.glsl);
  // buffer 2's unit gets 0 until it exists.
  void bindTextures() const;

  static constexpr GLuint kPositionUnit = 4;  // UNIT_GBUFFER_POSITION
  static constexpr GLuint kNormalUnit = 5;    // UNIT_GBUFFER_NORMAL
  static constexpr GLuint kPatchUnit = 6;     // UNIT_GBUFFER_PATCH

 private:
  GBuffer() = default;

  int width_px_ = 0;
  int height_px_ = 0;
  Texture position_;
  Texture normal_;
  Texture patch_;
  Renderbuffer depth_stencil_;
  Framebuffer surfaces_fbo_;
  Framebuffer shading_fbo_;
};

}  // namespace dextwin::render
