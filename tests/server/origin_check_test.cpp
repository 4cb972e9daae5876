// The WebSocket Origin allow-list (server/app/src/origin_check.h): by default only the UI's own
// origin passes (scheme, host and port: the HTTP port of the connected host, or the reverse
// proxy's origin), other sites and other ports or schemes of the same host do not; non-browser
// clients (no Origin) pass; lists match exactly.
#include <gtest/gtest.h>

#include "origin_check.h"

namespace tp::server {
namespace {

TEST(OriginCheck, DefaultAllowsOnlyTheUiOriginOfTheConnectedHost) {
  const std::string local = ui_origin("localhost:8081", 8080, "");
  EXPECT_EQ(local, "http://localhost:8080");
  EXPECT_TRUE(origin_allowed("http://localhost:8080", local, ""));
  EXPECT_TRUE(origin_allowed("http://LOCALHOST:8080", local, ""));
  EXPECT_TRUE(origin_allowed("http://[::1]:8080", ui_origin("[::1]:8081", 8080, ""), ""));
  EXPECT_FALSE(origin_allowed("https://evil.example", local, ""));
  EXPECT_FALSE(origin_allowed("http://localhost.evil.example:8080", local, ""));
  EXPECT_FALSE(origin_allowed("null", local, ""));
  EXPECT_FALSE(origin_allowed("http://localhost:8080", ui_origin("", 8080, ""), ""));
}

TEST(OriginCheck, DefaultComparesSchemeAndPort) {
  const std::string local = ui_origin("localhost:8081", 8080, "");
  // Another page on the same host (another port: another origin, maybe another user's app).
  EXPECT_FALSE(origin_allowed("http://localhost:3000", local, ""));
  EXPECT_FALSE(origin_allowed("http://localhost", local, ""));
  EXPECT_FALSE(origin_allowed("https://localhost:8080", local, ""));
  EXPECT_FALSE(origin_allowed("ftp://localhost:8080", local, ""));
  // Default ports are left out of a browser's Origin.
  EXPECT_TRUE(origin_allowed("http://pose.example", ui_origin("pose.example:8081", 80, ""), ""));
  EXPECT_FALSE(origin_allowed("http://pose.example:8080", ui_origin("pose.example", 80, ""), ""));
}

TEST(OriginCheck, BehindAProxyThePublicStreamUrlGivesTheOrigin) {
  const std::string proxied = ui_origin("backend:8081", 8080, "wss://Pose.Example.org/tp");
  EXPECT_EQ(proxied, "https://pose.example.org");
  EXPECT_TRUE(origin_allowed("https://pose.example.org", proxied, ""));
  EXPECT_TRUE(origin_allowed("https://pose.example.org:443", proxied, ""));
  EXPECT_FALSE(origin_allowed("http://pose.example.org", proxied, ""));
  EXPECT_FALSE(origin_allowed("https://pose.example.org:8443", proxied, ""));
  EXPECT_EQ(ui_origin("x", 1, "ws://localhost:8080"), "http://localhost:8080");
}

TEST(OriginCheck, ClientsWithoutOriginAreNotBrowsersAndPass) {
  EXPECT_TRUE(origin_allowed("", "http://localhost:8080", ""));
  EXPECT_TRUE(origin_allowed("", "http://localhost:8080", "https://only.example"));
}

TEST(OriginCheck, AListMatchesExactOriginsAndStarMatchesAll) {
  const char* list = "https://a.example, http://localhost:8080";
  EXPECT_TRUE(origin_allowed("https://a.example", "", list));
  EXPECT_TRUE(origin_allowed("http://localhost:8080", "", list));
  EXPECT_FALSE(origin_allowed("http://localhost:9090", "http://localhost:9090", list));
  EXPECT_FALSE(origin_allowed("https://a.example.evil", "", list));
  EXPECT_TRUE(origin_allowed("https://anything.example", "", "*"));
}

}  // namespace
}  // namespace tp::server
