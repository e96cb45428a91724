// A non-blocking IPv4 UDP socket (POSIX): the bridge's and the emulator's only I/O. Receives never
// wait; a datagram larger than the buffer is reported with its real size (MSG_TRUNC), so an
// oversized packet is seen as oversized, not as a truncated valid one.
#pragma once

#include <netinet/in.h>

#include <cstddef>
#include <cstdint>
#include <string>

namespace app::haptic {

struct Address {
  uint32_t ip = 0;    ///< host order
  uint16_t port = 0;  ///< host order
  bool operator==(const Address&) const = default;
  std::string ToString() const;
};

class UdpSocket {
 public:
  UdpSocket() = default;
  ~UdpSocket();
  UdpSocket(UdpSocket&& o) noexcept : fd_(o.fd_) { o.fd_ = -1; }
  UdpSocket& operator=(UdpSocket&& o) noexcept;
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;

  /// Binds `host`:`port` (port 0: any free one). False with the OS's reason.
  bool Open(const std::string& host, uint16_t port, std::string* error);
  bool is_open() const { return fd_ >= 0; }
  /// The bound port (host order).
  uint16_t port() const;
  /// One datagram into buf; returns its full size (may exceed cap: it was cut), 0 when none is
  /// waiting, -1 on an error, -2 for an empty datagram.
  long Receive(uint8_t* buf, size_t cap, Address& from);
  /// Waits at most timeout_ns for a datagram to arrive; true when one is waiting.
  bool Wait(int64_t timeout_ns);
  /// Sends one datagram; false when the OS refused (a full buffer, no route).
  bool Send(const uint8_t* buf, size_t n, const Address& to);
  /// Resolves a dotted IPv4 address or "localhost".
  static bool Resolve(const std::string& host, uint16_t port, Address& out);

 private:
  int fd_ = -1;
};

}  // namespace app::haptic
