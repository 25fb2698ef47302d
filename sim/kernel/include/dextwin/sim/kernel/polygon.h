// Simple polygons in the plane: validity, orientation, and splitting into convex parts.
#pragma once

#include "dextwin/sim/core/math.h"

#include <span>
#include <string>
#include <vector>

namespace dextwin::sim {

// The signed area (positive when counter-clockwise), mm^2.
double signedArea(std::span<const Vec2> polygon);

// Empty when `polygon` is a simple polygon (at least 3 vertices, no repeated vertex, no two
// edges crossing or touching except neighbours at their shared vertex, non-zero area); else a
// sentence saying what is wrong, naming the vertex or edge indices.
std::string simplePolygonProblem(std::span<const Vec2> polygon);

// Splits a simple polygon (either winding) into convex counter-clockwise polygons whose union is
// the polygon: ear-clipping triangulation, then Hertel–Mehlhorn removal of every diagonal whose
// removal keeps both sides convex (at most four times the minimum number of parts).
std::vector<std::vector<Vec2>> convexDecomposition(std::span<const Vec2> polygon);

}  // namespace dextwin::sim
