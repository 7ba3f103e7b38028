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
#pragma once

#include <functional>
#include <string>

namespace skelseg {

struct HttpReply {
  int status = 200;  // 200, 404, 503 ...
  std::string content_type = "text/plain; charset=utf-8";
  std::string body;
};

int open_http_listener(const std::string& host_port);
int bound_port(int listen_fd);
void answer_http_requests(int listen_fd, int timeout_ms, const std::function<HttpReply(const std::string& path)>& handler);
void close_http_listener(int listen_fd);

}  // namespace skelseg
