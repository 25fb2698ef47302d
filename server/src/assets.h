// The files dextwin-server carries in its binary: the browser page served at / and the scene of
// its embedded demo (server/scenes/pocket.json). Internal to dextwin_server.
#pragma once

#include <string_view>

namespace dextwin::server {

std::string_view indexHtml();
std::string_view demoSceneJson();

}  // namespace dextwin::server
