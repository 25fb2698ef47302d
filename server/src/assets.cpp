#include "assets.h"

#include <algorithm>

namespace dextwin::server {

const WebAsset* findWebAsset(std::string_view path) {
  if (path == "/index.html") path = "/";
  const std::span<const WebAsset> assets = webAssets();
  const auto it =
      std::find_if(assets.begin(), assets.end(), [&](const WebAsset& a) { return a.path == path; });
  return it == assets.end() ? nullptr : &*it;
}

}  // namespace dextwin::server
