#include "skelseg/service/http_listener.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

#include "skelseg/core/error.h"

namespace skelseg {

namespace {
const char* reason(int status) {
  switch (status) {
    case 200: return "OK";
    case 404: return "Not Found";
    case 405: return "Method Not Allowed";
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

// Reads up to the end of the request head (a blank line), at most 8 KiB, within 2 s.
std::string read_request_head(int fd) {
  std::string head;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  char buf[1024];
  while (head.size() < 8192 && head.find("\r\n\r\n") == std::string::npos && head.find("\n\n") == std::string::npos) {
    const int left = int(std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()).count());
    if (left <= 0) break;
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, left) <= 0) break;
    ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    head.append(buf, static_cast<size_t>(n));
  }
  return head;
}

void answer_one(int client, const std::function<HttpReply(const std::string&)>& handler) {
  const std::string head = read_request_head(client);
  const std::string line = head.substr(0, head.find_first_of("\r\n"));
  const size_t sp1 = line.find(' '), sp2 = line.find(' ', sp1 == std::string::npos ? 0 : sp1 + 1);
  HttpReply reply;
  if (sp1 == std::string::npos) {
    reply = {400, "text/plain; charset=utf-8", "bad request\n"};
  } else if (line.substr(0, sp1) != "GET") {
    reply = {405, "text/plain; charset=utf-8", "only GET\n"};
  } else {
    std::string target = line.substr(sp1 + 1, sp2 == std::string::npos ? std::string::npos : sp2 - sp1 - 1);
    target = target.substr(0, target.find('?'));
    reply = handler(target);
  }
  send_all(client, "HTTP/1.0 " + std::to_string(reply.status) + " " + reason(reply.status) +
                       "\r\nContent-Type: " + reply.content_type + "\r\nContent-Length: " +
                       std::to_string(reply.body.size()) + "\r\nConnection: close\r\n\r\n" + reply.body);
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
  int wait_ms = timeout_ms;
  for (;;) {
    pollfd p{listen_fd, POLLIN, 0};
    const int ready = ::poll(&p, 1, wait_ms);
    if (ready <= 0) return;  // timeout, or a signal: the caller's loop checks its flags
    int client = ::accept4(listen_fd, nullptr, nullptr, SOCK_CLOEXEC);
    if (client < 0) return;
    answer_one(client, handler);
    ::close(client);
    wait_ms = 0;  // answer what is queued, then give the loop back
  }
}

void close_http_listener(int listen_fd) {
  if (listen_fd >= 0) ::close(listen_fd);
}

}  // namespace skelseg
