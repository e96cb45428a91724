#include "haptic/protocol.h"

#include "sim/instrument_io.h"

#include <cmath>
#include <cstring>

namespace app::haptic {

namespace {

// little-endian field access, whatever the host's order
void Put8(uint8_t* p, uint8_t v) { p[0] = v; }
void Put16(uint8_t* p, uint16_t v) { p[0] = v & 0xFF, p[1] = v >> 8; }
void Put32(uint8_t* p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = (v >> (8 * i)) & 0xFF;
}
void Put64(uint8_t* p, uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = (v >> (8 * i)) & 0xFF;
}
void PutF(uint8_t* p, float f) {
  uint32_t v;
  std::memcpy(&v, &f, 4);
  Put32(p, v);
}
uint16_t Get16(const uint8_t* p) { return static_cast<uint16_t>(p[0] | p[1] << 8); }
uint32_t Get32(const uint8_t* p) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(p[i]) << (8 * i);
  return v;
}
uint64_t Get64(const uint8_t* p) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<uint64_t>(p[i]) << (8 * i);
  return v;
}
float GetF(const uint8_t* p) {
  const uint32_t v = Get32(p);
  float f;
  std::memcpy(&f, &v, 4);
  return f;
}

struct CrcTable {
  uint32_t t[256];
  CrcTable() {
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = c & 1 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
  }
};
const CrcTable kCrc;

size_t Frame(const Header& h, PacketType type, uint8_t* buf) {
  const size_t payload = PayloadSize(type);
  Put32(buf, kMagic);
  Put8(buf + 4, kVersion);
  Put8(buf + 5, static_cast<uint8_t>(type));
  Put16(buf + 6, static_cast<uint16_t>(payload));
  Put32(buf + 8, h.seq);
  Put64(buf + 12, h.timestamp_us);
  return payload;
}
size_t Seal(uint8_t* buf, size_t payload) {
  const size_t n = kHeaderBytes + payload;
  Put32(buf + n, Crc32(buf, n));
  return n + kCrcBytes;
}

bool FiniteNonNegative(float f) { return std::isfinite(f) && f >= 0; }
bool AllZero(const uint8_t* p, size_t n) {
  for (size_t i = 0; i < n; ++i)
    if (p[i]) return false;
  return true;
}

}  // namespace

size_t PayloadSize(PacketType t) {
  switch (t) {
    case PacketType::Hello: return kHelloPayload;
    case PacketType::HelloAck: return kHelloAckPayload;
    case PacketType::Sensor: return kSensorPayload;
    case PacketType::Force: return kForcePayload;
    case PacketType::Bye: return kByePayload;
  }
  return 0;
}

uint32_t Crc32(const uint8_t* data, size_t n) {
  uint32_t c = 0xFFFFFFFFu;
  for (size_t i = 0; i < n; ++i) c = kCrc.t[(c ^ data[i]) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

size_t Encode(const Header& h, const Hello& p, uint8_t* buf) {
  const size_t n = Frame(h, PacketType::Hello, buf);
  uint8_t* q = buf + kHeaderBytes;
  std::memset(q, 0, n);
  std::memcpy(q, p.name, sizeof p.name);
  Put8(q + 24, p.channels);
  Put16(q + 26, p.sensor_rate_hz);
  Put32(q + 28, p.buttons);
  for (int k = 0; k < kChannels; ++k) {
    uint8_t* c = q + 32 + 20 * k;
    Put8(c, p.channel[k].caps);
    PutF(c + 4, p.channel[k].max_axial_N);
    PutF(c + 8, p.channel[k].max_torque_Nmm);
    PutF(c + 12, p.channel[k].max_axial_rate_N_s);
    PutF(c + 16, p.channel[k].max_torque_rate_Nmm_s);
  }
  return Seal(buf, n);
}

size_t Encode(const Header& h, const HelloAck& p, uint8_t* buf) {
  const size_t n = Frame(h, PacketType::HelloAck, buf);
  uint8_t* q = buf + kHeaderBytes;
  std::memset(q, 0, n);
  Put8(q, p.accepted);
  Put16(q + 2, p.sim_rate_hz);
  Put16(q + 4, p.loss_timeout_ms);
  std::memcpy(q + 8, p.reason, sizeof p.reason);
  return Seal(buf, n);
}

size_t Encode(const Header& h, const Sensor& p, uint8_t* buf) {
  const size_t n = Frame(h, PacketType::Sensor, buf);
  uint8_t* q = buf + kHeaderBytes;
  std::memset(q, 0, n);
  for (int k = 0; k < kChannels; ++k) {
    Put32(q + 4 * k, static_cast<uint32_t>(p.axial_counts[k]));
    Put32(q + 12 + 4 * k, static_cast<uint32_t>(p.roll_counts[k]));
  }
  Put32(q + 24, p.held);
  Put8(q + 28, p.select);
  Put8(q + 29, p.carm_preset);
  Put8(q + 30, p.active);
  return Seal(buf, n);
}

size_t Encode(const Header& h, const Force& p, uint8_t* buf) {
  const size_t n = Frame(h, PacketType::Force, buf);
  uint8_t* q = buf + kHeaderBytes;
  std::memset(q, 0, n);
  Put32(q, p.echo_seq);
  Put8(q + 4, static_cast<uint8_t>(p.state));
  Put64(q + 8, p.echo_timestamp_us);
  Put64(q + 16, p.sim_time_us);
  for (int k = 0; k < kChannels; ++k) {
    PutF(q + 24 + 4 * k, p.axial_N[k]);
    PutF(q + 36 + 4 * k, p.torque_Nmm[k]);
  }
  return Seal(buf, n);
}

size_t EncodeBye(const Header& h, uint8_t* buf) { return Seal(buf, Frame(h, PacketType::Bye, buf)); }

const char* FramingName(Framing f) {
  switch (f) {
    case Framing::Ok: return "ok";
    case Framing::Short: return "short";
    case Framing::Oversized: return "oversized";
    case Framing::NotOurs: return "not ours (magic)";
    case Framing::WrongVersion: return "wrong version";
    case Framing::UnknownType: return "unknown type";
    case Framing::WrongLength: return "wrong length";
    case Framing::WrongCrc: return "wrong CRC";
    case Framing::BadField: return "bad field";
  }
  return "?";
}

Framing Decode(const uint8_t* d, size_t n, Packet& out) {
  if (n < kHeaderBytes + kCrcBytes) return Framing::Short;
  if (n > kMaxPacketBytes) return Framing::Oversized;
  if (Get32(d) != kMagic) return Framing::NotOurs;
  if (d[4] != kVersion) return Framing::WrongVersion;
  const uint8_t type = d[5];
  if (type < 1 || type > 5) return Framing::UnknownType;
  const PacketType t = static_cast<PacketType>(type);
  const size_t payload = PayloadSize(t);
  if (Get16(d + 6) != payload) return Framing::WrongLength;
  if (n < PacketSize(t)) return Framing::Short;
  if (n > PacketSize(t)) return Framing::Oversized;
  if (Get32(d + kHeaderBytes + payload) != Crc32(d, kHeaderBytes + payload)) return Framing::WrongCrc;
  out.header.type = t;
  out.header.seq = Get32(d + 8);
  out.header.timestamp_us = Get64(d + 12);
  const uint8_t* q = d + kHeaderBytes;
  switch (t) {
    case PacketType::Hello: {
      Hello& h = out.hello;
      std::memcpy(h.name, q, sizeof h.name);
      h.name[sizeof h.name - 1] = 0;
      for (char c : h.name)
        if (c && (c < 32 || c > 126)) return Framing::BadField;
      h.channels = q[24];
      h.sensor_rate_hz = Get16(q + 26);
      h.buttons = Get32(q + 28);
      if (h.channels < 1 || h.channels > kChannels || h.sensor_rate_hz < 10 || h.sensor_rate_hz > 1000 || q[25])
        return Framing::BadField;
      for (int k = 0; k < kChannels; ++k) {
        const uint8_t* c = q + 32 + 20 * k;
        ChannelInfo& ci = h.channel[k];
        ci.caps = c[0];
        ci.max_axial_N = GetF(c + 4);
        ci.max_torque_Nmm = GetF(c + 8);
        ci.max_axial_rate_N_s = GetF(c + 12);
        ci.max_torque_rate_Nmm_s = GetF(c + 16);
        if (ci.caps > 15 || !AllZero(c + 1, 3) || !FiniteNonNegative(ci.max_axial_N) ||
            !FiniteNonNegative(ci.max_torque_Nmm) || !FiniteNonNegative(ci.max_axial_rate_N_s) ||
            !FiniteNonNegative(ci.max_torque_rate_Nmm_s))
          return Framing::BadField;
      }
      return Framing::Ok;
    }
    case PacketType::HelloAck: {
      HelloAck& a = out.ack;
      a.accepted = q[0];
      a.sim_rate_hz = Get16(q + 2);
      a.loss_timeout_ms = Get16(q + 4);
      std::memcpy(a.reason, q + 8, sizeof a.reason);
      a.reason[sizeof a.reason - 1] = 0;
      return a.accepted > 1 ? Framing::BadField : Framing::Ok;
    }
    case PacketType::Sensor: {
      Sensor& s = out.sensor;
      for (int k = 0; k < kChannels; ++k) {
        s.axial_counts[k] = static_cast<int32_t>(Get32(q + 4 * k));
        s.roll_counts[k] = static_cast<int32_t>(Get32(q + 12 + 4 * k));
      }
      s.held = Get32(q + 24);
      s.select = q[28];
      s.carm_preset = q[29];
      s.active = q[30];
      if ((s.held & ~sim::kAllPanelBits) || (s.select != 0xFF && s.select >= kChannels) ||
          (s.carm_preset != 0xFF && s.carm_preset >= sim::kCarmPresetCount) || s.active >= (1u << kChannels) || q[31])
        return Framing::BadField;
      return Framing::Ok;
    }
    case PacketType::Force: {
      Force& f = out.force;
      f.echo_seq = Get32(q);
      if (q[4] > 3 || !AllZero(q + 5, 3)) return Framing::BadField;
      f.state = static_cast<LinkState>(q[4]);
      f.echo_timestamp_us = Get64(q + 8);
      f.sim_time_us = Get64(q + 16);
      for (int k = 0; k < kChannels; ++k) {
        f.axial_N[k] = GetF(q + 24 + 4 * k);
        f.torque_Nmm[k] = GetF(q + 36 + 4 * k);
        if (!std::isfinite(f.axial_N[k]) || !std::isfinite(f.torque_Nmm[k])) return Framing::BadField;
      }
      return Framing::Ok;
    }
    case PacketType::Bye: return Framing::Ok;
  }
  return Framing::UnknownType;
}

}  // namespace app::haptic
