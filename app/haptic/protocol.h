// The instrument-tracker protocol, version 1 (app/haptic/PROTOCOL.md is its specification): UDP
// datagrams of fixed sizes, little-endian, each a 20-byte header, a payload fixed by its type and
// a CRC-32 (IEEE 802.3) over everything before it. This file is the byte layout only: Encode*
// writes a packet, Decode checks the framing (size, magic, version, type, length, CRC) and reads
// it; what a valid packet means for the session (sequence, staleness, the device's address) is
// the bridge's (bridge.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "sim/step_io.h"

namespace app::haptic {

inline constexpr uint32_t kMagic = 0x42544849;  ///< "IHTB" as bytes on the wire: 'I' 'H' 'T' 'B'
inline constexpr uint8_t kVersion = 1;
inline constexpr int kChannels = sim::kMaxInstruments;  ///< instrument channels per device (3)

enum class PacketType : uint8_t { Hello = 1, HelloAck = 2, Sensor = 3, Force = 4, Bye = 5 };

inline constexpr size_t kHeaderBytes = 20, kCrcBytes = 4;
inline constexpr size_t kHelloPayload = 92, kHelloAckPayload = 64, kSensorPayload = 32, kForcePayload = 48,
                        kByePayload = 0;
inline constexpr size_t kMaxPacketBytes = kHeaderBytes + kHelloPayload + kCrcBytes;  ///< 116, the largest
/// Payload size of a type (0 for an unknown one, as for Bye).
size_t PayloadSize(PacketType t);
inline size_t PacketSize(PacketType t) { return kHeaderBytes + PayloadSize(t) + kCrcBytes; }

/// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320, init and final xor 0xFFFFFFFF): "123456789" -> 0xCBF43926.
uint32_t Crc32(const uint8_t* data, size_t n);

struct Header {
  PacketType type = PacketType::Sensor;
  uint32_t seq = 0;            ///< per sender, +1 per packet (wraps)
  uint64_t timestamp_us = 0;   ///< the sender's monotonic clock
};

/// Capability bits of a channel.
enum ChannelCap : uint8_t { kAxialEncoder = 1, kRollEncoder = 2, kAxialMotor = 4, kRollMotor = 8 };

struct ChannelInfo {
  uint8_t caps = 0;
  float max_axial_N = 0;          ///< the largest axial force the motor may be commanded (N, >= 0)
  float max_torque_Nmm = 0;       ///< the largest torque (N*mm, >= 0)
  float max_axial_rate_N_s = 0;   ///< how fast the commanded force may change (N/s, > 0)
  float max_torque_rate_Nmm_s = 0;
};

/// Device -> sim, repeated until a HelloAck: who it is and what it can do.
struct Hello {
  char name[24] = {};             ///< NUL-padded, printable ASCII
  uint8_t channels = 0;           ///< 1..3 channels in use (slots 0..channels-1)
  uint16_t sensor_rate_hz = 0;    ///< 10..1000
  uint32_t buttons = 0;           ///< sim::PanelBit the device has
  ChannelInfo channel[kChannels];
};

/// Sim -> device.
struct HelloAck {
  uint8_t accepted = 0;
  uint16_t sim_rate_hz = 0;
  uint16_t loss_timeout_ms = 0;   ///< the bridge's watchdog: silence longer than this is a lost device
  char reason[56] = {};           ///< why refused (NUL-padded)
};

/// Device -> sim, at the sensor rate: encoder counts and the panel's levels.
struct Sensor {
  int32_t axial_counts[kChannels] = {};
  int32_t roll_counts[kChannels] = {};
  uint32_t held = 0;              ///< sim::PanelBit levels
  uint8_t select = 0xFF;          ///< channel selected (0xFF: none)
  uint8_t carm_preset = 0xFF;     ///< index into sim::kCarmPresets (0xFF: none)
  uint8_t active = 0;             ///< bit k: channel k is held (its instrument follows it)
};

enum class LinkState : uint8_t { Running = 0, Paused = 1, Lost = 2, Stopping = 3 };

/// Sim -> device, once per simulation step while a device is connected.
struct Force {
  uint32_t echo_seq = 0;          ///< the newest sensor packet the step used
  LinkState state = LinkState::Running;
  uint64_t echo_timestamp_us = 0; ///< that packet's timestamp
  uint64_t sim_time_us = 0;
  float axial_N[kChannels] = {};
  float torque_Nmm[kChannels] = {};
};

/// Writes one packet into `buf` (at least PacketSize(type) bytes); returns its size.
size_t Encode(const Header& h, const Hello& p, uint8_t* buf);
size_t Encode(const Header& h, const HelloAck& p, uint8_t* buf);
size_t Encode(const Header& h, const Sensor& p, uint8_t* buf);
size_t Encode(const Header& h, const Force& p, uint8_t* buf);
size_t EncodeBye(const Header& h, uint8_t* buf);

/// Why a datagram is not a packet (framing).
enum class Framing { Ok, Short, Oversized, NotOurs, WrongVersion, UnknownType, WrongLength, WrongCrc, BadField };
const char* FramingName(Framing f);

/// A decoded packet: the header and the payload of its type.
struct Packet {
  Header header;
  Hello hello;
  HelloAck ack;
  Sensor sensor;
  Force force;
};
/// Checks and reads a datagram of `n` bytes (n may exceed what was stored: a truncated read of an
/// oversized one). Field checks: a Hello's channel count and rates, a Sensor's select/preset and
/// unknown panel bits, finite non-negative limits and forces.
Framing Decode(const uint8_t* data, size_t n, Packet& out);

}  // namespace app::haptic
