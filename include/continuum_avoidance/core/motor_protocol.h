#pragma once
/// \file motor_protocol.h
/// \brief The binary protocol between the host and the prototype's motor/IMU microcontroller (doc/motor_protocol.md):
/// serial framing with CRC-16, a streaming parser that resynchronises after garbage, and the classic-CAN mapping.
///
/// Serial frame (all multi-byte fields little-endian):
///
///     0xA5 0x5A | type u8 | seq u8 | length u16 (payload bytes, <= kMaxPayload) | payload | crc u16
///
/// CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, xorout 0) over type..payload; crc16("123456789")
/// is 0x29B1. Values on the wire are fixed point (NaN cannot be encoded; the encoder refuses non-finite input).
/// No function here allocates or throws.

#include <array>
#include <cstddef>
#include <cstdint>

namespace continuum_avoidance {
namespace protocol {

constexpr uint8_t kSync0 = 0xA5, kSync1 = 0x5A;
constexpr size_t kHeaderSize = 6;       ///< sync(2) type(1) seq(1) length(2)
constexpr size_t kCrcSize = 2;
constexpr int kMaxMotors = 16;          ///< motors per device (the prototype has 12)
constexpr int kMaxImus = 8;             ///< IMUs per device (the prototype has 3, one per end disk)
constexpr size_t kMotorRecordSize = 10;  ///< encoder i32, speed i32, status u16
constexpr size_t kImuRecordSize = 16;    ///< counter u8, flags u8, quaternion 4 x i16, rate 3 x i16
constexpr size_t kStateHeaderSize = 8;   ///< time u32, echo_seq u8, flags u8, motor count u8, imu count u8
constexpr size_t kMaxPayload = kStateHeaderSize + kMaxMotors * kMotorRecordSize + kMaxImus * kImuRecordSize;  // 296
constexpr size_t kMaxFrame = kHeaderSize + kMaxPayload + kCrcSize;

constexpr double kVelocityScale = 1e-5;      ///< velocity command unit on the wire [rad/s] (i32)
constexpr double kSpeedScale = 1e-5;         ///< measured motor speed unit [rad/s] (i32)
constexpr double kQuatScale = 1.0 / 16384;   ///< quaternion component unit (i16)
constexpr double kRateScale = 1e-3;          ///< IMU angular rate unit [rad/s] (i16, +-32.767 rad/s)

/// \brief Message types. Host -> device are < 0x80, device -> host >= 0x80.
enum class MsgType : uint8_t {
  Velocity = 0x01,     ///< payload: count u8, count x i32 velocity [1e-5 rad/s]
  Enable = 0x02,       ///< empty payload
  Disable = 0x03,      ///< empty payload
  EStop = 0x04,        ///< empty payload; latches on the device until ClearFaults
  Heartbeat = 0x05,    ///< empty payload; keeps the device watchdog alive while not commanding
  ClearFaults = 0x06,  ///< empty payload; clears the e-stop latch and motor error bits that are no longer active
  State = 0x81,        ///< device state (see DeviceState)
};

/// \brief Name of a message type ("velocity", ..., "unknown").
const char* msgTypeName(MsgType t);

/// \brief Device flags in DeviceState::flags.
enum DeviceFlag : uint8_t {
  kDevEnabled = 0x01,          ///< motors are enabled (following velocity commands)
  kDevEStopLatched = 0x02,     ///< e-stop received and latched
  kDevWatchdogTripped = 0x04,  ///< no command for the watchdog period: the device disabled itself
  kDevFault = 0x08,            ///< at least one motor reports an error bit
};

/// \brief Per-motor status bits in MotorState::status. Bits 0..7 are errors (stop everything), 8..15 information.
enum MotorStatusBit : uint16_t {
  kMotorOvercurrent = 0x0001,
  kMotorEncoderFault = 0x0002,
  kMotorDriverFault = 0x0004,
  kMotorOvertemp = 0x0008,
  kMotorErrorMask = 0x00FF,
  kMotorTendonSlack = 0x0100,  ///< information: the tendon is slack (not an error)
  kMotorSpeedLimit = 0x0200,   ///< information: the command was clipped to the device's speed limit
};

/// \brief IMU flags in ImuRecord::flags.
enum ImuFlag : uint8_t {
  kImuValid = 0x01,  ///< the device read this IMU successfully at least once
};

/// \brief A host -> device message.
struct HostCommand {
  MsgType type = MsgType::Heartbeat;
  uint8_t seq = 0;  ///< frame sequence number (the device echoes the last one it accepted)
  int count = 0;    ///< number of motors in `velocity` (Velocity only)
  std::array<double, kMaxMotors> velocity{};  ///< motor velocity commands [rad/s] (Velocity only)
};

/// \brief One motor as reported by the device.
struct MotorState {
  int32_t encoder = 0;   ///< encoder position [counts] (zero at power-on / homing: the straight pose)
  double speed = 0.0;    ///< motor speed [rad/s]
  uint16_t status = 0;   ///< MotorStatusBit
};

/// \brief One end-disk IMU as reported by the device.
struct ImuRecord {
  uint8_t counter = 0;  ///< incremented by the device at every new reading (a frozen counter = silent IMU)
  uint8_t flags = 0;    ///< ImuFlag
  double qw = 1, qx = 0, qy = 0, qz = 0;  ///< orientation of the end disk in the world (base-aligned) frame
  double wx = 0, wy = 0, wz = 0;          ///< angular velocity in the IMU (end disk) frame [rad/s]
};

/// \brief A device -> host state frame.
struct DeviceState {
  uint32_t device_time_us = 0;  ///< device clock [us] (wraps)
  uint8_t echo_seq = 0;         ///< seq of the last host frame the device accepted
  uint8_t flags = 0;            ///< DeviceFlag
  int motor_count = 0;
  int imu_count = 0;
  std::array<MotorState, kMaxMotors> motors{};
  std::array<ImuRecord, kMaxImus> imus{};
};

/// \brief CRC-16/CCITT-FALSE of `n` bytes (poly 0x1021, init 0xFFFF).
uint16_t crc16(const uint8_t* data, size_t n, uint16_t crc = 0xFFFF);

/// \brief Why an encode call failed.
enum class EncodeStatus { Ok, BufferTooSmall, BadCount, NonFinite, OutOfRange };
const char* encodeStatusName(EncodeStatus s);

/// \brief Writes the frame for `cmd` to `out` (capacity `cap`), sets `len`. Non-finite or out-of-range
/// (> 21474 rad/s) velocities are refused, never clamped into a number.
EncodeStatus encodeCommand(const HostCommand& cmd, uint8_t* out, size_t cap, size_t& len);
/// \brief Writes the frame for a device state (device side); quaternion and rates are clamped to the i16 range.
EncodeStatus encodeState(const DeviceState& st, uint8_t seq, uint8_t* out, size_t cap, size_t& len);

/// \brief Decodes a command payload of a verified frame (false if the payload does not match its type).
bool decodeCommand(MsgType type, uint8_t seq, const uint8_t* payload, size_t n, HostCommand& cmd);
/// \brief Decodes a State payload of a verified frame (false on a size mismatch or counts over the limits).
bool decodeState(const uint8_t* payload, size_t n, DeviceState& st);

/// \brief Parser counters (monotonic).
struct ParserCounters {
  uint64_t frames = 0;           ///< frames with a good CRC delivered
  uint64_t bad_crc = 0;          ///< frames dropped for a CRC mismatch
  uint64_t bad_length = 0;       ///< headers dropped for a length over kMaxPayload
  uint64_t garbage_bytes = 0;    ///< bytes skipped while looking for the sync pattern
};

/// \brief A verified frame as returned by FrameParser (payload points into the parser; valid until the next push).
struct Frame {
  MsgType type;
  uint8_t seq;
  const uint8_t* payload;
  size_t length;
};

/// \brief Streaming frame parser with a fixed buffer of kMaxFrame bytes.
///
/// Feed bytes as they arrive with push(); call next() until it returns false to get every complete verified frame.
/// After garbage it searches for the sync pattern; a bad CRC or an oversize length drops only the first sync byte and
/// searches again from the next byte, so a frame hidden inside garbage is still found. It never reads past the bytes
/// it holds, whatever the length field says.
class FrameParser {
 public:
  /// \brief Appends up to `n` bytes; returns how many were consumed (fewer only if the buffer is full: call next()).
  size_t push(const uint8_t* data, size_t n);
  /// \brief Extracts the next verified frame, if any.
  bool next(Frame& frame);
  /// \brief Drops all buffered bytes (e.g. after a reconnect).
  void reset() { size_ = 0; }
  const ParserCounters& counters() const { return counters_; }
  /// \brief Bytes currently buffered.
  size_t buffered() const { return size_; }

 private:
  void discard(size_t n);
  std::array<uint8_t, kMaxFrame> buf_{};
  std::array<uint8_t, kMaxPayload> payload_{};
  size_t size_ = 0;
  ParserCounters counters_;
};

// ---------------------------------------------------------------------------------------------------------------
// Classic CAN mapping (11-bit identifiers, 8 data bytes at most). See doc/motor_protocol.md for the table.
// ---------------------------------------------------------------------------------------------------------------

/// \brief A classic CAN frame independent of the OS headers.
struct CanFrame {
  uint32_t id = 0;  ///< 11-bit identifier
  uint8_t dlc = 0;  ///< data length 0..8
  std::array<uint8_t, 8> data{};
};

namespace can_id {
constexpr uint32_t kEStop = 0x010;       ///< host -> device, dlc 0 (highest priority of the host frames)
constexpr uint32_t kControl = 0x020;     ///< host -> device: data[0] = MsgType (enable/disable/heartbeat/clear), data[1] = seq
constexpr uint32_t kVelocityBase = 0x100;  ///< + g: velocities of motors 2g, 2g+1 (2 x i32), data[..] dlc 8 (4 if one motor)
constexpr uint32_t kVelocityCommit = 0x180;  ///< host -> device: data[0] = seq, data[1] = motor count: apply the velocities
constexpr uint32_t kMotorBase = 0x200;   ///< + i: motor i state: encoder i32, speed i16 [0.01 rad/s], status u16
constexpr uint32_t kImuQuatBase = 0x300;  ///< + 2k: IMU k quaternion 4 x i16
constexpr uint32_t kImuRateBase = 0x301;  ///< + 2k: IMU k rates 3 x i16, counter u8, flags u8
constexpr uint32_t kStateEnd = 0x380;     ///< device time u32, echo_seq u8, flags u8, motor count u8, imu count u8
}  // namespace can_id
constexpr double kCanSpeedScale = 0.01;  ///< motor speed unit in CAN motor frames [rad/s] (i16)

/// \brief Frames for one host command (at most kMaxMotors / 2 + 1 frames). Returns the number written, or -1 if
/// the command cannot be encoded (non-finite or out of range velocity, bad count, `cap` too small).
int encodeCanCommand(const HostCommand& cmd, CanFrame* out, int cap);
/// \brief Frames for one device state (device side). Returns the number written or -1.
int encodeCanState(const DeviceState& st, CanFrame* out, int cap);

/// \brief Counters of the CAN state assembler.
struct CanCounters {
  uint64_t states = 0;        ///< complete states delivered
  uint64_t incomplete = 0;    ///< state-end frames received before every part of the state
  uint64_t bad_frames = 0;    ///< frames with an unknown id or a wrong dlc
};

/// \brief Assembles device states from CAN frames: the state-end frame completes a state if every motor and IMU frame
/// named by its counts arrived since the previous state-end.
class CanStateAssembler {
 public:
  /// \brief Feeds one frame; returns true and fills `out` when a state is complete.
  bool feed(const CanFrame& f, DeviceState& out);
  const CanCounters& counters() const { return counters_; }
  void reset();

 private:
  DeviceState st_;
  uint32_t motor_seen_ = 0, quat_seen_ = 0, rate_seen_ = 0;
  CanCounters counters_;
};

/// \brief Device side: assembles host commands from CAN frames (velocity frames are staged until the commit frame).
class CanCommandAssembler {
 public:
  /// \brief Feeds one frame; returns true and fills `out` when a command is complete.
  bool feed(const CanFrame& f, HostCommand& out);
  uint64_t badFrames() const { return bad_; }

 private:
  std::array<double, kMaxMotors> staged_{};
  uint32_t staged_mask_ = 0;
  uint64_t bad_ = 0;
};

}  // namespace protocol
}  // namespace continuum_avoidance
