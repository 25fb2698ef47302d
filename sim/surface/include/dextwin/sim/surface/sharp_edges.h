// Sharp-edge splitting: the mesh with a vertex copied wherever the faces around it meet at a
// crease sharper than an angle, each copy carrying the normal of its own side's faces — what
// another tool needs to shade a machined rim as two faces meeting, not as one rounded one (a
// welded vertex's normal there is the average of both sides, about 45 degrees off each at a
// right-angled rim).
#pragma once

#include "dextwin/sim/surface/triangle_mesh.h"

namespace dextwin::sim {

// Faces whose normals differ by more than this meet at a sharp edge (Blender's auto-smooth
// default; a right-angled rim is 90, neighbouring faces of a lattice-resolution cylinder of 20
// cells around a few).
inline constexpr double kSharpEdgeDeg = 30.0;

// Around each vertex, the triangles that use it fall into fans: neighbours across an edge through
// the vertex join one fan when their normals differ by at most `crease_deg` (a triangle without
// area joins its neighbours). A vertex with one fan keeps its index and normal; one with more
// keeps its index for the first and gets a new vertex (appended, in vertex order) for each other
// fan, every copy with its fan's area-weighted face normal. Triangles, their order and tags
// stay. A mesh without vertex normals comes back as it is.
TriangleMesh splitSharpEdges(const TriangleMesh& mesh, double crease_deg = kSharpEdgeDeg);

}  // namespace dextwin::sim
