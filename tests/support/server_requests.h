// What an integration test asks a running dextwin-server: a request whose failure to reach the
// server fails the test (the reply is then empty, status 0), and a reply's body as JSON (a body
// that is not JSON fails the test).
#pragma once

#include "server_client.h"

#include <gtest/gtest.h>
#include <boost/json/parse.hpp>

#include <chrono>
#include <string>

namespace dextwin::test {

inline cli::HttpReply request(const cli::ServerUrl& url, const std::string& method,
                              const std::string& target, const std::string& body = "") {
  auto r = cli::httpRequest(url, method, target, body, std::chrono::seconds(30));
  EXPECT_TRUE(r.ok()) << method << " " << target << ": " << r.error.message;
  return r.ok() ? *r.value : cli::HttpReply{};
}

inline boost::json::value json(const cli::HttpReply& r) {
  boost::system::error_code ec;
  boost::json::value v = boost::json::parse(r.body, ec);
  EXPECT_FALSE(ec) << r.body;
  return v;
}

}  // namespace dextwin::test
