// Bounded request bodies (see body_limits.h).
#include "body_limits.h"

#include <httplib.h>
#include <zlib.h>

#include <algorithm>
#include <cctype>

#include "connection_cap.h"

namespace tp::server {
namespace {

// The pre-routing check moves Content-Encoding here, so that cpp-httplib reads the body as it
// is on the wire and BoundedBody decodes it under the limit. A client's own header of this name
// is dropped first.
constexpr const char* kEncodingHeader = "X-Tensepose-Body-Encoding";

}  // namespace

struct BoundedBody::Inflater {
  z_stream z{};
  bool ready = false;
  ~Inflater() {
    if (ready) inflateEnd(&z);
  }
};

std::optional<BoundedBody::Encoding> BoundedBody::encoding_of(std::string_view name) {
  std::string lower(name);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (lower.empty() || lower == "identity") return Encoding::kIdentity;
  if (lower == "gzip" || lower == "x-gzip") return Encoding::kGzip;
  if (lower == "deflate") return Encoding::kDeflate;
  return std::nullopt;
}

BoundedBody::BoundedBody(Encoding encoding, std::size_t max_bytes) : max_bytes_(max_bytes) {
  if (encoding == Encoding::kIdentity) return;
  inflater_ = std::make_unique<Inflater>();
  // 15 window bits + 32: the zlib or gzip header is detected (as HTTP clients send either).
  inflater_->ready = inflateInit2(&inflater_->z, 15 + 32) == Z_OK;
  if (!inflater_->ready) failure_ = Failure::kCorrupt;
}

BoundedBody::~BoundedBody() = default;

bool BoundedBody::feed(const char* data, std::size_t size) {
  wire_bytes_ += size;
  if (wire_bytes_ > max_bytes_) failure_ = Failure::kTooLarge;
  if (wire_bytes_ > 2 * max_bytes_) return false;
  if (failure_ != Failure::kNone) return true;
  if (!inflater_) {
    body_.append(data, size);
    return true;
  }
  inflate(data, size);
  if (failure_ != Failure::kNone) body_ = std::string();
  return true;
}

void BoundedBody::inflate(const char* data, std::size_t size) {
  z_stream& z = inflater_->z;
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data));
  z.avail_in = static_cast<uInt>(size);
  char out[16384];
  while (z.avail_in > 0) {
    if (stream_end_) {
      failure_ = Failure::kCorrupt;  // bytes after the end of the compressed stream
      return;
    }
    z.next_out = reinterpret_cast<Bytef*>(out);
    z.avail_out = sizeof out;
    const int rc = ::inflate(&z, Z_NO_FLUSH);
    if (rc != Z_OK && rc != Z_STREAM_END) {
      failure_ = Failure::kCorrupt;
      return;
    }
    const std::size_t produced = sizeof out - z.avail_out;
    if (body_.size() + produced > max_bytes_) {
      failure_ = Failure::kTooLarge;
      return;
    }
    body_.append(out, produced);
    if (rc == Z_STREAM_END) stream_end_ = true;
  }
}

void BoundedBody::finish() {
  if (failure_ == Failure::kNone && inflater_ && !stream_end_ && wire_bytes_ > 0) {
    failure_ = Failure::kCorrupt;  // truncated
  }
}

BodyLimits::BodyLimits(httplib::Server& http, std::size_t max_bytes, BodyErrorWriter on_error)
    : http_(http), max_bytes_(max_bytes), on_error_(std::move(on_error)) {
  auto writer = on_error_;
  http_.set_pre_routing_handler([writer](const httplib::Request& req, httplib::Response& res) {
    using Handled = httplib::Server::HandlerResponse;
    // cpp-httplib's Request is not const where it lives (the connection's loop): rewriting the
    // header here, before the body is read, is how its own gzip decoding is kept out.
    auto& headers = const_cast<httplib::Request&>(req).headers;
    headers.erase(kEncodingHeader);
    std::string encoding;
    for (auto it = headers.begin(); it != headers.end();) {
      std::string name = it->first;
      std::transform(name.begin(), name.end(), name.begin(),
                     [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
      if (name == "content-encoding") {
        encoding += (encoding.empty() ? "" : ",") + it->second;
        it = headers.erase(it);
      } else {
        ++it;
      }
    }
    if (ConnectionCap::shedding()) {
      writer(res, 503, "the server holds --max-http-connections connections: retry later");
      res.set_header("Retry-After", "1");
      res.set_header("Connection", "close");
      return Handled::Handled;
    }
    // PRI (the HTTP/2 preface) has its body read without any route: refuse it here.
    if (req.method == "PRI") {
      writer(res, 405, "method not allowed");
      res.set_header("Connection", "close");
      return Handled::Handled;
    }
    if (!BoundedBody::encoding_of(encoding)) {
      writer(res, 415, "Content-Encoding: gzip, deflate or none");
      res.set_header("Connection", "close");
      return Handled::Handled;
    }
    // Multipart bodies would be parsed by cpp-httplib itself; no route takes them.
    if (req.get_header_value("Content-Type").rfind("multipart/", 0) == 0) {
      writer(res, 415, "multipart bodies are not accepted");
      res.set_header("Connection", "close");
      return Handled::Handled;
    }
    if (!encoding.empty()) headers.emplace(kEncodingHeader, encoding);
    return Handled::Unhandled;
  });
}

namespace {

httplib::Server::HandlerWithContentReader bounded(std::size_t max_bytes, BodyErrorWriter on_error,
                                                  BoundedHandler handler) {
  return [max_bytes, on_error, handler](const httplib::Request& req, httplib::Response& res,
                                        const httplib::ContentReader& reader) {
    const auto encoding = BoundedBody::encoding_of(req.get_header_value(kEncodingHeader));
    BoundedBody body(encoding.value_or(BoundedBody::Encoding::kIdentity), max_bytes);
    const bool complete =
        reader([&body](const char* data, std::size_t size) { return body.feed(data, size); });
    if (complete) body.finish();
    if (!complete || body.failure() != BoundedBody::Failure::kNone) {
      // Not read to its end (too much on the wire, or a broken connection): close it, the rest
      // of the body would be read as the next request.
      if (!complete) res.set_header("Connection", "close");
      int status = body.failure() == BoundedBody::Failure::kCorrupt ? 400 : 413;
      if (body.failure() == BoundedBody::Failure::kNone) status = res.status == 413 ? 413 : 400;
      on_error(res, status,
               status == 413 ? "the request body is too large"
                             : "the request body is truncated or not validly encoded");
      return;
    }
    httplib::Request decoded = req;
    decoded.body = std::move(body.body());
    handler(decoded, res);
  };
}

}  // namespace

void BodyLimits::Post(const std::string& pattern, BoundedHandler handler) {
  http_.Post(pattern, bounded(max_bytes_, on_error_, std::move(handler)));
}
void BodyLimits::Put(const std::string& pattern, BoundedHandler handler) {
  http_.Put(pattern, bounded(max_bytes_, on_error_, std::move(handler)));
}
void BodyLimits::Patch(const std::string& pattern, BoundedHandler handler) {
  http_.Patch(pattern, bounded(max_bytes_, on_error_, std::move(handler)));
}
void BodyLimits::Delete(const std::string& pattern, BoundedHandler handler) {
  http_.Delete(pattern, bounded(max_bytes_, on_error_, std::move(handler)));
}

}  // namespace tp::server
