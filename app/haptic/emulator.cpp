#include "haptic/emulator.h"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "realtime/clock.h"

namespace app::haptic {

HapticEmulator::HapticEmulator(const MotionProfile& profile, const EmulatorDesc& desc)
    : profile_(profile), desc_(desc), sent_ns_(kRing, -1), sent_seq_(kRing, 0) {
  desc_.rate_hz = std::clamp(desc_.rate_hz, 10.0, 1000.0);
  stats_.latency_ns.reserve(1 << 16);
  stats_.received.reserve(1 << 16);
}

Hello HapticEmulator::MakeHello() const {
  Hello h;
  std::snprintf(h.name, sizeof h.name, "%s", desc_.name.c_str());
  h.channels = static_cast<uint8_t>(std::clamp(profile_.channels(), 1, kChannels));
  h.sensor_rate_hz = static_cast<uint16_t>(std::lround(desc_.rate_hz));
  h.buttons = sim::kAllPanelBits;
  for (int k = 0; k < h.channels; ++k) {
    h.channel[k].caps = kAxialEncoder | kRollEncoder | kAxialMotor | kRollMotor;
    h.channel[k].max_axial_N = desc_.max_axial_N;
    h.channel[k].max_torque_Nmm = desc_.max_torque_Nmm;
    h.channel[k].max_axial_rate_N_s = desc_.axial_rate_N_s;
    h.channel[k].max_torque_rate_Nmm_s = desc_.torque_rate_Nmm_s;
  }
  return h;
}

bool HapticEmulator::Connect(std::string* error, double timeout_s) {
  if (!UdpSocket::Resolve(desc_.host, desc_.port, sim_)) {
    if (error) *error = "'" + desc_.host + "' is not an IPv4 address";
    return false;
  }
  if (!socket_.Open("0.0.0.0", 0, error)) return false;
  const Hello hello = MakeHello();
  uint8_t buf[256];
  const int64_t until = rt::NowNs() + static_cast<int64_t>(timeout_s * 1e9);
  while (rt::NowNs() < until) {
    const size_t n = Encode(Header{.type = PacketType::Hello, .seq = seq_++, .timestamp_us = static_cast<uint64_t>(rt::NowNs() / 1000)},
                            hello, buf);
    socket_.Send(buf, n, sim_);
    // answers for 50 ms, then say hello again
    const int64_t again = rt::NowNs() + 50000000;
    while (rt::NowNs() < again) {
      if (!socket_.Wait(again - rt::NowNs())) continue;
      Address from;
      const long m = socket_.Receive(buf, sizeof buf, from);
      Packet p;
      if (m <= 0 || Decode(buf, static_cast<size_t>(m), p) != Framing::Ok || p.header.type != PacketType::HelloAck) continue;
      ++stats_.acks;
      if (p.ack.accepted) return true;
      if (error) *error = std::string("the simulator refused: ") + p.ack.reason;
      return false;
    }
  }
  if (error) *error = "no answer from " + sim_.ToString() + " within " + std::to_string(timeout_s) + " s";
  return false;
}

void HapticEmulator::SendSensor(double t, int64_t t0) {
  double depth[sim::kMaxInstruments], roll[sim::kMaxInstruments];
  sim::PanelState panel;
  profile_.At(t, depth, roll, panel);
  Sensor s;
  for (int k = 0; k < kChannels; ++k) {
    const sim::AxisCalibration& a = desc_.calibration.axial[k];
    const sim::AxisCalibration& r = desc_.calibration.roll[k];
    s.axial_counts[k] = static_cast<int32_t>(std::llround(depth[k] / (a.per_count * a.direction)));
    s.roll_counts[k] = static_cast<int32_t>(std::llround(roll[k] / (r.per_count * r.direction)));
  }
  s.held = panel.held;
  s.carm_preset = panel.carm_preset < 0 ? 0xFF : static_cast<uint8_t>(panel.carm_preset);
  s.active = static_cast<uint8_t>((1u << profile_.channels()) - 1);
  uint8_t buf[kMaxPacketBytes];
  const int64_t now = rt::NowNs();
  const uint32_t seq = seq_++;
  const size_t n = Encode(Header{.type = PacketType::Sensor, .seq = seq, .timestamp_us = static_cast<uint64_t>(now / 1000)}, s, buf);
  sent_ns_[seq % kRing] = now;
  sent_seq_[seq % kRing] = seq;
  if (socket_.Send(buf, n, sim_)) {
    ++stats_.sensors_sent;
    stats_.last_sensor_ns = now - t0;
  } else {
    ++stats_.send_errors;
  }
}

void HapticEmulator::Receive(int64_t t0, std::ostream* out) {
  (void)out;
  uint8_t buf[256];
  for (;;) {
    Address from;
    const long m = socket_.Receive(buf, sizeof buf, from);
    if (m == 0 || m == -1) return;
    const int64_t now = rt::NowNs();
    Packet p;
    if (!(from == sim_) || m < 0 || Decode(buf, static_cast<size_t>(m), p) != Framing::Ok) {
      ++stats_.bad;
      continue;
    }
    if (p.header.type == PacketType::Bye) {
      ++stats_.byes;
      continue;
    }
    if (p.header.type != PacketType::Force) continue;
    const Force& f = p.force;
    ++stats_.forces;
    ++stats_.state_count[static_cast<int>(f.state)];
    if (stats_.received.size() < 200000) stats_.received.push_back({now - t0, f});
    bool zero = true;
    for (int k = 0; k < kChannels; ++k) {
      stats_.max_axial_N[k] = std::max<double>(stats_.max_axial_N[k], std::fabs(f.axial_N[k]));
      stats_.max_torque_Nmm[k] = std::max<double>(stats_.max_torque_Nmm[k], std::fabs(f.torque_Nmm[k]));
      zero = zero && f.axial_N[k] == 0 && f.torque_Nmm[k] == 0;
    }
    if (silent_ && stats_.zero_after_silence_ns < 0 && zero && f.state != LinkState::Running)
      stats_.zero_after_silence_ns = now - t0;
    // the first force command that used a sensor packet: that packet's latency
    if (f.echo_seq != last_echo_ && sent_seq_[f.echo_seq % kRing] == f.echo_seq && sent_ns_[f.echo_seq % kRing] >= 0) {
      stats_.latency_ns.push_back(now - sent_ns_[f.echo_seq % kRing]);
      last_echo_ = f.echo_seq;
    }
  }
}

void HapticEmulator::Run(std::ostream* out) {
  if (desc_.fifo) {
    sched_param sp{};
    sp.sched_priority = 40;
    pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
  }
  const double seconds = desc_.seconds > 0 ? desc_.seconds : profile_.length() + 0.5;
  const int64_t period = static_cast<int64_t>(std::llround(1e9 / desc_.rate_hz));
  const int64_t t0 = rt::NowNs();
  const int64_t end = t0 + static_cast<int64_t>(seconds * 1e9);
  int64_t next_print = 0;
  const int64_t print_period = static_cast<int64_t>(desc_.print_every * 1e9);
  for (int64_t k = 0; !stop_; ++k) {
    const int64_t due = t0 + k * period;
    if (due > end) break;
    // listen until the packet is due
    for (int64_t now = rt::NowNs(); now < due; now = rt::NowNs()) {
      if (socket_.Wait(due - now)) Receive(t0, out);
    }
    Receive(t0, out);
    const double t = 1e-9 * static_cast<double>(due - t0);
    silent_ = desc_.silent_at >= 0 && t >= desc_.silent_at;
    if (!silent_) SendSensor(t, t0);
    if (out && print_period > 0 && due - t0 >= next_print) {
      next_print += print_period;
      char line[512];
      int len = std::snprintf(line, sizeof line, "t %7.3f s", t);
      if (!stats_.received.empty()) {
        const ReceivedForce& r = stats_.received.back();
        static const char* kState[] = {"running", "paused", "lost", "stopping"};
        len += std::snprintf(line + len, sizeof line - len, "  sim %7.3f s  %-8s", 1e-6 * static_cast<double>(r.force.sim_time_us),
                             kState[static_cast<int>(r.force.state)]);
        for (int c = 0; c < profile_.channels() && c < kChannels; ++c)
          len += std::snprintf(line + len, sizeof line - len, "  %s %+.3f N %+.2f N*mm", profile_.name(c).c_str(),
                               r.force.axial_N[c], r.force.torque_Nmm[c]);
      } else {
        len += std::snprintf(line + len, sizeof line - len, "  (no force command yet)");
      }
      *out << line << (silent_ ? "  [silent]" : "") << "\n";
    }
  }
  // a last look for what is on the way, then goodbye
  const int64_t drain = rt::NowNs() + 20000000;
  for (int64_t now = rt::NowNs(); now < drain; now = rt::NowNs())
    if (socket_.Wait(drain - now)) Receive(t0, out);
  uint8_t buf[kMaxPacketBytes];
  const size_t n = EncodeBye(Header{.type = PacketType::Bye, .seq = seq_++, .timestamp_us = static_cast<uint64_t>(rt::NowNs() / 1000)}, buf);
  socket_.Send(buf, n, sim_);
}

void HapticEmulator::Latency(double& median_ms, double& p99_ms) const {
  median_ms = p99_ms = 0;
  if (stats_.latency_ns.empty()) return;
  std::vector<int64_t> v = stats_.latency_ns;
  std::sort(v.begin(), v.end());
  median_ms = 1e-6 * static_cast<double>(v[v.size() / 2]);
  p99_ms = 1e-6 * static_cast<double>(v[std::min(v.size() - 1, v.size() * 99 / 100)]);
}

std::string HapticEmulator::Summary() const {
  double med = 0, p99 = 0;
  Latency(med, p99);
  const EmulatorStats& s = stats_;
  double span = 0;
  if (s.received.size() > 1) span = 1e-9 * static_cast<double>(s.received.back().t_ns - s.received.front().t_ns);
  char b[512];
  int len = std::snprintf(b, sizeof b,
                          "emulator: sensor packets sent %lld (send errors %lld), force commands received %lld (%.0f Hz), "
                          "latency median %.3f ms p99 %.3f ms over %zu, states running %lld paused %lld lost %lld stopping %lld",
                          (long long)s.sensors_sent, (long long)s.send_errors, (long long)s.forces,
                          span > 0 ? static_cast<double>(s.received.size() - 1) / span : 0.0, med, p99, s.latency_ns.size(),
                          (long long)s.state_count[0], (long long)s.state_count[1], (long long)s.state_count[2],
                          (long long)s.state_count[3]);
  for (int c = 0; c < profile_.channels() && c < kChannels; ++c)
    len += std::snprintf(b + len, sizeof b - len, "; %s max %.3f N %.2f N*mm", profile_.name(c).c_str(), s.max_axial_N[c],
                         s.max_torque_Nmm[c]);
  return b;
}

}  // namespace app::haptic
