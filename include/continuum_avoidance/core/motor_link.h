#pragma once
/// \file motor_link.h
/// \brief Transports between the host and the motor/IMU device behind one narrow interface (cf. ros_control's
/// RobotHW and its test Diffbot): serial (termios, raw), SocketCAN (classic frames) and an in-memory fake.
///
/// A link only moves typed messages (protocol::HostCommand out, protocol::DeviceState in); the safety logic lives in
/// MotorDriver. send() and receive() never block and never throw; open() may take a few milliseconds.

#include <cstdint>
#include <deque>
#include <memory>
#include <string>

#include "continuum_avoidance/core/motor_protocol.h"

namespace continuum_avoidance {

/// \brief Result of a link operation.
enum class LinkStatus {
  Ok,
  NotOpen,      ///< the link is closed (open() was not called or failed, or the link was lost)
  OpenFailed,   ///< open() failed (see lastError())
  Lost,         ///< the transport failed (hang-up, I/O error, bus-off): close() and reopen
  EncodeError,  ///< the command could not be encoded (non-finite or out-of-range value): nothing was sent
  WouldBlock,   ///< the OS buffer is full: nothing (or only part, counted) was sent
};
const char* linkStatusName(LinkStatus s);

/// \brief Link counters (monotonic over the link's life, across reconnects).
struct LinkCounters {
  uint64_t frames_sent = 0;
  uint64_t bytes_sent = 0;
  uint64_t bytes_received = 0;
  uint64_t states_received = 0;
  uint64_t corrupt_frames = 0;   ///< bad CRC, bad length, undecodable payload, incomplete CAN state, bad CAN frames
  uint64_t garbage_bytes = 0;    ///< bytes skipped while resynchronising (serial)
  uint64_t unexpected_frames = 0;  ///< verified frames of a host -> device type (a loop-back or a confused device)
  uint64_t send_failures = 0;
  uint64_t opens = 0;
};

/// \brief The transport interface used by MotorDriver.
class MotorLink {
 public:
  virtual ~MotorLink() = default;
  /// \brief Opens the transport (and discards anything buffered from before).
  virtual LinkStatus open() = 0;
  /// \brief Closes the transport; safe to call when closed.
  virtual void close() = 0;
  virtual bool isOpen() const = 0;
  /// \brief Sends one command without blocking.
  virtual LinkStatus send(const protocol::HostCommand& cmd) = 0;
  /// \brief Reads everything available without blocking; `latest` receives the newest complete state and `count`
  /// the number of states decoded (0: `latest` untouched). Lost means the transport failed.
  virtual LinkStatus receive(protocol::DeviceState& latest, int& count) = 0;
  virtual const LinkCounters& counters() const = 0;
  /// \brief Human-readable description ("serial /dev/ttyUSB0 @ 1000000", "can can0", "fake").
  virtual std::string describe() const = 0;
  /// \brief The last OS error text (empty if none).
  virtual const std::string& lastError() const = 0;
};

/// \brief Serial link options.
struct SerialLinkOptions {
  std::string port;     ///< device path, e.g. /dev/ttyUSB0 or the simulator's pty link
  int baud = 1000000;   ///< baud rate [bit/s]; one of the standard termios rates (ignored by a pty)
};

/// \brief Returns true if `baud` is a rate termios supports.
bool isSupportedBaud(int baud);

/// \brief Serial transport: termios raw 8N1, no flow control, non-blocking, buffers flushed at open.
class SerialLink : public MotorLink {
 public:
  explicit SerialLink(SerialLinkOptions opt);
  ~SerialLink() override;
  LinkStatus open() override;
  void close() override;
  bool isOpen() const override { return fd_ >= 0; }
  LinkStatus send(const protocol::HostCommand& cmd) override;
  LinkStatus receive(protocol::DeviceState& latest, int& count) override;
  const LinkCounters& counters() const override { return counters_; }
  std::string describe() const override;
  const std::string& lastError() const override { return error_; }
  /// \brief The file descriptor (-1 when closed), for poll()/select() integration and tests.
  int fd() const { return fd_; }
  const protocol::ParserCounters& parserCounters() const { return parser_.counters(); }

 private:
  void syncParserCounters();
  SerialLinkOptions opt_;
  int fd_ = -1;
  protocol::FrameParser parser_;
  protocol::ParserCounters last_parser_;
  LinkCounters counters_;
  std::string error_;
};

/// \brief SocketCAN link options.
struct CanLinkOptions {
  std::string interface;  ///< CAN interface name, e.g. can0 or vcan0
};

/// \brief SocketCAN transport (classic CAN, raw socket). Error frames and bus-off are reported as Lost.
class CanLink : public MotorLink {
 public:
  explicit CanLink(CanLinkOptions opt);
  ~CanLink() override;
  LinkStatus open() override;
  void close() override;
  bool isOpen() const override { return fd_ >= 0; }
  LinkStatus send(const protocol::HostCommand& cmd) override;
  LinkStatus receive(protocol::DeviceState& latest, int& count) override;
  const LinkCounters& counters() const override { return counters_; }
  std::string describe() const override { return "can " + opt_.interface; }
  const std::string& lastError() const override { return error_; }

 private:
  CanLinkOptions opt_;
  int fd_ = -1;
  protocol::CanStateAssembler assembler_;
  protocol::CanCounters last_can_;
  LinkCounters counters_;
  std::string error_;
};

/// \brief Returns true if the network interface `name` exists (e.g. to skip vcan tests where the kernel lacks vcan).
bool canInterfaceExists(const std::string& name);

/// \brief In-memory link for tests: commands are recorded, states are queued by the test, failures are injected.
class FakeLink : public MotorLink {
 public:
  LinkStatus open() override;
  void close() override { open_ = false; }
  bool isOpen() const override { return open_; }
  LinkStatus send(const protocol::HostCommand& cmd) override;
  LinkStatus receive(protocol::DeviceState& latest, int& count) override;
  const LinkCounters& counters() const override { return counters_; }
  std::string describe() const override { return "fake"; }
  const std::string& lastError() const override { return error_; }

  /// \brief Queues a state to be returned by the next receive().
  void pushState(const protocol::DeviceState& st) { inbox_.push_back(st); }
  /// \brief Every command sent, oldest first.
  std::deque<protocol::HostCommand> sent;
  bool fail_open = false;   ///< open() fails
  bool lose_next = false;   ///< the next send/receive returns Lost (once) and closes the link
  uint64_t open_calls = 0;

 private:
  bool open_ = false;
  std::deque<protocol::DeviceState> inbox_;
  LinkCounters counters_;
  std::string error_;
};

}  // namespace continuum_avoidance
