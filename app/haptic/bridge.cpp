#include "haptic/bridge.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace app::haptic {

namespace {
// the device counts as lost after this many of its sensor periods of silence, kept within the
// protocol's 10-40 ms to zero force (PROTOCOL.md)
constexpr int kLossPeriods = 3;
constexpr int64_t kMinLossTimeout_ns = 10000000, kMaxLossTimeout_ns = 40000000;
// an encoder jump is implausible past the hand's top speed over the packets' interval plus this
// (a count or two of quantisation and the packet's timestamp jitter)
constexpr double kJumpSlack_m = 2e-3, kJumpSlack_rad = 0.5;
// a lost device hears from us at 100 Hz only (it may be gone)
constexpr int64_t kLostSendInterval_ns = 10000000;
}  // namespace

int64_t BridgeCounters::dropped() const {
  int64_t n = duplicate + reordered + stale + foreign + no_hello + implausible + wrong_direction;
  for (int i = 1; i < 9; ++i) n += framing[i];
  return n;
}

HapticBridge::HapticBridge(const BridgeDesc& desc) : desc_(desc) {}

bool HapticBridge::Open(std::string* error) { return socket_.Open(desc_.host, desc_.port, error); }

bool HapticBridge::live(int64_t now_ns) const {
  return state_ == State::Connected && now_ns - last_ok_ns_ <= loss_timeout_ns_;
}

bool HapticBridge::TakeRehome() {
  const bool r = rehome_;
  rehome_ = false;
  return r;
}

void HapticBridge::Poll(int64_t now_ns) {
  uint8_t buf[256];
  int i = 0;
  for (; i < desc_.max_per_poll; ++i) {
    Address from;
    const long n = socket_.Receive(buf, sizeof buf, from);
    if (n == 0 || n == -1) break;
    ++counters_.datagrams;
    OnDatagram(buf, n == -2 ? 0 : n, from, now_ns);
  }
  if (i == desc_.max_per_poll) ++counters_.full_polls;
  // the watchdog: silence past the timeout is a lost device
  if (state_ == State::Connected && now_ns - last_ok_ns_ > loss_timeout_ns_) {
    state_ = State::Lost;
    ++counters_.losses;
  }
}

void HapticBridge::OnDatagram(const uint8_t* data, long n, const Address& from, int64_t now_ns) {
  Packet p;
  const Framing f = Decode(data, static_cast<size_t>(n), p);
  if (f != Framing::Ok) {
    ++counters_.framing[static_cast<int>(f)];
    return;
  }
  switch (p.header.type) {
    case PacketType::Hello: OnHello(p, from, now_ns); return;
    case PacketType::Sensor:
      if (state_ == State::NoDevice) ++counters_.no_hello;
      else if (!(from == device_)) ++counters_.foreign;
      else OnSensor(p, now_ns);
      return;
    case PacketType::Bye:
      if (state_ != State::NoDevice && from == device_) {
        ++counters_.byes;
        if (state_ == State::Connected) ++counters_.losses;
        state_ = State::Lost;
      } else {
        ++counters_.foreign;
      }
      return;
    case PacketType::HelloAck:
    case PacketType::Force: ++counters_.wrong_direction; return;
  }
}

void HapticBridge::SendAck(const Address& to, bool accepted, const char* reason, int64_t now_ns) {
  HelloAck a;
  a.accepted = accepted;
  a.sim_rate_hz = desc_.sim_rate_hz;
  a.loss_timeout_ms = static_cast<uint16_t>(loss_timeout_ns_ / 1000000);
  std::snprintf(a.reason, sizeof a.reason, "%s", reason);
  uint8_t buf[kMaxPacketBytes];
  const size_t n = Encode(Header{.type = PacketType::HelloAck, .seq = out_seq_++, .timestamp_us = static_cast<uint64_t>(now_ns / 1000)}, a, buf);
  if (!socket_.Send(buf, n, to)) ++counters_.send_errors;
}

void HapticBridge::OnHello(const Packet& p, const Address& from, int64_t now_ns) {
  ++counters_.hellos;
  if (state_ == State::Connected && !(from == device_)) {
    ++counters_.refused_hellos;
    SendAck(from, false, ("another device is connected (" + device_.ToString() + ")").c_str(), now_ns);
    return;
  }
  // a new session, or the same device starting over
  device_ = from;
  hello_ = p.hello;
  shaper_.SetLimits(LimitsFrom(hello_));
  shaper_.Reset();
  const int64_t period = 1000000000 / std::max<int64_t>(hello_.sensor_rate_hz, 1);
  loss_timeout_ns_ = std::clamp<int64_t>(kLossPeriods * period, kMinLossTimeout_ns, kMaxLossTimeout_ns);
  state_ = State::Connected;
  have_sensor_ = false;
  rehome_ = true;
  last_ok_ns_ = now_ns;
  for (int k = 0; k < kChannels; ++k) axial_filter_[k] = {}, roll_filter_[k] = {};
  sensor_ = Sensor{};
  SendAck(from, true, "", now_ns);
}

void HapticBridge::OnSensor(const Packet& p, int64_t now_ns) {
  const Sensor& s = p.sensor;
  const Header& h = p.header;
  const int64_t offset = now_ns / 1000 - static_cast<int64_t>(h.timestamp_us);
  if (have_sensor_) {
    const int32_t d = static_cast<int32_t>(h.seq - last_seq_);
    if (d == 0) return void(++counters_.duplicate);
    if (d < 0) return void(++counters_.reordered);
    if (h.timestamp_us < last_ts_us_ || offset - min_offset_us_ > desc_.stale_ns / 1000) return void(++counters_.stale);
    // counts that moved faster than a hand can (after a loss the hand may have moved: no check)
    if (state_ == State::Connected) {
      const double dt = 1e-6 * static_cast<double>(h.timestamp_us - last_ts_us_);
      for (int k = 0; k < kChannels; ++k) {
        const double da = std::fabs(static_cast<double>(static_cast<int32_t>(s.axial_counts[k] - raw_axial_[k])));
        const double dr = std::fabs(static_cast<double>(static_cast<int32_t>(s.roll_counts[k] - raw_roll_[k])));
        if (da * desc_.calibration.axial[k].per_count > desc_.max_hand_speed * dt + kJumpSlack_m ||
            dr * desc_.calibration.roll[k].per_count > desc_.max_hand_roll * dt + kJumpSlack_rad)
          return void(++counters_.implausible);
      }
    }
    counters_.seq_gaps += d - 1;
    min_offset_us_ = std::min(min_offset_us_, offset);
  } else {
    min_offset_us_ = offset;
  }
  for (int k = 0; k < kChannels; ++k) {
    if (have_sensor_) {
      unwrapped_axial_[k] += static_cast<int32_t>(s.axial_counts[k] - raw_axial_[k]);
      unwrapped_roll_[k] += static_cast<int32_t>(s.roll_counts[k] - raw_roll_[k]);
    } else {
      unwrapped_axial_[k] = s.axial_counts[k];
      unwrapped_roll_[k] = s.roll_counts[k];
    }
    raw_axial_[k] = s.axial_counts[k];
    raw_roll_[k] = s.roll_counts[k];
    axial_[k] = axial_filter_[k].Apply(unwrapped_axial_[k], desc_.calibration.axial[k].dead_zone);
    roll_[k] = roll_filter_[k].Apply(unwrapped_roll_[k], desc_.calibration.roll[k].dead_zone);
  }
  sensor_ = s;
  have_sensor_ = true;
  last_seq_ = h.seq;
  last_ts_us_ = h.timestamp_us;
  last_ok_ns_ = now_ns;
  ++counters_.sensor_ok;
  if (state_ == State::Lost) {
    state_ = State::Connected;
    ++counters_.returns;
    rehome_ = true;
  }
}

void HapticBridge::SendForces(const sim::ForceFeedback& want, LinkState link, uint64_t sim_time_us, int64_t now_ns) {
  if (state_ == State::NoDevice || !socket_.is_open()) return;
  const bool is_live = live(now_ns) && link == LinkState::Running;
  if (state_ == State::Lost && last_send_ns_ && now_ns - last_send_ns_ < kLostSendInterval_ns) return;
  const double dt = last_send_ns_ ? 1e-9 * static_cast<double>(now_ns - last_send_ns_) : 0;
  const sim::ForceFeedback f = shaper_.Shape(want, is_live, dt);
  last_send_ns_ = now_ns;
  Force out;
  out.echo_seq = last_seq_;
  out.echo_timestamp_us = last_ts_us_;
  out.sim_time_us = sim_time_us;
  out.state = state_ == State::Lost ? LinkState::Lost : is_live ? LinkState::Running : link == LinkState::Running ? LinkState::Lost : link;
  for (int k = 0; k < kChannels; ++k) {
    out.axial_N[k] = static_cast<float>(f.axial_N[k]);
    out.torque_Nmm[k] = static_cast<float>(f.torque_Nmm[k]);
  }
  uint8_t buf[kMaxPacketBytes];
  const size_t n = Encode(Header{.type = PacketType::Force, .seq = out_seq_++, .timestamp_us = static_cast<uint64_t>(now_ns / 1000)}, out, buf);
  if (socket_.Send(buf, n, device_)) ++counters_.forces_sent;
  else ++counters_.send_errors;
}

void HapticBridge::Close(int64_t now_ns) {
  if (state_ == State::NoDevice || !socket_.is_open()) return;
  last_send_ns_ = 0;  // the zero goes out now, lost or not
  SendForces({}, LinkState::Stopping, 0, now_ns);
  uint8_t buf[kMaxPacketBytes];
  const size_t n = EncodeBye(Header{.type = PacketType::Bye, .seq = out_seq_++, .timestamp_us = static_cast<uint64_t>(now_ns / 1000)}, buf);
  socket_.Send(buf, n, device_);
  state_ = State::NoDevice;
}

std::string HapticBridge::Summary() const {
  char b[768];
  Summary(b, sizeof b);
  return b;
}

void HapticBridge::Summary(char* b, size_t n) const {
  const BridgeCounters& c = counters_;
  const char* st = state_ == State::Connected ? "connected" : state_ == State::Lost ? "lost" : "no device";
  char addr[32] = "";
  if (state_ != State::NoDevice) std::snprintf(addr, sizeof addr, " %u.%u.%u.%u:%u", device_.ip >> 24, (device_.ip >> 16) & 255,
                                              (device_.ip >> 8) & 255, device_.ip & 255, device_.port);
  std::snprintf(b, n,
                "bridge: %s%s; datagrams %lld, sensor ok %lld, forces sent %lld, hellos %lld, losses %lld, returns %lld, "
                "seq gaps %lld; dropped %lld (short %lld, oversized %lld, not ours %lld, wrong version %lld, unknown type %lld, "
                "wrong length %lld, wrong CRC %lld, bad field %lld, duplicate %lld, reordered %lld, stale %lld, foreign %lld, "
                "before hello %lld, implausible %lld, wrong direction %lld); full polls %lld",
                st, addr,
                (long long)c.datagrams, (long long)c.sensor_ok, (long long)c.forces_sent, (long long)c.hellos,
                (long long)c.losses, (long long)c.returns, (long long)c.seq_gaps, (long long)c.dropped(),
                (long long)c.framing[1], (long long)c.framing[2], (long long)c.framing[3], (long long)c.framing[4],
                (long long)c.framing[5], (long long)c.framing[6], (long long)c.framing[7], (long long)c.framing[8],
                (long long)c.duplicate, (long long)c.reordered, (long long)c.stale, (long long)c.foreign,
                (long long)c.no_hello, (long long)c.implausible, (long long)c.wrong_direction, (long long)c.full_polls);
}

}  // namespace app::haptic
