// Motor protocol: CRC test vector, codec round trips, every corrupt-frame case of the parser, the CAN mapping.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "continuum_avoidance/core/motor_protocol.h"

using namespace continuum_avoidance::protocol;

namespace {
std::vector<uint8_t> frameOf(const HostCommand& c) {
  std::vector<uint8_t> b(kMaxFrame);
  size_t len = 0;
  EXPECT_EQ(encodeCommand(c, b.data(), b.size(), len), EncodeStatus::Ok);
  b.resize(len);
  return b;
}

DeviceState randomState(std::mt19937& rng, int motors = 12, int imus = 3) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  DeviceState s;
  s.device_time_us = rng();
  s.echo_seq = static_cast<uint8_t>(rng());
  s.flags = static_cast<uint8_t>(rng() & 0x0F);
  s.motor_count = motors;
  s.imu_count = imus;
  for (int i = 0; i < motors; ++i) {
    s.motors[i].encoder = static_cast<int32_t>(rng());
    s.motors[i].speed = 100 * U(rng);
    s.motors[i].status = static_cast<uint16_t>(rng());
  }
  for (int k = 0; k < imus; ++k) {
    ImuRecord& m = s.imus[k];
    m.counter = static_cast<uint8_t>(rng());
    m.flags = kImuValid;
    m.qw = U(rng), m.qx = U(rng), m.qy = U(rng), m.qz = U(rng);
    m.wx = 30 * U(rng), m.wy = 30 * U(rng), m.wz = 30 * U(rng);
  }
  return s;
}

std::vector<uint8_t> frameOf(const DeviceState& s, uint8_t seq = 7) {
  std::vector<uint8_t> b(kMaxFrame);
  size_t len = 0;
  EXPECT_EQ(encodeState(s, seq, b.data(), b.size(), len), EncodeStatus::Ok);
  b.resize(len);
  return b;
}

void expectStateNear(const DeviceState& a, const DeviceState& b) {
  ASSERT_EQ(a.motor_count, b.motor_count);
  ASSERT_EQ(a.imu_count, b.imu_count);
  EXPECT_EQ(a.device_time_us, b.device_time_us);
  EXPECT_EQ(a.echo_seq, b.echo_seq);
  EXPECT_EQ(a.flags, b.flags);
  for (int i = 0; i < a.motor_count; ++i) {
    EXPECT_EQ(a.motors[i].encoder, b.motors[i].encoder);
    EXPECT_NEAR(a.motors[i].speed, b.motors[i].speed, kSpeedScale);
    EXPECT_EQ(a.motors[i].status, b.motors[i].status);
  }
  for (int k = 0; k < a.imu_count; ++k) {
    EXPECT_EQ(a.imus[k].counter, b.imus[k].counter);
    EXPECT_NEAR(a.imus[k].qw, b.imus[k].qw, kQuatScale);
    EXPECT_NEAR(a.imus[k].qz, b.imus[k].qz, kQuatScale);
    EXPECT_NEAR(a.imus[k].wy, b.imus[k].wy, kRateScale);
  }
}

/// Feeds `bytes` to a parser in chunks of `chunk` and collects the decoded states.
std::vector<DeviceState> parseAll(FrameParser& p, const std::vector<uint8_t>& bytes, size_t chunk) {
  std::vector<DeviceState> out;
  size_t off = 0;
  while (off < bytes.size()) {
    const size_t n = std::min(chunk, bytes.size() - off);
    size_t used = 0;
    while (used < n) {
      used += p.push(bytes.data() + off + used, n - used);
      Frame f;
      while (p.next(f)) {
        DeviceState s;
        if (f.type == MsgType::State && decodeState(f.payload, f.length, s)) out.push_back(s);
      }
    }
    off += n;
  }
  return out;
}
}  // namespace

TEST(Crc16, CcittFalseTestVector) {
  const char* s = "123456789";
  EXPECT_EQ(crc16(reinterpret_cast<const uint8_t*>(s), 9), 0x29B1);
  EXPECT_EQ(crc16(nullptr, 0), 0xFFFF);
}

TEST(Codec, CommandRoundTripEveryType) {
  const MsgType types[] = {MsgType::Velocity, MsgType::Enable, MsgType::Disable, MsgType::EStop, MsgType::Heartbeat,
                           MsgType::ClearFaults};
  for (MsgType t : types) {
    HostCommand c;
    c.type = t;
    c.seq = 200;
    if (t == MsgType::Velocity) {
      c.count = 12;
      for (int i = 0; i < 12; ++i) c.velocity[i] = 3.21 * (i - 6) + 1e-5 * i;
    }
    const std::vector<uint8_t> b = frameOf(c);
    FrameParser p;
    p.push(b.data(), b.size());
    Frame f;
    ASSERT_TRUE(p.next(f)) << msgTypeName(t);
    HostCommand d;
    ASSERT_TRUE(decodeCommand(f.type, f.seq, f.payload, f.length, d));
    EXPECT_EQ(d.type, t);
    EXPECT_EQ(d.seq, 200);
    EXPECT_EQ(d.count, c.count);
    for (int i = 0; i < c.count; ++i) EXPECT_NEAR(d.velocity[i], c.velocity[i], 0.5 * kVelocityScale);
    EXPECT_FALSE(p.next(f));
  }
}

TEST(Codec, StateRoundTripRandom) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 200; ++trial) {
    const DeviceState s = randomState(rng, trial % (kMaxMotors + 1), trial % (kMaxImus + 1));
    const std::vector<uint8_t> b = frameOf(s);
    FrameParser p;
    p.push(b.data(), b.size());
    Frame f;
    ASSERT_TRUE(p.next(f));
    DeviceState d;
    ASSERT_TRUE(decodeState(f.payload, f.length, d));
    expectStateNear(s, d);
  }
}

TEST(Codec, RefusesNonFiniteAndOutOfRangeVelocities) {
  uint8_t buf[kMaxFrame];
  size_t len = 99;
  HostCommand c;
  c.type = MsgType::Velocity;
  c.count = 12;
  c.velocity[3] = std::nan("");
  EXPECT_EQ(encodeCommand(c, buf, sizeof buf, len), EncodeStatus::NonFinite);
  EXPECT_EQ(len, 0u);
  c.velocity[3] = INFINITY;
  EXPECT_EQ(encodeCommand(c, buf, sizeof buf, len), EncodeStatus::NonFinite);
  c.velocity[3] = 1e6;  // 1e11 counts: does not fit an i32
  EXPECT_EQ(encodeCommand(c, buf, sizeof buf, len), EncodeStatus::OutOfRange);
  c.velocity[3] = 0;
  c.count = kMaxMotors + 1;
  EXPECT_EQ(encodeCommand(c, buf, sizeof buf, len), EncodeStatus::BadCount);
  c.count = 12;
  EXPECT_EQ(encodeCommand(c, buf, 10, len), EncodeStatus::BufferTooSmall);
}

TEST(Codec, DecodeRejectsPayloadSizeMismatch) {
  std::mt19937 rng(5);
  const DeviceState s = randomState(rng);
  std::vector<uint8_t> b = frameOf(s);
  DeviceState d;
  const uint8_t* pl = b.data() + kHeaderSize;
  const size_t n = b.size() - kHeaderSize - kCrcSize;
  EXPECT_TRUE(decodeState(pl, n, d));
  EXPECT_FALSE(decodeState(pl, n - 1, d));
  EXPECT_FALSE(decodeState(pl, 3, d));
  HostCommand c;
  const uint8_t one[1] = {0};
  EXPECT_FALSE(decodeCommand(MsgType::Enable, 0, one, 1, c));  // enable carries no payload
  EXPECT_FALSE(decodeCommand(MsgType::State, 0, one, 0, c));   // not a command
  const uint8_t vel[5] = {2, 0, 0, 0, 0};                      // says 2 motors, carries 1
  EXPECT_FALSE(decodeCommand(MsgType::Velocity, 0, vel, 5, c));
}

TEST(Parser, GarbageBeforeAndBetweenFramesIsSkippedAndCounted) {
  std::mt19937 rng(7);
  std::vector<uint8_t> stream;
  std::vector<DeviceState> sent;
  for (int i = 0; i < 20; ++i) {
    const int g = rng() % 40;
    for (int j = 0; j < g; ++j) stream.push_back(static_cast<uint8_t>(rng()));
    sent.push_back(randomState(rng));
    const std::vector<uint8_t> f = frameOf(sent.back());
    stream.insert(stream.end(), f.begin(), f.end());
  }
  for (size_t chunk : {size_t(1), size_t(7), size_t(64), size_t(4096)}) {
    FrameParser p;
    const std::vector<DeviceState> got = parseAll(p, stream, chunk);
    // Random garbage may contain a false sync, but it can only delay, never lose or forge, a frame.
    ASSERT_EQ(got.size(), sent.size()) << "chunk " << chunk;
    for (size_t i = 0; i < sent.size(); ++i) expectStateNear(sent[i], got[i]);
    EXPECT_GT(p.counters().garbage_bytes, 0u);
  }
}

TEST(Parser, BadCrcIsRejectedCountedAndTheNextFrameFound) {
  std::mt19937 rng(11);
  const DeviceState a = randomState(rng), b = randomState(rng);
  std::vector<uint8_t> fa = frameOf(a), fb = frameOf(b);
  for (size_t pos = 2; pos < fa.size(); pos += 5) {  // corrupt any byte after the sync
    std::vector<uint8_t> s = fa;
    s[pos] ^= 0x10;
    s.insert(s.end(), fb.begin(), fb.end());
    FrameParser p;
    const std::vector<DeviceState> got = parseAll(p, s, s.size());
    ASSERT_EQ(got.size(), 1u) << "corrupt byte " << pos;
    expectStateNear(b, got[0]);
    EXPECT_GE(p.counters().bad_crc + p.counters().bad_length, 1u) << "corrupt byte " << pos;
  }
}

TEST(Parser, HeaderSplitAcrossReads) {
  std::mt19937 rng(13);
  const DeviceState a = randomState(rng);
  const std::vector<uint8_t> f = frameOf(a);
  for (size_t cut = 1; cut < kHeaderSize + 2; ++cut) {
    FrameParser p;
    Frame fr;
    p.push(f.data(), cut);
    EXPECT_FALSE(p.next(fr));
    p.push(f.data() + cut, f.size() - cut);
    ASSERT_TRUE(p.next(fr)) << "cut at " << cut;
    DeviceState d;
    ASSERT_TRUE(decodeState(fr.payload, fr.length, d));
    expectStateNear(a, d);
  }
}

TEST(Parser, OversizeLengthIsRejectedWithoutReadingPastIt) {
  std::mt19937 rng(17);
  const DeviceState b = randomState(rng);
  // A header claiming 60000 payload bytes followed by a good frame: the bogus header is dropped at once.
  std::vector<uint8_t> s = {kSync0, kSync1, 0x81, 0, 0x60, 0xEA};
  const std::vector<uint8_t> fb = frameOf(b);
  s.insert(s.end(), fb.begin(), fb.end());
  FrameParser p;
  const std::vector<DeviceState> got = parseAll(p, s, 3);
  ASSERT_EQ(got.size(), 1u);
  expectStateNear(b, got[0]);
  EXPECT_EQ(p.counters().bad_length, 1u);
}

TEST(Parser, TruncatedFrameWaitsAndIsCompletedLater) {
  std::mt19937 rng(19);
  const std::vector<uint8_t> f = frameOf(randomState(rng));
  FrameParser p;
  Frame fr;
  p.push(f.data(), f.size() - 1);
  EXPECT_FALSE(p.next(fr));
  EXPECT_EQ(p.counters().bad_crc, 0u);
  p.push(f.data() + f.size() - 1, 1);
  EXPECT_TRUE(p.next(fr));
}

TEST(Parser, LengthFieldLargerThanTheDataHeldIsNeverRead) {
  // A plausible length (kMaxPayload) but only a few bytes: next() waits, holds at most kMaxFrame bytes, and a flood of
  // bytes that never completes a valid frame is resynchronised with every byte accounted for.
  std::vector<uint8_t> s = {kSync0, kSync1, 0x81, 0, static_cast<uint8_t>(kMaxPayload & 0xFF),
                            static_cast<uint8_t>(kMaxPayload >> 8), 1, 2, 3};
  FrameParser p;
  Frame fr;
  p.push(s.data(), s.size());
  EXPECT_FALSE(p.next(fr));
  std::vector<uint8_t> filler(2 * kMaxFrame, 0x00);
  const std::vector<DeviceState> got = parseAll(p, filler, 100);
  EXPECT_TRUE(got.empty());
  EXPECT_EQ(p.counters().bad_crc, 1u);
  EXPECT_LE(p.buffered(), kMaxFrame);
  EXPECT_EQ(p.counters().garbage_bytes + p.buffered() + 1, s.size() + filler.size());
}

TEST(Parser, SyncBytesInsidePayloadDoNotConfuseIt) {
  DeviceState s;
  s.motor_count = 2;
  s.imu_count = 0;
  s.motors[0].encoder = static_cast<int32_t>(0x5AA55AA5);
  s.motors[1].encoder = static_cast<int32_t>(0xA55AA55A);
  std::vector<uint8_t> stream = frameOf(s);
  stream.insert(stream.begin(), {kSync0, kSync0, kSync1});  // a false sync before the frame
  FrameParser p;
  const std::vector<DeviceState> got = parseAll(p, stream, 1);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].motors[0].encoder, s.motors[0].encoder);
}

TEST(Can, CommandRoundTrip) {
  HostCommand c;
  c.type = MsgType::Velocity;
  c.seq = 42;
  c.count = 11;  // odd: the last group carries one motor
  for (int i = 0; i < c.count; ++i) c.velocity[i] = 0.37 * i - 2.0;
  CanFrame frames[kMaxMotors / 2 + 1];
  const int n = encodeCanCommand(c, frames, kMaxMotors / 2 + 1);
  ASSERT_EQ(n, 7);
  EXPECT_EQ(frames[5].dlc, 4);
  EXPECT_EQ(frames[6].id, can_id::kVelocityCommit);
  CanCommandAssembler as;
  HostCommand d;
  for (int i = 0; i < n - 1; ++i) EXPECT_FALSE(as.feed(frames[i], d));
  ASSERT_TRUE(as.feed(frames[n - 1], d));
  EXPECT_EQ(d.type, MsgType::Velocity);
  EXPECT_EQ(d.seq, 42);
  ASSERT_EQ(d.count, 11);
  for (int i = 0; i < 11; ++i) EXPECT_NEAR(d.velocity[i], c.velocity[i], kVelocityScale);
  // A commit whose velocity frames did not all arrive is rejected.
  EXPECT_FALSE(as.feed(frames[0], d));
  EXPECT_FALSE(as.feed(frames[n - 1], d));
  EXPECT_EQ(as.badFrames(), 1u);
  // Control frames and the e-stop.
  for (MsgType t : {MsgType::Enable, MsgType::Disable, MsgType::Heartbeat, MsgType::ClearFaults, MsgType::EStop}) {
    HostCommand k;
    k.type = t;
    k.seq = 9;
    ASSERT_EQ(encodeCanCommand(k, frames, 1), 1);
    ASSERT_TRUE(as.feed(frames[0], d));
    EXPECT_EQ(d.type, t);
  }
  EXPECT_EQ(frames[0].id, can_id::kEStop);
  c.velocity[0] = NAN;
  EXPECT_EQ(encodeCanCommand(c, frames, kMaxMotors / 2 + 1), -1);
}

TEST(Can, StateAssemblyAndIncompleteStates) {
  std::mt19937 rng(23);
  const DeviceState s = randomState(rng);
  CanFrame frames[kMaxMotors + 2 * kMaxImus + 1];
  const int n = encodeCanState(s, frames, kMaxMotors + 2 * kMaxImus + 1);
  ASSERT_EQ(n, 12 + 6 + 1);
  for (int i = 0; i < n; ++i) EXPECT_LE(frames[i].dlc, 8);
  CanStateAssembler as;
  DeviceState d;
  for (int i = 0; i < n - 1; ++i) EXPECT_FALSE(as.feed(frames[i], d));
  ASSERT_TRUE(as.feed(frames[n - 1], d));
  EXPECT_EQ(d.motor_count, 12);
  EXPECT_EQ(d.echo_seq, s.echo_seq);
  for (int i = 0; i < 12; ++i) {
    EXPECT_EQ(d.motors[i].encoder, s.motors[i].encoder);
    EXPECT_NEAR(d.motors[i].speed, std::max(-327.67, std::min(327.67, s.motors[i].speed)), kCanSpeedScale);
  }
  EXPECT_NEAR(d.imus[2].qx, s.imus[2].qx, kQuatScale);
  EXPECT_NEAR(d.imus[2].wz, s.imus[2].wz, kRateScale);
  // Missing motor frame 4: the state-end frame does not complete a state.
  for (int i = 0; i < n - 1; ++i)
    if (i != 4) as.feed(frames[i], d);
  EXPECT_FALSE(as.feed(frames[n - 1], d));
  EXPECT_EQ(as.counters().incomplete, 1u);
  // Short frames and unknown identifiers are counted, never decoded.
  CanFrame shortf = frames[0];
  shortf.dlc = 5;
  EXPECT_FALSE(as.feed(shortf, d));
  CanFrame unknown;
  unknown.id = 0x7FF;
  EXPECT_FALSE(as.feed(unknown, d));
  EXPECT_EQ(as.counters().bad_frames, 2u);
  EXPECT_EQ(as.counters().states, 1u);
}
