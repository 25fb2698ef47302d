// ServiceError: a refusal as the HTTP and gRPC layers answer it — a status (HTTP's), a short code,
// the message a person can act on and the field at fault. Internal to dextwin_server.
#pragma once

#include <string>

namespace dextwin::server {

struct ServiceError {
  int status = 400;
  std::string code;     // "not_found", "bad_scene", "too_many_sessions", ...
  std::string message;  // names the value at fault
  std::string field;    // "scene.tools[0].ball_end_mill.radius_mm", "id", "" for none
};

}  // namespace dextwin::server
