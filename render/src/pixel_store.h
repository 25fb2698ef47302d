// pixel_store: the GL state of a read-back (PackState) or an upload from client memory
// (UnpackState), set for the transfer and put back as it was found when the guard goes (RAII).
// Needs the context current.
//
// PackState: `read_framebuffer` bound to GL_READ_FRAMEBUFFER, `pack_buffer` (0: none, the read
// goes to client memory) to GL_PIXEL_PACK_BUFFER, rows packed tightly (alignment 1, no row
// length, no skips).
// UnpackState: no pixel unpack buffer (the data is in client memory), rows 4-byte aligned
// (every upload here is of floats), no row length, no skips.
#pragma once

#include "gl.h"

namespace dextwin::render {

class PackState {
 public:
  PackState(GLuint read_framebuffer, GLuint pack_buffer)
      : read_(integer(GL_READ_FRAMEBUFFER_BINDING)),
        pack_(integer(GL_PIXEL_PACK_BUFFER_BINDING)),
        alignment_(integer(GL_PACK_ALIGNMENT)),
        row_length_(integer(GL_PACK_ROW_LENGTH)),
        skip_rows_(integer(GL_PACK_SKIP_ROWS)),
        skip_pixels_(integer(GL_PACK_SKIP_PIXELS)) {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, read_framebuffer);
    glBindBuffer(GL_PIXEL_PACK_BUFFER, pack_buffer);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glPixelStorei(GL_PACK_ROW_LENGTH, 0);
    glPixelStorei(GL_PACK_SKIP_ROWS, 0);
    glPixelStorei(GL_PACK_SKIP_PIXELS, 0);
  }
  ~PackState() {
    glPixelStorei(GL_PACK_SKIP_PIXELS, skip_pixels_);
    glPixelStorei(GL_PACK_SKIP_ROWS, skip_rows_);
    glPixelStorei(GL_PACK_ROW_LENGTH, row_length_);
    glPixelStorei(GL_PACK_ALIGNMENT, alignment_);
    glBindBuffer(GL_PIXEL_PACK_BUFFER, static_cast<GLuint>(pack_));
    glBindFramebuffer(GL_READ_FRAMEBUFFER, static_cast<GLuint>(read_));
  }
  PackState(const PackState&) = delete;
  PackState& operator=(const PackState&) = delete;

 private:
  static GLint integer(GLenum name) {
    GLint value = 0;
    glGetIntegerv(name, &value);
    return value;
  }

  GLint read_, pack_, alignment_, row_length_, skip_rows_, skip_pixels_;
};

class UnpackState {
 public:
  UnpackState()
      : buffer_(integer(GL_PIXEL_UNPACK_BUFFER_BINDING)),
        alignment_(integer(GL_UNPACK_ALIGNMENT)),
        row_length_(integer(GL_UNPACK_ROW_LENGTH)),
        skip_rows_(integer(GL_UNPACK_SKIP_ROWS)),
        skip_pixels_(integer(GL_UNPACK_SKIP_PIXELS)) {
    glBindBuffer(GL_PIXEL_UNPACK_BUFFER, 0);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
    glPixelStorei(GL_UNPACK_SKIP_ROWS, 0);
    glPixelStorei(GL_UNPACK_SKIP_PIXELS, 0);
  }
  ~UnpackState() {
    glPixelStorei(GL_UNPACK_SKIP_PIXELS, skip_pixels_);
    glPixelStorei(GL_UNPACK_SKIP_ROWS, skip_rows_);
    glPixelStorei(GL_UNPACK_ROW_LENGTH, row_length_);
    glPixelStorei(GL_UNPACK_ALIGNMENT, alignment_);
    glBindBuffer(GL_PIXEL_UNPACK_BUFFER, static_cast<GLuint>(buffer_));
  }
  UnpackState(const UnpackState&) = delete;
  UnpackState& operator=(const UnpackState&) = delete;

 private:
  static GLint integer(GLenum name) {
    GLint value = 0;
    glGetIntegerv(name, &value);
    return value;
  }

  GLint buffer_, alignment_, row_length_, skip_rows_, skip_pixels_;
};

}  // namespace dextwin::render
