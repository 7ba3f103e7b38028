#include "skelseg/service/http_listener.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstring>

#include "skelseg/core/error.h"

namespace skelseg {

namespace {
const char* reason(int status) {
  switch (status) {
    case 200: return "OK";
    case 202: return "Accepted";
    case 400: return "Bad Request";
    case 403: return "Forbidden";
    case 404: return "Not Found";
    case 405: return "Method Not Allowed";
    case 409: return "Conflict";
    case 411: return "Length Required";
    case 413: return "Payload Too Large";
    case 415: return "Unsupported Media Type";
    case 431: return "Request Header Fields Too Large";
    case 500: return "Internal Server Error";
    case 503: return "Service Unavailable";
    default: return "Error";
  }
}

void send_all(int fd, const std::string& bytes) {
  size_t done = 0;
  while (done < bytes.size()) {
    ssize_t n = ::send(fd, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;  // the client went away: nothing to do
    done += static_cast<size_t>(n);
  }
}

void send_reply(int client, const HttpReply& reply) {
  send_all(client, "HTTP/1.0 " + std::to_string(reply.status) + " " + reason(reply.status) +
                       "\r\nContent-Type: " + reply.content_type + "\r\nContent-Length: " +
                       std::to_string(reply.body.size()) +
                       "\r\nCache-Control: no-store\r\nX-Content-Type-Options: nosniff\r\nConnection: close\r\n\r\n" +
                       reply.body);
}

HttpReply text_reply(int status, const std::string& text) { return {status, "text/plain; charset=utf-8", text + "\n"}; }

// Reads the head (up to a blank line) and then Content-Length bytes of body.
void answer_one_request(int client, const HttpLimits& limits,
                        const std::function<HttpReply(const HttpRequest&)>& handler) {
  std::string data;
  const auto head_deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(limits.head_timeout_ms);
  char buf[4096];
  size_t head_end = std::string::npos;
  auto receive = [&](std::chrono::steady_clock::time_point deadline) {
    const int left = int(std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()).count());
    if (left <= 0) return false;
    pollfd p{client, POLLIN, 0};
    if (::poll(&p, 1, left) <= 0) return false;
    ssize_t n = ::recv(client, buf, sizeof buf, 0);
    if (n < 0 && errno == EINTR) return true;
    if (n <= 0) return false;
    data.append(buf, static_cast<size_t>(n));
    return true;
  };
  while ((head_end = data.find("\r\n\r\n")) == std::string::npos) {
    if (data.size() > limits.max_head_bytes) return send_reply(client, text_reply(431, "request head too large"));
    if (!receive(head_deadline)) return send_reply(client, text_reply(400, "incomplete request head"));
  }
  if (head_end > limits.max_head_bytes) return send_reply(client, text_reply(431, "request head too large"));
  HttpRequest request;
  const std::string head = data.substr(0, head_end);
  const size_t line_end = head.find("\r\n");
  const std::string line = head.substr(0, line_end);
  const size_t sp1 = line.find(' '), sp2 = sp1 == std::string::npos ? sp1 : line.find(' ', sp1 + 1);
  if (sp1 == std::string::npos || sp2 == std::string::npos || line.compare(sp2 + 1, 5, "HTTP/") != 0)
    return send_reply(client, text_reply(400, "bad request line"));
  request.method = line.substr(0, sp1);
  const std::string target = line.substr(sp1 + 1, sp2 - sp1 - 1);
  const size_t q = target.find('?');
  request.path = target.substr(0, q);
  request.query = q == std::string::npos ? "" : target.substr(q + 1);
  for (size_t at = line_end == std::string::npos ? head.size() : line_end + 2; at < head.size();) {
    size_t end = head.find("\r\n", at);
    if (end == std::string::npos) end = head.size();
    const std::string field = head.substr(at, end - at);
    at = end + 2;
    const size_t colon = field.find(':');
    if (colon == std::string::npos || colon == 0) return send_reply(client, text_reply(400, "bad header line"));
    std::string name = field.substr(0, colon);
    for (char& c : name) c = char(std::tolower(static_cast<unsigned char>(c)));
    std::string value = field.substr(colon + 1);
    value.erase(0, value.find_first_not_of(" \t"));
    value.erase(value.find_last_not_of(" \t") + 1);
    request.headers[name] = value;
  }
  if (request.headers.count("transfer-encoding"))
    return send_reply(client, text_reply(411, "chunked bodies are not accepted: send Content-Length"));
  size_t length = 0;
  if (auto it = request.headers.find("content-length"); it != request.headers.end()) {
    const std::string& v = it->second;
    if (v.empty() || v.size() > 12 || v.find_first_not_of("0123456789") != std::string::npos)
      return send_reply(client, text_reply(400, "bad Content-Length"));
    length = size_t(std::stoull(v));
  } else if (request.method == "POST" || request.method == "PUT") {
    return send_reply(client, text_reply(411, "a body needs Content-Length"));
  }
  if (length > limits.max_body_bytes)
    return send_reply(client, text_reply(413, "request body of " + std::to_string(length) + " bytes; at most " +
                                                  std::to_string(limits.max_body_bytes) + " accepted"));
  const auto body_deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(limits.body_timeout_ms);
  while (data.size() < head_end + 4 + length)
    if (!receive(body_deadline)) return send_reply(client, text_reply(400, "incomplete request body"));
  request.body = data.substr(head_end + 4, length);
  HttpReply reply;
  try {
    reply = handler(request);
  } catch (const std::exception& e) {
    reply = text_reply(500, std::string("internal error: ") + e.what());
  }
  send_reply(client, reply);
}

}  // namespace

int open_http_listener(const std::string& host_port) {
  const size_t colon = host_port.rfind(':');
  if (colon == std::string::npos) throw InputError("--listen", "", "expected HOST:PORT, got \"" + host_port + "\"");
  const std::string host = host_port.substr(0, colon), port_text = host_port.substr(colon + 1);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  if (::inet_pton(AF_INET, host.c_str(), &addr.sin_addr) != 1)
    throw InputError("--listen", "", "expected an IPv4 address such as 127.0.0.1, got \"" + host + "\"");
  if (port_text.empty() || port_text.size() > 5 || port_text.find_first_not_of("0123456789") != std::string::npos ||
      std::stoi(port_text) > 65535)
    throw InputError("--listen", "", "expected a port 0..65535, got \"" + port_text + "\"");
  addr.sin_port = htons(static_cast<uint16_t>(std::stoi(port_text)));
  int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw InternalError(std::string("cannot make a socket: ") + std::strerror(errno));
  int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(fd, 16) != 0) {
    const int err = errno;
    ::close(fd);
    throw InputError("--listen", "", "cannot listen on " + host_port + ": " + std::strerror(err));
  }
  return fd;
}

int bound_port(int listen_fd) {
  sockaddr_in addr{};
  socklen_t len = sizeof addr;
  if (::getsockname(listen_fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) return -1;
  return ntohs(addr.sin_port);
}

void answer_http_requests(int listen_fd, int timeout_ms, const std::function<HttpReply(const std::string&)>& handler) {
  HttpLimits limits;  // the daemon's /healthz and /metrics: GET only, small requests
  limits.max_head_bytes = 8192;
  limits.max_body_bytes = 8192;
  answer_http_requests(listen_fd, timeout_ms, limits, [&](const HttpRequest& request) {
    return request.method == "GET" ? handler(request.path) : text_reply(405, "only GET");
  });
}

void answer_http_requests(int listen_fd, int timeout_ms, const HttpLimits& limits,
                          const std::function<HttpReply(const HttpRequest& request)>& handler) {
  int wait_ms = timeout_ms;
  for (;;) {
    pollfd p{listen_fd, POLLIN, 0};
    const int ready = ::poll(&p, 1, wait_ms);
    if (ready <= 0) return;
    int client = ::accept4(listen_fd, nullptr, nullptr, SOCK_CLOEXEC);
    if (client < 0) return;
    answer_one_request(client, limits, handler);
    ::close(client);
    wait_ms = 0;
  }
}

bool is_loopback_address(const std::string& host_port) {
  const std::string host = host_port.substr(0, host_port.rfind(':'));
  in_addr addr{};
  if (::inet_pton(AF_INET, host.c_str(), &addr) != 1) return false;
  return (ntohl(addr.s_addr) >> 24) == 127;
}

void close_http_listener(int listen_fd) {
  if (listen_fd >= 0) ::close(listen_fd);
}

}  // namespace skelseg
