// gl.h: the one include for OpenGL in dextwin: the core-profile declarations with prototypes.
//
// No loader: glvnd's libOpenGL exports every core entry point and dispatches it to the context
// current on the calling thread (link OpenGL::OpenGL). dextwin_render's targets get
// GL_GLEXT_PROTOTYPES as a compile definition; the define here covers a file that includes this
// header without it. Never include <GL/gl.h> beside it: glcorearb.h replaces it.
#pragma once

#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES 1
#endif
#include <GL/glcorearb.h>
