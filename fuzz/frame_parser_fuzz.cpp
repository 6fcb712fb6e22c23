// libFuzzer target for the serial frame parser and the payload decoders (and the CAN assemblers).
// Build and run: scripts/run_fuzz.sh (clang-14, -fsanitize=fuzzer,address,undefined).
// Invariants checked (a violation traps): the parser never holds more than kMaxFrame bytes, never returns a payload
// longer than kMaxPayload, every byte pushed is accounted for, and a decoded state re-encodes into a frame that
// parses back to the same state.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "continuum_avoidance/core/motor_protocol.h"

using namespace continuum_avoidance::protocol;

namespace {
void check(bool ok) {
  if (!ok) __builtin_trap();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  // The first byte picks the read size, as a serial port delivers arbitrary chunks.
  const size_t chunk = 1 + data[0] % 64;
  FrameParser p;
  size_t off = 1, frames = 0;
  while (off < size) {
    const size_t n = size - off < chunk ? size - off : chunk;
    size_t used = 0;
    while (used < n) {
      used += p.push(data + off + used, n - used);
      check(p.buffered() <= kMaxFrame);
      Frame f;
      while (p.next(f)) {
        ++frames;
        check(f.length <= kMaxPayload);
        DeviceState st;
        if (f.type == MsgType::State && decodeState(f.payload, f.length, st)) {
          uint8_t buf[kMaxFrame];
          size_t len = 0;
          check(encodeState(st, f.seq, buf, sizeof buf, len) == EncodeStatus::Ok);
          FrameParser q;
          q.push(buf, len);
          Frame g;
          check(q.next(g));
          DeviceState st2;
          check(decodeState(g.payload, g.length, st2));
          check(st2.motor_count == st.motor_count && st2.imu_count == st.imu_count && st2.echo_seq == st.echo_seq);
          for (int i = 0; i < st.motor_count; ++i) check(st2.motors[i].encoder == st.motors[i].encoder);
        }
        HostCommand c;
        decodeCommand(f.type, f.seq, f.payload, f.length, c);
        check(c.count >= 0 && c.count <= kMaxMotors);
      }
    }
    off += n;
  }
  const ParserCounters& k = p.counters();
  (void)frames;
  check(k.frames <= size / (kHeaderSize + kCrcSize) + 1);
  // CAN: every 11 bytes are one frame (id 2 bytes, dlc 1, data 8).
  CanStateAssembler sa;
  CanCommandAssembler ca;
  for (size_t i = 1; i + 11 <= size; i += 11) {
    CanFrame f;
    f.id = (static_cast<uint32_t>(data[i]) | (static_cast<uint32_t>(data[i + 1]) << 8)) & 0x7FF;
    f.dlc = data[i + 2] % 9;
    std::memcpy(f.data.data(), data + i + 3, 8);
    DeviceState st;
    if (sa.feed(f, st)) check(st.motor_count <= kMaxMotors && st.imu_count <= kMaxImus);
    HostCommand c;
    if (ca.feed(f, c)) check(c.count >= 0 && c.count <= kMaxMotors);
  }
  return 0;
}
