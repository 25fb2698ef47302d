#include "access_tokens.h"

#include <algorithm>
#include <fstream>
#include <sstream>

namespace dextwin::server {

bool constantTimeEqual(std::string_view a, std::string_view b) {
  const std::size_t n = std::max(a.size(), b.size());
  unsigned diff = a.size() == b.size() ? 0u : 1u;
  for (std::size_t i = 0; i < n; ++i) {
    const auto x = static_cast<unsigned char>(i < a.size() ? a[i] : 0);
    const auto y = static_cast<unsigned char>(i < b.size() ? b[i] : 0);
    diff |= static_cast<unsigned>(x ^ y);
  }
  return diff == 0;
}

sim::Result<AccessTokens> AccessTokens::parse(std::string_view text, const std::string& source) {
  AccessTokens out;
  std::istringstream in{std::string(text)};
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream words(line);
    std::string kind, token, extra;
    words >> kind >> token >> extra;
    const std::string where = source + ":" + std::to_string(number) + ": ";
    if (kind != "control" && kind != "view") {
      return sim::Error{where + "\"" + kind + "\" is not control or view"};
    }
    if (token.size() < 16 || token.size() > 256) {
      return sim::Error{where + "a token of " + std::to_string(token.size()) +
                        " characters; 16 to 256 are allowed"};
    }
    for (const char c : token) {
      if (c < 0x21 || c > 0x7e) return sim::Error{where + "a token must be printable ASCII"};
    }
    if (!extra.empty()) return sim::Error{where + "more than `KIND TOKEN` on the line"};
    out.tokens_.push_back({token, kind == "control" ? Access::Control : Access::View});
  }
  if (out.tokens_.empty())
    return sim::Error{source + ": no token (lines `control TOKEN`, `view TOKEN`)"};
  return out;
}

sim::Result<AccessTokens> AccessTokens::load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return sim::Error{"--token-file " + path + ": cannot open"};
  std::ostringstream text;
  text << in.rdbuf();
  return parse(text.str(), "--token-file " + path);
}

std::optional<ServiceError> AccessTokens::check(std::string_view presented, Access need) const {
  if (open()) return std::nullopt;
  if (presented.empty()) {
    return ServiceError{401, "unauthorized",
                        "a token is required: Authorization: Bearer TOKEN (or ?token=TOKEN)", ""};
  }
  bool known = false, control = false;
  for (const Token& t : tokens_) {  // every token compared: the time tells nothing
    const bool equal = constantTimeEqual(presented, t.value);
    known |= equal;
    control |= equal && t.access == Access::Control;
  }
  if (!known) return ServiceError{401, "unauthorized", "the token is not valid", ""};
  if (need == Access::Control && !control) {
    return ServiceError{403, "forbidden", "a view token is read-only; this needs a control token",
                        ""};
  }
  return std::nullopt;
}

std::string_view AccessTokens::fromHeader(std::string_view authorization) {
  constexpr std::string_view kBearer = "Bearer ";
  if (!authorization.starts_with(kBearer)) return {};
  std::string_view token = authorization.substr(kBearer.size());
  while (!token.empty() && token.front() == ' ') token.remove_prefix(1);
  while (!token.empty() && token.back() == ' ') token.remove_suffix(1);
  return token;
}

}  // namespace dextwin::server
