#pragma once
/// \file realtime.h
/// \brief Real-time settings for the nodes of the control loop: SCHED_FIFO priority and the CPUs' wake-up latency.

#include <string>

namespace continuum_avoidance {

/// \brief Puts every thread of the process (those that exist now) under SCHED_FIFO with `priority` (1..99); 0 does
/// nothing. Returns false and says why (e.g. no CAP_SYS_NICE / rtprio limit) if the OS refuses: the caller warns and
/// goes on (a performance setting, not a safety one).
bool setRealtimePriority(int priority, std::string& why);

/// \brief Pins every thread of the process (those that exist now) to CPU `cpu` (0-based); a negative value does
/// nothing. Returns false and says why (e.g. no such CPU online) if the OS refuses: the caller warns and goes on.
/// With realtime_priority, an otherwise quiet CPU for the control loop: its wake-ups no longer hop between CPUs
/// (on a virtual machine each vCPU can stall on its own).
bool setCpuAffinity(int cpu, std::string& why);

/// \brief A PM QoS request on the CPUs' wake-up latency (the kernel's /dev/cpu_dma_latency), held while the object
/// lives: the idle governor keeps every CPU out of idle states whose exit latency exceeds `max_latency_us`; 0 makes
/// idle CPUs poll instead of halting. On a virtual machine a halted vCPU is woken by the hypervisor, which can take
/// milliseconds; a realtime thread woken on an idle CPU then starts that late. The request is system-wide (every
/// process benefits) and costs an idle CPU's power (a polling CPU stays busy).
class CpuLatencyRequest {
 public:
  static constexpr const char* kDevice = "/dev/cpu_dma_latency";
  CpuLatencyRequest() = default;
  ~CpuLatencyRequest();
  CpuLatencyRequest(const CpuLatencyRequest&) = delete;
  CpuLatencyRequest& operator=(const CpuLatencyRequest&) = delete;

  /// Requests `max_latency_us` (>= 0) on `device`; a negative value requests nothing and returns true. A request
  /// already held is released first. Returns false and says why (the device missing or not writable: needs root)
  /// if the kernel refuses: the caller warns and goes on (a performance setting, not a safety one).
  bool request(int max_latency_us, std::string& why, const std::string& device = kDevice);
  /// Withdraws the request (the destructor does too).
  void release();
  bool held() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

}  // namespace continuum_avoidance
