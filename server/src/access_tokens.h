// AccessTokens: who may do what with --token-file. Two kinds of token: `control` (ingest, create
// and delete sessions, set parameters; it may view too) and `view` (read-only: viewers, snapshots,
// figures, session lists, metrics). Without a token file everything is open (the server binds
// 127.0.0.1 unless told otherwise). Tokens are compared in constant time. Internal to
// dextwin_server.
//
// The file: one token per line as `control TOKEN` or `view TOKEN`; blank lines and lines starting
// with '#' are skipped. A token is 16 to 256 printable ASCII characters without spaces.
#pragma once

#include "service_error.h"

#include "dextwin/sim/core/error.h"

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace dextwin::server {

enum class Access { View, Control };

class AccessTokens {
 public:
  AccessTokens() = default;  // open: every request allowed
  // Errors name the file and the line.
  static sim::Result<AccessTokens> load(const std::string& path);
  static sim::Result<AccessTokens> parse(std::string_view text, const std::string& source);

  bool open() const { return tokens_.empty(); }
  // Whether `presented` (empty: none) allows `need`; the refusal (401: missing or unknown, 403:
  // a view token where control is needed) otherwise. The comparison does not stop at the first
  // differing byte nor at the first matching token.
  std::optional<ServiceError> check(std::string_view presented, Access need) const;

  // The token of an HTTP request: "Authorization: Bearer TOKEN", else the `token` query
  // parameter (a browser cannot set headers on a WebSocket).
  static std::string_view fromHeader(std::string_view authorization);

 private:
  struct Token {
    std::string value;
    Access access = Access::View;
  };
  std::vector<Token> tokens_;
};

// Equal in time that depends on the lengths only.
bool constantTimeEqual(std::string_view a, std::string_view b);

}  // namespace dextwin::server
