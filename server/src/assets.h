// The files dextwin-server carries in its binary: the browser monitor (client/web and the npm
// packages it uses, served at / and below it) and the scene of its embedded demo
// (server/scenes/pocket.json). Internal to dextwin_server.
#pragma once

#include <span>
#include <string_view>

namespace dextwin::server {

struct WebAsset {
  std::string_view path;  // the URL path it is served at: "/", "/monitor.js", "/vendor/..."
  std::string_view content_type;
  std::string_view body;
};

std::span<const WebAsset> webAssets();
// The asset served at `path` ("/index.html" is "/"), or null.
const WebAsset* findWebAsset(std::string_view path);
std::string_view demoSceneJson();

}  // namespace dextwin::server
