#include "continuum_avoidance/core/motor_protocol.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace continuum_avoidance {
namespace protocol {

namespace {
void put16(uint8_t* p, uint16_t v) {
  p[0] = static_cast<uint8_t>(v);
  p[1] = static_cast<uint8_t>(v >> 8);
}
void put32(uint8_t* p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<uint8_t>(v >> (8 * i));
}
uint16_t get16(const uint8_t* p) { return static_cast<uint16_t>(p[0] | (p[1] << 8)); }
uint32_t get32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) | (static_cast<uint32_t>(p[2]) << 16) |
         (static_cast<uint32_t>(p[3]) << 24);
}
/// Scales a finite value to an int32 count; false if non-finite or out of range.
bool toI32(double v, double scale, int32_t& out) {
  if (!std::isfinite(v)) return false;
  const double c = std::round(v / scale);
  if (c > 2147483647.0 || c < -2147483647.0) return false;
  out = static_cast<int32_t>(c);
  return true;
}
/// Scales and clamps to the int16 range (device side: a saturated IMU reading, never UB).
int16_t toI16Clamped(double v, double scale) {
  if (!std::isfinite(v)) return 0;
  const double c = std::round(v / scale);
  return static_cast<int16_t>(std::max(-32767.0, std::min(32767.0, c)));
}
int32_t toI32Clamped(double v, double scale) {
  if (!std::isfinite(v)) return 0;
  const double c = std::round(v / scale);
  return static_cast<int32_t>(std::max(-2147483647.0, std::min(2147483647.0, c)));
}
bool isCommandType(uint8_t t) { return t >= 0x01 && t <= 0x06; }

EncodeStatus finishFrame(MsgType type, uint8_t seq, size_t payload_len, uint8_t* out, size_t cap, size_t& len) {
  out[0] = kSync0;
  out[1] = kSync1;
  out[2] = static_cast<uint8_t>(type);
  out[3] = seq;
  put16(out + 4, static_cast<uint16_t>(payload_len));
  const uint16_t crc = crc16(out + 2, 4 + payload_len);
  put16(out + kHeaderSize + payload_len, crc);
  len = kHeaderSize + payload_len + kCrcSize;
  (void)cap;
  return EncodeStatus::Ok;
}
}  // namespace

const char* msgTypeName(MsgType t) {
  switch (t) {
    case MsgType::Velocity: return "velocity";
    case MsgType::Enable: return "enable";
    case MsgType::Disable: return "disable";
    case MsgType::EStop: return "estop";
    case MsgType::Heartbeat: return "heartbeat";
    case MsgType::ClearFaults: return "clear_faults";
    case MsgType::State: return "state";
  }
  return "unknown";
}

const char* encodeStatusName(EncodeStatus s) {
  switch (s) {
    case EncodeStatus::Ok: return "ok";
    case EncodeStatus::BufferTooSmall: return "buffer too small";
    case EncodeStatus::BadCount: return "bad motor count";
    case EncodeStatus::NonFinite: return "non-finite value";
    case EncodeStatus::OutOfRange: return "value out of range";
  }
  return "unknown";
}

uint16_t crc16(const uint8_t* data, size_t n, uint16_t crc) {
  for (size_t i = 0; i < n; ++i) {
    crc ^= static_cast<uint16_t>(data[i]) << 8;
    for (int b = 0; b < 8; ++b) crc = (crc & 0x8000) ? static_cast<uint16_t>((crc << 1) ^ 0x1021) : static_cast<uint16_t>(crc << 1);
  }
  return crc;
}

EncodeStatus encodeCommand(const HostCommand& cmd, uint8_t* out, size_t cap, size_t& len) {
  len = 0;
  size_t pl = 0;
  if (cmd.type == MsgType::Velocity) {
    if (cmd.count < 0 || cmd.count > kMaxMotors) return EncodeStatus::BadCount;
    pl = 1 + 4 * static_cast<size_t>(cmd.count);
  } else if (!isCommandType(static_cast<uint8_t>(cmd.type))) {
    return EncodeStatus::BadCount;
  }
  if (cap < kHeaderSize + pl + kCrcSize) return EncodeStatus::BufferTooSmall;
  if (cmd.type == MsgType::Velocity) {
    uint8_t* p = out + kHeaderSize;
    p[0] = static_cast<uint8_t>(cmd.count);
    for (int i = 0; i < cmd.count; ++i) {
      int32_t c;
      if (!std::isfinite(cmd.velocity[i])) return EncodeStatus::NonFinite;
      if (!toI32(cmd.velocity[i], kVelocityScale, c)) return EncodeStatus::OutOfRange;
      put32(p + 1 + 4 * i, static_cast<uint32_t>(c));
    }
  }
  return finishFrame(cmd.type, cmd.seq, pl, out, cap, len);
}

EncodeStatus encodeState(const DeviceState& st, uint8_t seq, uint8_t* out, size_t cap, size_t& len) {
  len = 0;
  if (st.motor_count < 0 || st.motor_count > kMaxMotors || st.imu_count < 0 || st.imu_count > kMaxImus)
    return EncodeStatus::BadCount;
  const size_t pl = kStateHeaderSize + st.motor_count * kMotorRecordSize + st.imu_count * kImuRecordSize;
  if (cap < kHeaderSize + pl + kCrcSize) return EncodeStatus::BufferTooSmall;
  uint8_t* p = out + kHeaderSize;
  put32(p, st.device_time_us);
  p[4] = st.echo_seq;
  p[5] = st.flags;
  p[6] = static_cast<uint8_t>(st.motor_count);
  p[7] = static_cast<uint8_t>(st.imu_count);
  p += kStateHeaderSize;
  for (int i = 0; i < st.motor_count; ++i, p += kMotorRecordSize) {
    put32(p, static_cast<uint32_t>(st.motors[i].encoder));
    put32(p + 4, static_cast<uint32_t>(toI32Clamped(st.motors[i].speed, kSpeedScale)));
    put16(p + 8, st.motors[i].status);
  }
  for (int k = 0; k < st.imu_count; ++k, p += kImuRecordSize) {
    const ImuRecord& m = st.imus[k];
    p[0] = m.counter;
    p[1] = m.flags;
    const double v[7] = {m.qw, m.qx, m.qy, m.qz, m.wx, m.wy, m.wz};
    for (int j = 0; j < 7; ++j)
      put16(p + 2 + 2 * j, static_cast<uint16_t>(toI16Clamped(v[j], j < 4 ? kQuatScale : kRateScale)));
  }
  return finishFrame(MsgType::State, seq, pl, out, cap, len);
}

bool decodeCommand(MsgType type, uint8_t seq, const uint8_t* payload, size_t n, HostCommand& cmd) {
  if (!isCommandType(static_cast<uint8_t>(type))) return false;
  cmd.type = type;
  cmd.seq = seq;
  cmd.count = 0;
  if (type != MsgType::Velocity) return n == 0;
  if (n < 1) return false;
  const int count = payload[0];
  if (count > kMaxMotors || n != 1 + 4 * static_cast<size_t>(count)) return false;
  cmd.count = count;
  for (int i = 0; i < count; ++i)
    cmd.velocity[i] = static_cast<int32_t>(get32(payload + 1 + 4 * i)) * kVelocityScale;
  return true;
}

bool decodeState(const uint8_t* p, size_t n, DeviceState& st) {
  if (n < kStateHeaderSize) return false;
  const int mc = p[6], ic = p[7];
  if (mc > kMaxMotors || ic > kMaxImus) return false;
  if (n != kStateHeaderSize + mc * kMotorRecordSize + ic * kImuRecordSize) return false;
  st.device_time_us = get32(p);
  st.echo_seq = p[4];
  st.flags = p[5];
  st.motor_count = mc;
  st.imu_count = ic;
  p += kStateHeaderSize;
  for (int i = 0; i < mc; ++i, p += kMotorRecordSize) {
    st.motors[i].encoder = static_cast<int32_t>(get32(p));
    st.motors[i].speed = static_cast<int32_t>(get32(p + 4)) * kSpeedScale;
    st.motors[i].status = get16(p + 8);
  }
  for (int k = 0; k < ic; ++k, p += kImuRecordSize) {
    ImuRecord& m = st.imus[k];
    m.counter = p[0];
    m.flags = p[1];
    double v[7];
    for (int j = 0; j < 7; ++j)
      v[j] = static_cast<int16_t>(get16(p + 2 + 2 * j)) * (j < 4 ? kQuatScale : kRateScale);
    m.qw = v[0], m.qx = v[1], m.qy = v[2], m.qz = v[3], m.wx = v[4], m.wy = v[5], m.wz = v[6];
  }
  return true;
}

// ---------------------------------------------------------------------------------------------------------------
// FrameParser
// ---------------------------------------------------------------------------------------------------------------
size_t FrameParser::push(const uint8_t* data, size_t n) {
  const size_t take = std::min(n, buf_.size() - size_);
  std::memcpy(buf_.data() + size_, data, take);
  size_ += take;
  return take;
}

void FrameParser::discard(size_t n) {
  n = std::min(n, size_);
  std::memmove(buf_.data(), buf_.data() + n, size_ - n);
  size_ -= n;
}

bool FrameParser::next(Frame& frame) {
  for (;;) {
    // Find the sync pattern; bytes before it are garbage. A lone trailing 0xA5 may be the start of a frame.
    size_t i = 0;
    while (i < size_ && !(buf_[i] == kSync0 && (i + 1 == size_ || buf_[i + 1] == kSync1))) ++i;
    if (i > 0) {
      counters_.garbage_bytes += i;
      discard(i);
    }
    if (size_ < kHeaderSize) return false;
    const size_t len = get16(buf_.data() + 4);
    if (len > kMaxPayload) {
      ++counters_.bad_length;
      discard(1);  // resync from the next byte
      continue;
    }
    const size_t total = kHeaderSize + len + kCrcSize;
    if (size_ < total) return false;  // wait for the rest; never read past what we hold
    const uint16_t want = get16(buf_.data() + kHeaderSize + len);
    if (crc16(buf_.data() + 2, 4 + len) != want) {
      ++counters_.bad_crc;
      discard(1);
      continue;
    }
    frame.type = static_cast<MsgType>(buf_[2]);
    frame.seq = buf_[3];
    std::memcpy(payload_.data(), buf_.data() + kHeaderSize, len);
    frame.payload = payload_.data();
    frame.length = len;
    discard(total);
    ++counters_.frames;
    return true;
  }
}

// ---------------------------------------------------------------------------------------------------------------
// CAN
// ---------------------------------------------------------------------------------------------------------------
int encodeCanCommand(const HostCommand& cmd, CanFrame* out, int cap) {
  if (cap < 1) return -1;
  switch (cmd.type) {
    case MsgType::EStop:
      out[0] = CanFrame{can_id::kEStop, 0, {}};
      return 1;
    case MsgType::Enable:
    case MsgType::Disable:
    case MsgType::Heartbeat:
    case MsgType::ClearFaults:
      out[0] = CanFrame{can_id::kControl, 2, {}};
      out[0].data[0] = static_cast<uint8_t>(cmd.type);
      out[0].data[1] = cmd.seq;
      return 1;
    case MsgType::Velocity: {
      if (cmd.count < 1 || cmd.count > kMaxMotors) return -1;
      const int groups = (cmd.count + 1) / 2;
      if (cap < groups + 1) return -1;
      for (int g = 0; g < groups; ++g) {
        CanFrame& f = out[g];
        f = CanFrame{can_id::kVelocityBase + static_cast<uint32_t>(g), 0, {}};
        for (int j = 0; j < 2 && 2 * g + j < cmd.count; ++j) {
          int32_t c;
          if (!toI32(cmd.velocity[2 * g + j], kVelocityScale, c)) return -1;
          put32(f.data.data() + 4 * j, static_cast<uint32_t>(c));
          f.dlc = static_cast<uint8_t>(4 * (j + 1));
        }
      }
      CanFrame& c = out[groups];
      c = CanFrame{can_id::kVelocityCommit, 2, {}};
      c.data[0] = cmd.seq;
      c.data[1] = static_cast<uint8_t>(cmd.count);
      return groups + 1;
    }
    case MsgType::State:
      return -1;
  }
  return -1;
}

int encodeCanState(const DeviceState& st, CanFrame* out, int cap) {
  if (st.motor_count < 0 || st.motor_count > kMaxMotors || st.imu_count < 0 || st.imu_count > kMaxImus) return -1;
  const int n = st.motor_count + 2 * st.imu_count + 1;
  if (cap < n) return -1;
  int k = 0;
  for (int i = 0; i < st.motor_count; ++i) {
    CanFrame& f = out[k++];
    f = CanFrame{can_id::kMotorBase + static_cast<uint32_t>(i), 8, {}};
    put32(f.data.data(), static_cast<uint32_t>(st.motors[i].encoder));
    put16(f.data.data() + 4, static_cast<uint16_t>(toI16Clamped(st.motors[i].speed, kCanSpeedScale)));
    put16(f.data.data() + 6, st.motors[i].status);
  }
  for (int j = 0; j < st.imu_count; ++j) {
    const ImuRecord& m = st.imus[j];
    CanFrame& q = out[k++];
    q = CanFrame{can_id::kImuQuatBase + 2 * static_cast<uint32_t>(j), 8, {}};
    const double qv[4] = {m.qw, m.qx, m.qy, m.qz};
    for (int c = 0; c < 4; ++c) put16(q.data.data() + 2 * c, static_cast<uint16_t>(toI16Clamped(qv[c], kQuatScale)));
    CanFrame& r = out[k++];
    r = CanFrame{can_id::kImuRateBase + 2 * static_cast<uint32_t>(j), 8, {}};
    const double rv[3] = {m.wx, m.wy, m.wz};
    for (int c = 0; c < 3; ++c) put16(r.data.data() + 2 * c, static_cast<uint16_t>(toI16Clamped(rv[c], kRateScale)));
    r.data[6] = m.counter;
    r.data[7] = m.flags;
  }
  CanFrame& e = out[k++];
  e = CanFrame{can_id::kStateEnd, 8, {}};
  put32(e.data.data(), st.device_time_us);
  e.data[4] = st.echo_seq;
  e.data[5] = st.flags;
  e.data[6] = static_cast<uint8_t>(st.motor_count);
  e.data[7] = static_cast<uint8_t>(st.imu_count);
  return k;
}

void CanStateAssembler::reset() {
  motor_seen_ = quat_seen_ = rate_seen_ = 0;
}

bool CanStateAssembler::feed(const CanFrame& f, DeviceState& out) {
  const uint32_t id = f.id;
  if (id >= can_id::kMotorBase && id < can_id::kMotorBase + kMaxMotors) {
    if (f.dlc != 8) return ++counters_.bad_frames, false;
    const int i = static_cast<int>(id - can_id::kMotorBase);
    st_.motors[i].encoder = static_cast<int32_t>(get32(f.data.data()));
    st_.motors[i].speed = static_cast<int16_t>(get16(f.data.data() + 4)) * kCanSpeedScale;
    st_.motors[i].status = get16(f.data.data() + 6);
    motor_seen_ |= 1u << i;
    return false;
  }
  if (id >= can_id::kImuQuatBase && id < can_id::kImuQuatBase + 2 * kMaxImus) {
    if (f.dlc != 8) return ++counters_.bad_frames, false;
    const int k = static_cast<int>((id - can_id::kImuQuatBase) / 2);
    ImuRecord& m = st_.imus[k];
    const uint8_t* d = f.data.data();
    if ((id - can_id::kImuQuatBase) % 2 == 0) {
      m.qw = static_cast<int16_t>(get16(d)) * kQuatScale;
      m.qx = static_cast<int16_t>(get16(d + 2)) * kQuatScale;
      m.qy = static_cast<int16_t>(get16(d + 4)) * kQuatScale;
      m.qz = static_cast<int16_t>(get16(d + 6)) * kQuatScale;
      quat_seen_ |= 1u << k;
    } else {
      m.wx = static_cast<int16_t>(get16(d)) * kRateScale;
      m.wy = static_cast<int16_t>(get16(d + 2)) * kRateScale;
      m.wz = static_cast<int16_t>(get16(d + 4)) * kRateScale;
      m.counter = d[6];
      m.flags = d[7];
      rate_seen_ |= 1u << k;
    }
    return false;
  }
  if (id == can_id::kStateEnd) {
    if (f.dlc != 8) return ++counters_.bad_frames, false;
    const int mc = f.data[6], ic = f.data[7];
    const uint32_t mneed = mc >= 32 ? 0xFFFFFFFFu : ((1u << mc) - 1), ineed = ic >= 32 ? 0xFFFFFFFFu : ((1u << ic) - 1);
    const bool ok = mc <= kMaxMotors && ic <= kMaxImus && (motor_seen_ & mneed) == mneed &&
                    (quat_seen_ & ineed) == ineed && (rate_seen_ & ineed) == ineed;
    reset();
    if (!ok) return ++counters_.incomplete, false;
    st_.device_time_us = get32(f.data.data());
    st_.echo_seq = f.data[4];
    st_.flags = f.data[5];
    st_.motor_count = mc;
    st_.imu_count = ic;
    out = st_;
    ++counters_.states;
    return true;
  }
  ++counters_.bad_frames;
  return false;
}

bool CanCommandAssembler::feed(const CanFrame& f, HostCommand& out) {
  if (f.id == can_id::kEStop) {
    out.type = MsgType::EStop;
    out.count = 0;
    return true;
  }
  if (f.id == can_id::kControl) {
    if (f.dlc != 2 || !isCommandType(f.data[0]) || f.data[0] == static_cast<uint8_t>(MsgType::Velocity) ||
        f.data[0] == static_cast<uint8_t>(MsgType::EStop))
      return ++bad_, false;
    out.type = static_cast<MsgType>(f.data[0]);
    out.seq = f.data[1];
    out.count = 0;
    return true;
  }
  if (f.id >= can_id::kVelocityBase && f.id < can_id::kVelocityBase + kMaxMotors / 2) {
    if (f.dlc != 4 && f.dlc != 8) return ++bad_, false;
    const int g = static_cast<int>(f.id - can_id::kVelocityBase);
    for (int j = 0; j < f.dlc / 4; ++j) {
      staged_[2 * g + j] = static_cast<int32_t>(get32(f.data.data() + 4 * j)) * kVelocityScale;
      staged_mask_ |= 1u << (2 * g + j);
    }
    return false;
  }
  if (f.id == can_id::kVelocityCommit) {
    const int count = f.dlc == 2 ? f.data[1] : -1;
    const uint32_t need = (count > 0 && count <= kMaxMotors) ? ((1u << count) - 1) : 0;
    const bool ok = need != 0 && (staged_mask_ & need) == need;
    staged_mask_ = 0;
    if (!ok) return ++bad_, false;
    out.type = MsgType::Velocity;
    out.seq = f.data[0];
    out.count = count;
    for (int i = 0; i < count; ++i) out.velocity[i] = staged_[i];
    return true;
  }
  ++bad_;
  return false;
}

}  // namespace protocol
}  // namespace continuum_avoidance
