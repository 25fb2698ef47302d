// The text of a file, and a standard scene (server/scenes/NAME.json, found through
// DEXTWIN_SCENES_DIR) as JSON with its lattice resolution set: what tests and benchmarks hand
// the CLI and the server.
#pragma once

#include <boost/json/parse.hpp>
#include <boost/json/serialize.hpp>

#include <fstream>
#include <sstream>
#include <string>

namespace dextwin::test {

inline std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

#ifdef DEXTWIN_SCENES_DIR
inline std::string standardSceneJson(const std::string& name, double resolution_mm) {
  boost::json::value v =
      boost::json::parse(readFile(std::string(DEXTWIN_SCENES_DIR) + "/" + name + ".json"));
  v.as_object()["settings"].as_object()["resolutionMm"] = resolution_mm;
  return boost::json::serialize(v);
}
#endif

}  // namespace dextwin::test
