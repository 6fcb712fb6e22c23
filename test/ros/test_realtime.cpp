// Real-time settings: the CPU wake-up latency request (/dev/cpu_dma_latency) and its failure paths.
#include <gtest/gtest.h>
#include <sched.h>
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

TEST(CpuAffinity, PinsTheThreadsAndRefusesAMissingCpu) {
  cpu_set_t original;
  ASSERT_EQ(sched_getaffinity(0, sizeof(original), &original), 0);
  std::string why;
  EXPECT_TRUE(setCpuAffinity(-1, why));  // nothing asked
  cpu_set_t now;
  ASSERT_EQ(sched_getaffinity(0, sizeof(now), &now), 0);
  EXPECT_TRUE(CPU_EQUAL(&now, &original));

  int first = -1;
  for (int c = 0; c < CPU_SETSIZE && first < 0; ++c)
    if (CPU_ISSET(c, &original)) first = c;
  ASSERT_GE(first, 0);
  ASSERT_TRUE(setCpuAffinity(first, why)) << why;
  ASSERT_EQ(sched_getaffinity(0, sizeof(now), &now), 0);
  EXPECT_EQ(CPU_COUNT(&now), 1);
  EXPECT_TRUE(CPU_ISSET(first, &now));

  why.clear();
  EXPECT_FALSE(setCpuAffinity(CPU_SETSIZE - 1, why));  // no machine here has 1024 CPUs online
  EXPECT_NE(why.find("CPU " + std::to_string(CPU_SETSIZE - 1)), std::string::npos) << why;
  why.clear();
  EXPECT_FALSE(setCpuAffinity(CPU_SETSIZE, why));
  EXPECT_NE(why.find("CPU_SETSIZE"), std::string::npos) << why;
  ASSERT_EQ(sched_setaffinity(0, sizeof(original), &original), 0);
}

}  // namespace
}  // namespace continuum_avoidance
