// A small HTTP client of the JSON API for the integration tests, and helpers shared by them.
#pragma once

#include <gtest/gtest.h>
#include <httplib.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "tensepose/protocol/error.h"

namespace tp::test {

using nlohmann::json;

struct Created {
  std::string id, token, stream;
  json body;
};

class Api {
 public:
  explicit Api(int port) : client_("127.0.0.1", port) {
    client_.set_read_timeout(60, 0);
    client_.set_connection_timeout(5, 0);
  }

  httplib::Result call(const std::string& method, const std::string& path,
                       const std::string& token = "", const std::string& body = "",
                       const std::string& type = "application/json",
                       httplib::Headers headers = {}) {
    if (!token.empty()) headers.emplace("Authorization", "Bearer " + token);
    if (method == "GET") return client_.Get(path, headers);
    if (method == "DELETE") return client_.Delete(path, headers);
    if (method == "POST") return client_.Post(path, headers, body, type);
    return client_.Put(path, headers, body, type);
  }

  Created create_sample(const std::string& name = "bar") {
    auto res = call("POST", "/api/v1/sessions", "", json{{"sample", name}}.dump());
    EXPECT_TRUE(res);
    EXPECT_EQ(res->status, 201) << res->body;
    json body = json::parse(res->body);
    return {body["id"], body["token"], body["stream"], body};
  }

 private:
  httplib::Client client_;
};

// The value of an unlabelled series of GET /metrics; -1 when it is not there.
inline double metric(Api& api, const std::string& name) {
  const std::string text = api.call("GET", "/api/v1/metrics")->body;
  const std::size_t at = text.find("\n" + name + " ");
  return at == std::string::npos ? -1.0 : std::stod(text.substr(at + name.size() + 2));
}

inline void expect_error(const httplib::Result& res, int status, const std::string& code,
                         const std::string& path = "*") {
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, status) << res->body;
  auto error = protocol::error_from_json(json::parse(res->body, nullptr, false));
  ASSERT_TRUE(error.has_value()) << res->body;
  EXPECT_EQ(protocol::to_string(error->code), code) << res->body;
  if (path != "*") {
    EXPECT_EQ(error->path, path) << res->body;
  }
}

inline std::string cube_obj() {
  std::ostringstream obj;
  for (int i = 0; i < 8; ++i)
    obj << "v " << (i & 1) << " " << ((i >> 1) & 1) << " " << ((i >> 2) & 1) << "\n";
  const int faces[12][3] = {{1, 3, 2}, {2, 3, 4}, {5, 6, 8}, {5, 8, 7}, {1, 2, 6}, {1, 6, 5},
                            {3, 7, 8}, {3, 8, 4}, {1, 5, 7}, {1, 7, 3}, {2, 4, 8}, {2, 8, 6}};
  for (const auto& f : faces) obj << "f " << f[0] << " " << f[1] << " " << f[2] << "\n";
  return obj.str();
}

inline std::string stream_target(const Created& s) {
  return "/api/v1/sessions/" + s.id + "/stream?token=" + s.token;
}

// The bar sample's joint ids, read from the server (the preset names them).
inline std::vector<std::string> joint_ids(Api& api, const Created& s) {
  auto res = api.call("GET", "/api/v1/sessions/" + s.id + "/skeleton", s.token);
  std::vector<std::string> ids;
  const json skeleton = json::parse(res->body);
  for (const auto& j : skeleton["joints"]) ids.push_back(j["id"]);
  return ids;
}

inline json pose_for(const std::vector<std::string>& ids, double angle) {
  return {{"joints",
           {{{"id", ids.front()}, {"fixed", true}},
            {{"id", ids.back()},
             {"fixed", true},
             {"rotation", {0, 0, std::sin(angle / 2), std::cos(angle / 2)}}}}}};
}

}  // namespace tp::test
