// Access tokens: the file's lines parse or are refused by line; control tokens allow everything,
// view tokens only reading; a missing or unknown token is 401, a view token where control is
// needed 403; equality is exact (lengths, every byte).
#include "access_tokens.h"

#include <gtest/gtest.h>

namespace dextwin::server {
namespace {

constexpr const char* kFile =
    "# dextwin tokens\n"
    "control c0ntrol-token-0123456789\n"
    "\n"
    "view    view-token-abcdefghijkl\r\n";

TEST(AccessTokens, ControlMayDoEverythingViewOnlyRead) {
  auto tokens = AccessTokens::parse(kFile, "tokens.txt");
  ASSERT_TRUE(tokens) << tokens.error().message;
  EXPECT_FALSE(tokens->open());
  EXPECT_FALSE(tokens->check("c0ntrol-token-0123456789", Access::Control));
  EXPECT_FALSE(tokens->check("c0ntrol-token-0123456789", Access::View));
  EXPECT_FALSE(tokens->check("view-token-abcdefghijkl", Access::View));
  const auto forbidden = tokens->check("view-token-abcdefghijkl", Access::Control);
  ASSERT_TRUE(forbidden);
  EXPECT_EQ(forbidden->status, 403);
  const auto missing = tokens->check("", Access::View);
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->status, 401);
  EXPECT_NE(missing->message.find("Bearer"), std::string::npos);
  for (const char* wrong : {"view-token-abcdefghijk", "view-token-abcdefghijklm",
                            "View-token-abcdefghijkl", "c0ntrol-token-012345678X"}) {
    const auto refused = tokens->check(wrong, Access::View);
    ASSERT_TRUE(refused) << wrong;
    EXPECT_EQ(refused->status, 401) << wrong;
  }
}

TEST(AccessTokens, WithoutAFileEverythingIsOpen) {
  const AccessTokens open;
  EXPECT_TRUE(open.open());
  EXPECT_FALSE(open.check("", Access::Control));
}

TEST(AccessTokens, BadLinesAreRefusedByLine) {
  const auto error = [](const char* text) {
    auto t = AccessTokens::parse(text, "t.txt");
    return t ? std::string() : t.error().message;
  };
  EXPECT_EQ(error("admin c0ntrol-token-0123456789\n").rfind("t.txt:1: \"admin\"", 0), 0u);
  EXPECT_NE(error("# x\nview short\n").find("t.txt:2: a token of 5 characters"), std::string::npos);
  EXPECT_NE(error("view view-token-abcdefghijkl extra\n").find("t.txt:1:"), std::string::npos);
  EXPECT_NE(error("# nothing\n").find("no token"), std::string::npos);
  EXPECT_NE(AccessTokens::load("/nonexistent/tokens").error().message.find("cannot open"),
            std::string::npos);
}

TEST(AccessTokens, BearerHeaderAndConstantTimeEquality) {
  EXPECT_EQ(AccessTokens::fromHeader("Bearer abc "), "abc");
  EXPECT_EQ(AccessTokens::fromHeader("Basic abc"), "");
  EXPECT_TRUE(constantTimeEqual("abc", "abc"));
  EXPECT_FALSE(constantTimeEqual("abc", "abd"));
  EXPECT_FALSE(constantTimeEqual("abc", "abcd"));
  EXPECT_FALSE(constantTimeEqual(std::string_view("abc\0", 4), "abc"));
  EXPECT_TRUE(constantTimeEqual("", ""));
}

}  // namespace
}  // namespace dextwin::server
