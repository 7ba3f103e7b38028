// A minimal HTTP/1.0 client for the tests and benchmarks of the project's HTTP listener
// (skelsegd's /healthz and /metrics, skelseg annotate's API): one request per connection
// to 127.0.0.1:PORT, the reply read to the end.
//
// http_send(port, raw): the bytes as they are (for malformed requests); the write side is
//   shut after them, so a server waiting for more sees the end.
// http_request(port, method, path, body): a well-formed request; a POST carries
//   Content-Type: application/json and its Content-Length.
// Status 0 when nothing answered.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <string>

namespace skelseg::testing {

struct HttpAnswer {
  int status = 0;
  std::string content_type, body;
};

inline HttpAnswer http_send(int port, const std::string& raw) {
  HttpAnswer a;
  int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  ::inet_pton(AF_INET, "127.0.0.1", &addr.sin_addr);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return a;
  }
  ::send(fd, raw.data(), raw.size(), MSG_NOSIGNAL);
  ::shutdown(fd, SHUT_WR);
  std::string reply;
  char buf[65536];
  ssize_t n;
  while ((n = ::recv(fd, buf, sizeof buf, 0)) > 0) reply.append(buf, size_t(n));
  ::close(fd);
  if (reply.rfind("HTTP/1.", 0) == 0) a.status = std::stoi(reply.substr(9, 3));
  const size_t type = reply.find("Content-Type: ");
  if (type != std::string::npos) a.content_type = reply.substr(type + 14, reply.find("\r\n", type) - type - 14);
  const size_t body = reply.find("\r\n\r\n");
  if (body != std::string::npos) a.body = reply.substr(body + 4);
  return a;
}

inline HttpAnswer http_request(int port, const std::string& method, const std::string& path,
                               const std::string& body = "") {
  std::string raw = method + " " + path + " HTTP/1.0\r\nHost: 127.0.0.1\r\n";
  if (method == "POST") raw += "Content-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) + "\r\n";
  return http_send(port, raw + "\r\n" + body);
}

}  // namespace skelseg::testing
