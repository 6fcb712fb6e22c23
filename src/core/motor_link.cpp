#include "continuum_avoidance/core/motor_link.h"

#include <errno.h>
#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <cstring>

namespace continuum_avoidance {

const char* linkStatusName(LinkStatus s) {
  switch (s) {
    case LinkStatus::Ok: return "ok";
    case LinkStatus::NotOpen: return "not open";
    case LinkStatus::OpenFailed: return "open failed";
    case LinkStatus::Lost: return "link lost";
    case LinkStatus::EncodeError: return "encode error";
    case LinkStatus::WouldBlock: return "would block";
  }
  return "unknown";
}

namespace {
speed_t baudConstant(int baud) {
  switch (baud) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 500000: return B500000;
    case 576000: return B576000;
    case 921600: return B921600;
    case 1000000: return B1000000;
    case 1152000: return B1152000;
    case 1500000: return B1500000;
    case 2000000: return B2000000;
    case 2500000: return B2500000;
    case 3000000: return B3000000;
    case 3500000: return B3500000;
    case 4000000: return B4000000;
    default: return B0;
  }
}
std::string errnoText(const std::string& what) { return what + ": " + std::strerror(errno); }
}  // namespace

bool isSupportedBaud(int baud) { return baudConstant(baud) != B0; }

// ---------------------------------------------------------------------------------------------------------------
// SerialLink
// ---------------------------------------------------------------------------------------------------------------
SerialLink::SerialLink(SerialLinkOptions opt) : opt_(std::move(opt)) {}
SerialLink::~SerialLink() { close(); }

std::string SerialLink::describe() const { return "serial " + opt_.port + " @ " + std::to_string(opt_.baud); }

LinkStatus SerialLink::open() {
  close();
  ++counters_.opens;
  const speed_t sp = baudConstant(opt_.baud);
  if (sp == B0) {
    error_ = "unsupported baud rate " + std::to_string(opt_.baud);
    return LinkStatus::OpenFailed;
  }
  const int fd = ::open(opt_.port.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    error_ = errnoText("open " + opt_.port);
    return LinkStatus::OpenFailed;
  }
  termios t{};
  if (tcgetattr(fd, &t) != 0) {
    error_ = errnoText("tcgetattr " + opt_.port + " (not a serial device?)");
    ::close(fd);
    return LinkStatus::OpenFailed;
  }
  cfmakeraw(&t);
  t.c_cflag |= CLOCAL | CREAD;
  t.c_cflag &= ~(CSTOPB | PARENB | CRTSCTS);
  // VMIN = 1 with O_NONBLOCK: no data reads -1/EAGAIN, so a 0 return means end of file (hang-up). With VMIN = 0
  // Linux returns 0 for "no data" as well, and a pulled cable could not be told from an idle line.
  t.c_cc[VMIN] = 1;
  t.c_cc[VTIME] = 0;
  cfsetispeed(&t, sp);
  cfsetospeed(&t, sp);
  if (tcsetattr(fd, TCSANOW, &t) != 0) {
    error_ = errnoText("tcsetattr " + opt_.port);
    ::close(fd);
    return LinkStatus::OpenFailed;
  }
  tcflush(fd, TCIOFLUSH);  // never act on bytes buffered before this open
  fd_ = fd;
  parser_.reset();
  error_.clear();
  return LinkStatus::Ok;
}

void SerialLink::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  parser_.reset();
}

LinkStatus SerialLink::send(const protocol::HostCommand& cmd) {
  if (fd_ < 0) return LinkStatus::NotOpen;
  uint8_t buf[protocol::kMaxFrame];
  size_t len = 0;
  if (protocol::encodeCommand(cmd, buf, sizeof buf, len) != protocol::EncodeStatus::Ok) {
    ++counters_.send_failures;
    return LinkStatus::EncodeError;
  }
  const ssize_t w = ::write(fd_, buf, len);
  if (w == static_cast<ssize_t>(len)) {
    ++counters_.frames_sent;
    counters_.bytes_sent += len;
    return LinkStatus::Ok;
  }
  ++counters_.send_failures;
  if (w >= 0 || errno == EAGAIN || errno == EWOULDBLOCK) {
    // A partial frame is resynchronised by the device's parser (its CRC fails); count it and go on.
    if (w > 0) counters_.bytes_sent += static_cast<uint64_t>(w);
    return LinkStatus::WouldBlock;
  }
  error_ = errnoText("write " + opt_.port);
  close();
  return LinkStatus::Lost;
}

void SerialLink::syncParserCounters() {
  const protocol::ParserCounters& c = parser_.counters();
  counters_.corrupt_frames += (c.bad_crc - last_parser_.bad_crc) + (c.bad_length - last_parser_.bad_length);
  counters_.garbage_bytes += c.garbage_bytes - last_parser_.garbage_bytes;
  last_parser_ = c;
}

LinkStatus SerialLink::receive(protocol::DeviceState& latest, int& count) {
  count = 0;
  if (fd_ < 0) return LinkStatus::NotOpen;
  uint8_t buf[1024];
  LinkStatus status = LinkStatus::Ok;
  for (int reads = 0; reads < 64; ++reads) {  // bounded: a flooding device cannot starve the control loop
    const ssize_t r = ::read(fd_, buf, sizeof buf);
    if (r == 0) {
      // A pty whose master closed (or a USB adapter unplugged) reads 0 or fails with EIO.
      error_ = "read " + opt_.port + ": end of file (device gone)";
      status = LinkStatus::Lost;
      break;
    }
    if (r < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK) break;
      if (errno == EINTR) continue;
      error_ = errnoText("read " + opt_.port);
      status = LinkStatus::Lost;
      break;
    }
    counters_.bytes_received += static_cast<uint64_t>(r);
    size_t off = 0;
    while (off < static_cast<size_t>(r)) {
      off += parser_.push(buf + off, static_cast<size_t>(r) - off);
      protocol::Frame f;
      while (parser_.next(f)) {
        if (f.type != protocol::MsgType::State) {
          ++counters_.unexpected_frames;
          continue;
        }
        if (protocol::decodeState(f.payload, f.length, latest)) {
          ++count;
          ++counters_.states_received;
        } else {
          ++counters_.corrupt_frames;
        }
      }
    }
    if (static_cast<size_t>(r) < sizeof buf) break;
  }
  syncParserCounters();
  if (status == LinkStatus::Lost) close();
  return status;
}

// ---------------------------------------------------------------------------------------------------------------
// CanLink
// ---------------------------------------------------------------------------------------------------------------
bool canInterfaceExists(const std::string& name) { return !name.empty() && if_nametoindex(name.c_str()) != 0; }

CanLink::CanLink(CanLinkOptions opt) : opt_(std::move(opt)) {}
CanLink::~CanLink() { close(); }

LinkStatus CanLink::open() {
  close();
  ++counters_.opens;
  if (opt_.interface.empty() || opt_.interface.size() >= IFNAMSIZ) {
    error_ = "bad CAN interface name '" + opt_.interface + "'";
    return LinkStatus::OpenFailed;
  }
  const unsigned idx = if_nametoindex(opt_.interface.c_str());
  if (idx == 0) {
    error_ = errnoText("CAN interface " + opt_.interface);
    return LinkStatus::OpenFailed;
  }
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    error_ = errnoText("socket(PF_CAN) for " + opt_.interface + " (no SocketCAN in this kernel?)");
    return LinkStatus::OpenFailed;
  }
  // Only device -> host identifiers, plus error frames (bus-off, controller problems).
  can_filter filters[3] = {{protocol::can_id::kMotorBase, 0x700}, {protocol::can_id::kImuQuatBase, 0x780},
                           {protocol::can_id::kStateEnd, CAN_SFF_MASK}};
  setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, filters, sizeof filters);
  can_err_mask_t err_mask = CAN_ERR_BUSOFF | CAN_ERR_CRTL | CAN_ERR_RESTARTED;
  setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask);
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(idx);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    error_ = errnoText("bind " + opt_.interface);
    ::close(fd);
    return LinkStatus::OpenFailed;
  }
  fd_ = fd;
  assembler_.reset();
  error_.clear();
  return LinkStatus::Ok;
}

void CanLink::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

LinkStatus CanLink::send(const protocol::HostCommand& cmd) {
  if (fd_ < 0) return LinkStatus::NotOpen;
  protocol::CanFrame frames[protocol::kMaxMotors / 2 + 1];
  const int n = protocol::encodeCanCommand(cmd, frames, protocol::kMaxMotors / 2 + 1);
  if (n < 0) {
    ++counters_.send_failures;
    return LinkStatus::EncodeError;
  }
  for (int i = 0; i < n; ++i) {
    can_frame f{};
    f.can_id = frames[i].id;
    f.can_dlc = frames[i].dlc;
    std::memcpy(f.data, frames[i].data.data(), 8);
    const ssize_t w = ::write(fd_, &f, sizeof f);
    if (w != static_cast<ssize_t>(sizeof f)) {
      ++counters_.send_failures;
      if (w < 0 && (errno == EAGAIN || errno == ENOBUFS)) return LinkStatus::WouldBlock;
      error_ = errnoText("write " + opt_.interface);
      close();
      return LinkStatus::Lost;
    }
    counters_.bytes_sent += sizeof f;
  }
  ++counters_.frames_sent;
  return LinkStatus::Ok;
}

LinkStatus CanLink::receive(protocol::DeviceState& latest, int& count) {
  count = 0;
  if (fd_ < 0) return LinkStatus::NotOpen;
  for (int i = 0; i < 1024; ++i) {
    can_frame f{};
    const ssize_t r = ::read(fd_, &f, sizeof f);
    if (r < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK) break;
      if (errno == EINTR) continue;
      error_ = errnoText("read " + opt_.interface);
      close();
      return LinkStatus::Lost;
    }
    if (r != static_cast<ssize_t>(sizeof f)) {
      ++counters_.corrupt_frames;
      continue;
    }
    counters_.bytes_received += sizeof f;
    if (f.can_id & CAN_ERR_FLAG) {
      if (f.can_id & CAN_ERR_BUSOFF) {
        error_ = "CAN bus-off on " + opt_.interface;
        close();
        return LinkStatus::Lost;
      }
      ++counters_.corrupt_frames;  // other error frames: counted, the timeout logic decides
      continue;
    }
    if (f.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG) || f.can_dlc > 8) {
      ++counters_.corrupt_frames;
      continue;
    }
    protocol::CanFrame cf;
    cf.id = f.can_id & CAN_SFF_MASK;
    cf.dlc = f.can_dlc;
    std::memcpy(cf.data.data(), f.data, 8);
    if (assembler_.feed(cf, latest)) {
      ++count;
      ++counters_.states_received;
    }
  }
  const protocol::CanCounters& c = assembler_.counters();
  counters_.corrupt_frames += (c.incomplete - last_can_.incomplete) + (c.bad_frames - last_can_.bad_frames);
  last_can_ = c;
  return LinkStatus::Ok;
}

// ---------------------------------------------------------------------------------------------------------------
// FakeLink
// ---------------------------------------------------------------------------------------------------------------
LinkStatus FakeLink::open() {
  ++open_calls;
  ++counters_.opens;
  if (fail_open) {
    error_ = "fake open failure";
    return LinkStatus::OpenFailed;
  }
  open_ = true;
  inbox_.clear();
  return LinkStatus::Ok;
}

LinkStatus FakeLink::send(const protocol::HostCommand& cmd) {
  if (!open_) return LinkStatus::NotOpen;
  if (lose_next) {
    lose_next = false;
    open_ = false;
    return LinkStatus::Lost;
  }
  uint8_t buf[protocol::kMaxFrame];
  size_t len;
  if (protocol::encodeCommand(cmd, buf, sizeof buf, len) != protocol::EncodeStatus::Ok) {
    ++counters_.send_failures;
    return LinkStatus::EncodeError;
  }
  sent.push_back(cmd);
  ++counters_.frames_sent;
  return LinkStatus::Ok;
}

LinkStatus FakeLink::receive(protocol::DeviceState& latest, int& count) {
  count = 0;
  if (!open_) return LinkStatus::NotOpen;
  if (lose_next) {
    lose_next = false;
    open_ = false;
    return LinkStatus::Lost;
  }
  while (!inbox_.empty()) {
    latest = inbox_.front();
    inbox_.pop_front();
    ++count;
    ++counters_.states_received;
  }
  return LinkStatus::Ok;
}

}  // namespace continuum_avoidance
