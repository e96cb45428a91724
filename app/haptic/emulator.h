// The instrument-tracker emulator (`irsim haptic-emulator`): plays a motion profile as a device
// would over the protocol (PROTOCOL.md): Hello until the HelloAck, then sensor packets at its
// rate (absolute deadlines), listening between them for the force commands, which it records
// (what a motor would be told), prints, and matches to the sensor packet they echo to measure
// the sensor-to-force latency. For hardware builders it is the reference of the device side.
#pragma once

#include <atomic>
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "haptic/motion_profile.h"
#include "haptic/protocol.h"
#include "haptic/udp_socket.h"
#include "sim/instrument_io.h"

namespace app::haptic {

struct EmulatorDesc {
  std::string host = "127.0.0.1";
  uint16_t port = 0;             ///< the simulator's port
  double rate_hz = 1000;         ///< sensor packets per second (10..1000)
  double seconds = 0;            ///< how long to run (0: the profile's length + 0.5 s)
  double silent_at = -1;         ///< stop sending sensor packets at this time (s) but keep listening (< 0: never)
  double print_every = 0.1;      ///< seconds between printed force lines (0: none)
  sim::TrackerCalibration calibration;  ///< counts from depth and roll (the simulator's settings)
  float max_axial_N = 2, max_torque_Nmm = 20;          ///< declared in the Hello
  float axial_rate_N_s = 200, torque_rate_Nmm_s = 2000;
  std::string name = "irsim-emulator";
  bool fifo = false;             ///< run the playing thread SCHED_FIFO (as a device's firmware would be real-time)
};

struct ReceivedForce {
  int64_t t_ns = 0;  ///< since the emulator started playing
  Force force;
};

struct EmulatorStats {
  int64_t sensors_sent = 0, send_errors = 0, forces = 0, acks = 0, bad = 0, byes = 0;
  std::vector<int64_t> latency_ns;   ///< per sensor packet: send to the first force packet echoing it
  std::vector<ReceivedForce> received;  ///< every force packet (up to 200000)
  int64_t last_sensor_ns = -1;       ///< when the last sensor packet went (since start)
  int64_t zero_after_silence_ns = -1;  ///< first force packet after it that is zero and not Running
  double max_axial_N[kChannels] = {}, max_torque_Nmm[kChannels] = {};
  int64_t state_count[4] = {};
};

class HapticEmulator {
 public:
  HapticEmulator(const MotionProfile& profile, const EmulatorDesc& desc);
  /// Binds a socket and says Hello until accepted (within timeout_s); false with the reason.
  bool Connect(std::string* error, double timeout_s = 3);
  /// Plays the profile; prints force lines to `out` when given.
  void Run(std::ostream* out);
  /// Ends Run early (from another thread).
  void RequestStop() { stop_ = true; }
  const EmulatorStats& stats() const { return stats_; }
  /// The settings, changeable between runs (a second Run goes on with the same session).
  EmulatorDesc& desc() { return desc_; }
  /// Median and 99th percentile of the latencies (unit: ms); zeros when none.
  void Latency(double& median_ms, double& p99_ms) const;
  std::string Summary() const;
  /// The Hello this emulator sends.
  Hello MakeHello() const;

 private:
  void Receive(int64_t t0, std::ostream* out);
  void SendSensor(double t, int64_t t0);

  const MotionProfile& profile_;
  EmulatorDesc desc_;
  UdpSocket socket_;
  Address sim_;
  EmulatorStats stats_;
  std::atomic<bool> stop_{false};
  uint32_t seq_ = 0;
  static constexpr int kRing = 1 << 14;
  std::vector<int64_t> sent_ns_;
  std::vector<uint32_t> sent_seq_;
  uint32_t last_echo_ = 0xFFFFFFFF;
  bool silent_ = false;
};

}  // namespace app::haptic
