// A minimal HTTP/1.0 responder for the daemon's /healthz and /metrics: GET only, one
// request per connection, answered on the caller's thread (the daemon's main loop), so
// no server threads. Meant for 127.0.0.1 (no TLS, no keep-alive, requests capped at 8 KiB,
// a client gets 2 s to send its request line).
//
// open_http_listener("HOST:PORT"): a listening IPv4 TCP socket (PORT 0: the kernel picks
//   one; see bound_port). InputError naming --listen for a bad address or a port in use.
// answer_http_requests(fd, timeout_ms, handler): waits up to timeout_ms for connections
//   and answers each with handler(path) (path without the query); a request that is not
//   GET gets 405. Returns after the first wait that saw no more connections.
// answer_http_requests(fd, timeout_ms, limits, handler): the same for any method, with the
//   request's body (Content-Length only; no chunked encoding: 411 without a length on a
//   POST or PUT, 413 over limits.max_body_bytes, 431 for a head over limits.max_head_bytes,
//   400 for a body that does not arrive within limits.body_timeout_ms).
// is_loopback_address("HOST:PORT"): whether HOST is in 127.0.0.0/8.
#pragma once

#include <cstddef>
#include <functional>
#include <map>
#include <string>

namespace skelseg {

struct HttpReply {
  int status = 200;  // 200, 404, 503 ...
  std::string content_type = "text/plain; charset=utf-8";
  std::string body;
};

struct HttpRequest {
  std::string method;                         // "GET", "POST", ...
  std::string path;                           // without the query, as sent (not decoded)
  std::string query;                          // after '?', "" when none
  std::map<std::string, std::string> headers;  // names lower-cased
  std::string body;
};

struct HttpLimits {
  size_t max_head_bytes = 16384;    // request line and headers
  size_t max_body_bytes = 1 << 20;  // 1 MiB
  int head_timeout_ms = 2000;
  int body_timeout_ms = 5000;
};

int open_http_listener(const std::string& host_port);
int bound_port(int listen_fd);
void answer_http_requests(int listen_fd, int timeout_ms, const std::function<HttpReply(const std::string& path)>& handler);
void answer_http_requests(int listen_fd, int timeout_ms, const HttpLimits& limits,
                          const std::function<HttpReply(const HttpRequest& request)>& handler);
bool is_loopback_address(const std::string& host_port);
void close_http_listener(int listen_fd);

}  // namespace skelseg
