// Mesh export: binary STL (triangles with facet normals) and binary little-endian PLY (shared
// vertices with normals, and the tag of every face as `uint tag`).
#pragma once

#include "dextwin/sim/core/error.h"
#include "dextwin/sim/surface/triangle_mesh.h"

#include <ostream>
#include <string>

namespace dextwin::sim {

enum class MeshFormat { Stl, Ply };

// The format a path's extension names (.stl or .ply, any case), or an error naming the path.
Result<MeshFormat> meshFormatOf(const std::string& path);

void writeStl(const TriangleMesh& mesh, std::ostream& out);
void writePly(const TriangleMesh& mesh, std::ostream& out);

// Writes the mesh to `path` in the format its extension names; a PLY's vertices split at sharp
// edges first (sharp_edges.h), so that its normals are each side's.
Result<MeshFormat> writeMeshFile(const TriangleMesh& mesh, const std::string& path);

}  // namespace dextwin::sim
