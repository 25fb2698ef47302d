// gl.h: the one include for OpenGL in dextwin: the core-profile declarations with prototypes.
//
// An internal header of dextwin_render (render/src/): render's public headers include no GL, so
// code outside render never sees it, and tests that call GL link dextwin_render_internals.
// No loader: glvnd's libOpenGL exports every core entry point and dispatches it to the context
// current on the calling thread (link OpenGL::OpenGL). GL_GLEXT_PROTOTYPES is defined here, before
// glcorearb.h, so that it declares the entry points. Never include <GL/gl.h> beside it:
// glcorearb.h replaces it.
#pragma once

#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES 1
#endif
#include <GL/glcorearb.h>
