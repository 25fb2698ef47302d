// common.glsl: constants every dextwin shader shares. Included (no #version of its own).
//
// Texture units, fixed so that each part of the renderer binds its own without asking the others:
//   0 environment radiance (prefiltered mips by roughness)   1 DFG table (split-sum)
//   2 height field (R32F, um)                                 3 height-field slope moments (mips)
//   4-6 the deferred pass's surface buffers (gbuffer.frag)   7 local Ra map (roughness view)
// Units: positions in mm (workpiece frame), heights in um, angles in radians.
#ifndef DEXTWIN_COMMON_GLSL
#define DEXTWIN_COMMON_GLSL

const float kPi = 3.14159265358979;
const float kTwoPi = 6.28318530717959;

#define UNIT_ENVIRONMENT 0
#define UNIT_DFG 1
#define UNIT_HEIGHT 2
#define UNIT_SLOPE_MOMENTS 3
#define UNIT_GBUFFER_POSITION 4
#define UNIT_GBUFFER_NORMAL 5
#define UNIT_GBUFFER_PATCH 6
#define UNIT_RA_MAP 7

#endif
