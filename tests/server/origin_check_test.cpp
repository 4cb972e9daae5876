// The WebSocket Origin allow-list (server/app/src/origin_check.h): pages of the same host pass
// by default, other sites do not, non-browser clients (no Origin) pass, lists match exactly.
#include <gtest/gtest.h>

#include "origin_check.h"

namespace tp::server {
namespace {

TEST(OriginCheck, DefaultAllowsPagesOfTheConnectedHostOnAnyPort) {
  EXPECT_TRUE(origin_allowed("http://localhost:8080", "localhost:8081", ""));
  EXPECT_TRUE(origin_allowed("https://pose.example.org", "pose.example.org:8081", ""));
  EXPECT_TRUE(origin_allowed("http://[::1]:8080", "[::1]:8081", ""));
  EXPECT_FALSE(origin_allowed("https://evil.example", "localhost:8081", ""));
  EXPECT_FALSE(origin_allowed("http://localhost.evil.example:8080", "localhost:8081", ""));
  EXPECT_FALSE(origin_allowed("null", "localhost:8081", ""));
  EXPECT_FALSE(origin_allowed("http://localhost:8080", "", ""));
}

TEST(OriginCheck, ClientsWithoutOriginAreNotBrowsersAndPass) {
  EXPECT_TRUE(origin_allowed("", "localhost:8081", ""));
  EXPECT_TRUE(origin_allowed("", "localhost:8081", "https://only.example"));
}

TEST(OriginCheck, AListMatchesExactOriginsAndStarMatchesAll) {
  const char* list = "https://a.example, http://localhost:8080";
  EXPECT_TRUE(origin_allowed("https://a.example", "x:1", list));
  EXPECT_TRUE(origin_allowed("http://localhost:8080", "x:1", list));
  EXPECT_FALSE(origin_allowed("http://localhost:9090", "localhost:8081", list));
  EXPECT_FALSE(origin_allowed("https://a.example.evil", "x:1", list));
  EXPECT_TRUE(origin_allowed("https://anything.example", "x:1", "*"));
}

}  // namespace
}  // namespace tp::server
