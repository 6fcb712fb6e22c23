// SocketCAN link: failures that need no bus, and a loop-back bus test on vcan0 where the kernel has one (skipped
// with a message otherwise: these machines have no vcan module).
#include <gtest/gtest.h>
#include <linux/can.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstring>

#include "continuum_avoidance/core/motor_link.h"

using namespace continuum_avoidance;

TEST(CanLink, MissingInterfaceFailsToOpenNamingIt) {
  CanLink link(CanLinkOptions{"nosuchcan7"});
  EXPECT_EQ(link.open(), LinkStatus::OpenFailed);
  EXPECT_FALSE(link.isOpen());
  EXPECT_NE(link.lastError().find("nosuchcan7"), std::string::npos) << link.lastError();
  protocol::HostCommand c;
  EXPECT_EQ(link.send(c), LinkStatus::NotOpen);
  protocol::DeviceState st;
  int n = 5;
  EXPECT_EQ(link.receive(st, n), LinkStatus::NotOpen);
  EXPECT_EQ(n, 0);
  EXPECT_FALSE(canInterfaceExists("nosuchcan7"));
  CanLink bad(CanLinkOptions{""});
  EXPECT_EQ(bad.open(), LinkStatus::OpenFailed);
}

TEST(CanLink, LoopbackOnVcan0) {
  if (!canInterfaceExists("vcan0"))
    GTEST_SKIP() << "no vcan0 interface on this machine (the kernel lacks the vcan module); "
                    "create one with: ip link add dev vcan0 type vcan && ip link set up vcan0";
  CanLink host(CanLinkOptions{"vcan0"});
  ASSERT_EQ(host.open(), LinkStatus::Ok) << host.lastError();
  // A raw socket plays the device: it sends one state and reads the host's velocity frames.
  const int dev = socket(PF_CAN, SOCK_RAW, CAN_RAW);
  ASSERT_GE(dev, 0);
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(if_nametoindex("vcan0"));
  ASSERT_EQ(bind(dev, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  protocol::DeviceState s;
  s.motor_count = 12;
  s.imu_count = 3;
  s.echo_seq = 77;
  s.motors[3].encoder = 1234;
  protocol::CanFrame frames[32];
  const int n = protocol::encodeCanState(s, frames, 32);
  for (int i = 0; i < n; ++i) {
    can_frame f{};
    f.can_id = frames[i].id;
    f.can_dlc = frames[i].dlc;
    std::memcpy(f.data, frames[i].data.data(), 8);
    ASSERT_EQ(write(dev, &f, sizeof f), static_cast<ssize_t>(sizeof f));
  }
  usleep(10000);
  protocol::DeviceState got;
  int count = 0;
  ASSERT_EQ(host.receive(got, count), LinkStatus::Ok);
  EXPECT_EQ(count, 1);
  EXPECT_EQ(got.echo_seq, 77);
  EXPECT_EQ(got.motors[3].encoder, 1234);
  protocol::HostCommand c;
  c.type = protocol::MsgType::Velocity;
  c.count = 12;
  c.velocity[0] = 1.5;
  EXPECT_EQ(host.send(c), LinkStatus::Ok);
  close(dev);
}
