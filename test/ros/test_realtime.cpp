// Real-time settings: the CPU wake-up latency request (/dev/cpu_dma_latency) and its failure paths.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>

#include "continuum_avoidance/ros/realtime.h"

namespace continuum_avoidance {
namespace {

// The kernel's current aggregate request [us] (reading the device returns it as a binary 32-bit integer).
bool currentLatency(std::int32_t& v) {
  std::ifstream f(CpuLatencyRequest::kDevice, std::ios::binary);
  return f && f.read(reinterpret_cast<char*>(&v), sizeof(v));
}

TEST(CpuLatencyRequest, NegativeRequestsNothing) {
  CpuLatencyRequest r;
  std::string why;
  EXPECT_TRUE(r.request(-1, why, "/nonexistent/cpu_dma_latency"));
  EXPECT_FALSE(r.held());
  EXPECT_TRUE(why.empty());
}

TEST(CpuLatencyRequest, MissingDeviceIsRefusedNamingIt) {
  CpuLatencyRequest r;
  std::string why;
  EXPECT_FALSE(r.request(0, why, "/nonexistent/cpu_dma_latency"));
  EXPECT_FALSE(r.held());
  EXPECT_NE(why.find("/nonexistent/cpu_dma_latency"), std::string::npos) << why;
}

TEST(CpuLatencyRequest, WritesTheValueAsABinaryInt32) {
  char path[] = "/tmp/ca_cpu_latency_XXXXXX";
  const int fd = mkstemp(path);
  ASSERT_GE(fd, 0);
  close(fd);
  {
    CpuLatencyRequest r;
    std::string why;
    ASSERT_TRUE(r.request(125, why, path)) << why;
    EXPECT_TRUE(r.held());
  }
  std::ifstream f(path, std::ios::binary);
  std::int32_t v = -7;
  ASSERT_TRUE(f.read(reinterpret_cast<char*>(&v), sizeof(v)));
  EXPECT_EQ(v, 125);
  EXPECT_FALSE(f.read(reinterpret_cast<char*>(&v), 1)) << "more than 4 bytes written";
  std::remove(path);
}

TEST(CpuLatencyRequest, TheKernelHoldsTheRequestWhileTheObjectLives) {
  if (access(CpuLatencyRequest::kDevice, W_OK) != 0) GTEST_SKIP() << CpuLatencyRequest::kDevice << " not writable";
  std::int32_t before = 0, during = -1, after = -1;
  ASSERT_TRUE(currentLatency(before));
  if (before == 0) GTEST_SKIP() << "another process already requests 0 us";
  {
    CpuLatencyRequest r;
    std::string why;
    ASSERT_TRUE(r.request(0, why)) << why;
    ASSERT_TRUE(currentLatency(during));
    EXPECT_EQ(during, 0);
    r.release();
    EXPECT_FALSE(r.held());
    ASSERT_TRUE(currentLatency(after));
    EXPECT_EQ(after, before) << "release() did not withdraw the request";
    ASSERT_TRUE(r.request(0, why)) << why;  // again, released by the destructor this time
  }
  ASSERT_TRUE(currentLatency(after));
  EXPECT_EQ(after, before) << "the destructor did not withdraw the request";
}

}  // namespace
}  // namespace continuum_avoidance
