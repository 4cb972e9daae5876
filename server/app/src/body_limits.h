// Request bodies bounded before any handler runs. cpp-httplib 0.11 checks --max-body-bytes only
// against Content-Length: a chunked body, or a gzip body that inflates 200-fold, is read whole
// into memory first. BoundedBody reads a body as it arrives and stops at the limit, counting
// both the bytes on the wire and the bytes after Content-Encoding (gzip or deflate, decoded
// here with zlib). install_body_limits() routes every request that can carry a body
// (POST, PUT, PATCH, DELETE) through it; bodies past the limit get 413 `payload_too_large`.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

namespace httplib {
class Server;
struct Request;
struct Response;
}  // namespace httplib

namespace tp::server {

class BoundedBody {
 public:
  enum class Encoding { kIdentity, kGzip, kDeflate };
  enum class Failure { kNone, kTooLarge, kCorrupt };

  // nullopt for an encoding this server does not decode (answered 415).
  static std::optional<Encoding> encoding_of(std::string_view content_encoding);

  BoundedBody(Encoding encoding, std::size_t max_bytes);
  ~BoundedBody();
  BoundedBody(const BoundedBody&) = delete;
  BoundedBody& operator=(const BoundedBody&) = delete;

  // Takes the next bytes from the wire. After a failure the bytes are only counted, so that a
  // client can be read to the end of its body and get its 413; returns false once the wire
  // bytes pass twice the limit (a chunked body without end: the connection is closed).
  bool feed(const char* data, std::size_t size);
  // End of the body: a compressed body must be complete.
  void finish();
  Failure failure() const { return failure_; }
  std::string& body() { return body_; }

 private:
  void inflate(const char* data, std::size_t size);

  struct Inflater;
  std::unique_ptr<Inflater> inflater_;
  std::size_t max_bytes_;
  std::size_t wire_bytes_ = 0;
  Failure failure_ = Failure::kNone;
  bool stream_end_ = false;
  std::string body_;
};

// A route handler that sees the bounded, decoded body in `req.body`.
using BoundedHandler = std::function<void(const httplib::Request&, httplib::Response&)>;
// Called for a refused body (413, 400 for a corrupt encoding, 415 for an unknown one) to
// write the error response.
using BodyErrorWriter = std::function<void(httplib::Response&, int status, const char* message)>;

// Registers the pre-routing check (encodings, methods cpp-httplib would read a body for
// without a route) and returns the wrapper that turns a BoundedHandler into a cpp-httplib
// content-reader handler.
class BodyLimits {
 public:
  BodyLimits(httplib::Server& http, std::size_t max_bytes, BodyErrorWriter on_error);
  void Post(const std::string& pattern, BoundedHandler handler);
  void Put(const std::string& pattern, BoundedHandler handler);
  void Patch(const std::string& pattern, BoundedHandler handler);
  void Delete(const std::string& pattern, BoundedHandler handler);

 private:
  httplib::Server& http_;
  std::size_t max_bytes_;
  BodyErrorWriter on_error_;
};

}  // namespace tp::server
