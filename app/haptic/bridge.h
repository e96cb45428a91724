// The UDP instrument-tracker bridge (issue 14; protocol: app/haptic/PROTOCOL.md). It runs on the
// simulation thread: Poll once per step reads at most max_per_poll datagrams (a flood cannot
// starve the loop: the rest wait in the socket, the kernel drops what overflows it), checks each
// and keeps the newest valid sensor report; SendForces sends one force command per step.
//
// A session: a device says Hello (capabilities, force limits, sensor rate) and gets a HelloAck;
// then its sensor packets are accepted only from its address, with a sequence number ahead of the
// last accepted one (equal: duplicate; behind: reordered), a timestamp not going back and not
// delayed more than stale_ms beyond the fastest packet seen (the minimum of receive time minus
// send time: the two clocks' offset plus the network's least delay), and encoder counts that did
// not jump faster than a hand can move. Everything else is dropped and counted by reason.
//
// Safety: silence longer than the loss timeout (3 sensor periods, within [10, 40] ms) is a lost
// device: the force sent is zero from then on (the watchdog), as it is while paused and on Stop
// (then a Bye). The device is expected to zero its motors on its own if no force packet arrives
// for 50 ms (PROTOCOL.md). When packets come back the session goes on (Returned()).
#pragma once

#include <cstdint>
#include <string>

#include "haptic/force_safety.h"
#include "haptic/protocol.h"
#include "haptic/udp_socket.h"
#include "sim/instrument_io.h"

namespace app::haptic {

struct BridgeDesc {
  std::string host = "127.0.0.1";
  uint16_t port = 0;             ///< 0: any free port (tests)
  int max_per_poll = 32;         ///< datagrams read per Poll
  int64_t stale_ns = 50000000;   ///< 50 ms
  uint16_t sim_rate_hz = 1000;
  double max_hand_speed = 1.0;   ///< m/s: an encoder jumping faster is implausible
  double max_hand_roll = 40 * 3.14159265358979;  ///< rad/s
  sim::TrackerCalibration calibration;
};

/// Dropped packets by reason, and the session's events.
struct BridgeCounters {
  int64_t datagrams = 0;
  int64_t sensor_ok = 0, hellos = 0, byes = 0;
  int64_t framing[9] = {};       ///< by Framing (index 0 unused)
  int64_t duplicate = 0, reordered = 0, stale = 0, foreign = 0, no_hello = 0, implausible = 0, wrong_direction = 0;
  int64_t seq_gaps = 0;          ///< sensor sequence numbers never seen (lost on the way)
  int64_t full_polls = 0;        ///< polls that stopped at max_per_poll (a flood or a backlog)
  int64_t forces_sent = 0, send_errors = 0;
  int64_t losses = 0, returns = 0;
  int64_t refused_hellos = 0;
  /// Every dropped packet.
  int64_t dropped() const;
};

class HapticBridge {
 public:
  enum class State { NoDevice, Connected, Lost };

  explicit HapticBridge(const BridgeDesc& desc);
  /// Binds the socket; false with the reason.
  bool Open(std::string* error);
  uint16_t port() const { return socket_.port(); }

  /// Reads what arrived (at most max_per_poll datagrams) and runs the watchdog.
  void Poll(int64_t now_ns);
  /// Sends one force command (shaped: clamped, rate limited, zero unless `state` is Running and
  /// the device is live). Nothing is sent while no device is known.
  void SendForces(const sim::ForceFeedback& want, LinkState state, uint64_t sim_time_us, int64_t now_ns);
  /// Zero force and a Bye to the device.
  void Close(int64_t now_ns);

  State state() const { return state_; }
  bool live(int64_t now_ns) const;
  /// A new session began (Hello) or the device came back after a loss since the last call.
  bool TakeRehome();
  const Hello& hello() const { return hello_; }
  const Address& device() const { return device_; }
  /// The newest accepted sensor report, its counts unwrapped to 64 bits and through the dead zones.
  const Sensor& sensor() const { return sensor_; }
  int64_t axial_counts(int k) const { return axial_[k]; }
  int64_t roll_counts(int k) const { return roll_[k]; }
  uint32_t last_seq() const { return last_seq_; }
  int64_t last_sensor_ns() const { return last_ok_ns_; }
  int64_t loss_timeout_ns() const { return loss_timeout_ns_; }
  const BridgeCounters& counters() const { return counters_; }
  const sim::ForceFeedback& last_sent() const { return shaper_.last(); }
  /// One line: state, device, packet counts and drops by reason.
  std::string Summary() const;
  /// The same into buf (allocation-free, for the loop's frames).
  void Summary(char* buf, size_t n) const;

 private:
  void OnDatagram(const uint8_t* data, long n, const Address& from, int64_t now_ns);
  void OnHello(const Packet& p, const Address& from, int64_t now_ns);
  void OnSensor(const Packet& p, int64_t now_ns);
  void SendAck(const Address& to, bool accepted, const char* reason, int64_t now_ns);

  BridgeDesc desc_;
  UdpSocket socket_;
  State state_ = State::NoDevice;
  Address device_;
  Hello hello_;
  ForceShaper shaper_;
  BridgeCounters counters_;
  Sensor sensor_;
  bool have_sensor_ = false, rehome_ = false;
  uint32_t last_seq_ = 0;
  uint64_t last_ts_us_ = 0;
  int64_t min_offset_us_ = 0;
  int64_t last_ok_ns_ = 0, last_send_ns_ = 0;
  int64_t loss_timeout_ns_ = 40000000;
  int32_t raw_axial_[kChannels] = {}, raw_roll_[kChannels] = {};
  int64_t unwrapped_axial_[kChannels] = {}, unwrapped_roll_[kChannels] = {};
  int64_t axial_[kChannels] = {}, roll_[kChannels] = {};
  sim::AxisFilter axial_filter_[kChannels], roll_filter_[kChannels];
  uint32_t out_seq_ = 0;
};

}  // namespace app::haptic
