#include "haptic/udp_socket.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace app::haptic {

std::string Address::ToString() const {
  char b[32];
  std::snprintf(b, sizeof b, "%u.%u.%u.%u:%u", ip >> 24, (ip >> 16) & 255, (ip >> 8) & 255, ip & 255, port);
  return b;
}

UdpSocket::~UdpSocket() {
  if (fd_ >= 0) close(fd_);
}

UdpSocket& UdpSocket::operator=(UdpSocket&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) close(fd_);
    fd_ = o.fd_;
    o.fd_ = -1;
  }
  return *this;
}

bool UdpSocket::Resolve(const std::string& host, uint16_t port, Address& out) {
  in_addr a{};
  const std::string h = host == "localhost" ? "127.0.0.1" : host;
  if (inet_pton(AF_INET, h.c_str(), &a) != 1) return false;
  out.ip = ntohl(a.s_addr);
  out.port = port;
  return true;
}

bool UdpSocket::Open(const std::string& host, uint16_t port, std::string* error) {
  Address a;
  if (!Resolve(host, port, a)) {
    if (error) *error = "'" + host + "' is not an IPv4 address";
    return false;
  }
  const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    if (error) *error = std::string("socket: ") + std::strerror(errno);
    return false;
  }
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(a.port);
  sa.sin_addr.s_addr = htonl(a.ip);
  if (bind(fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa) != 0) {
    if (error) *error = "bind " + a.ToString() + ": " + std::strerror(errno);
    close(fd);
    return false;
  }
  // room for a burst: 1 kHz of 116-byte packets is 116 kB/s
  const int size = 1 << 18;
  setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &size, sizeof size);
  if (fd_ >= 0) close(fd_);
  fd_ = fd;
  return true;
}

uint16_t UdpSocket::port() const {
  sockaddr_in sa{};
  socklen_t len = sizeof sa;
  if (fd_ < 0 || getsockname(fd_, reinterpret_cast<sockaddr*>(&sa), &len) != 0) return 0;
  return ntohs(sa.sin_port);
}

long UdpSocket::Receive(uint8_t* buf, size_t cap, Address& from) {
  sockaddr_in sa{};
  socklen_t len = sizeof sa;
  const ssize_t n = recvfrom(fd_, buf, cap, MSG_TRUNC | MSG_DONTWAIT, reinterpret_cast<sockaddr*>(&sa), &len);
  if (n < 0) return errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR ? 0 : -1;
  from.ip = ntohl(sa.sin_addr.s_addr);
  from.port = ntohs(sa.sin_port);
  return n == 0 ? -2 : static_cast<long>(n);  // an empty datagram is a datagram (short)
}

bool UdpSocket::Wait(int64_t timeout_ns) {
  if (fd_ < 0) return false;
  pollfd p{fd_, POLLIN, 0};
  const int64_t t = timeout_ns > 0 ? timeout_ns : 0;
  timespec ts{static_cast<time_t>(t / 1000000000), static_cast<long>(t % 1000000000)};
  return ppoll(&p, 1, &ts, nullptr) > 0 && (p.revents & POLLIN);
}

bool UdpSocket::Send(const uint8_t* buf, size_t n, const Address& to) {
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(to.port);
  sa.sin_addr.s_addr = htonl(to.ip);
  return sendto(fd_, buf, n, MSG_DONTWAIT, reinterpret_cast<sockaddr*>(&sa), sizeof sa) == static_cast<ssize_t>(n);
}

}  // namespace app::haptic
