#include "continuum_avoidance/ros/realtime.h"

#include <dirent.h>
#include <fcntl.h>
#include <sched.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cstring>

namespace continuum_avoidance {

namespace {

// Calls f(tid) for every thread of this process; false (and why) if /proc/self/task cannot be listed or f fails.
template <class F>
bool forEachThread(std::string& why, F f) {
  DIR* d = opendir("/proc/self/task");
  if (!d) {
    why = std::string("cannot list /proc/self/task: ") + std::strerror(errno);
    return false;
  }
  bool ok = true;
  while (dirent* e = readdir(d)) {
    if (e->d_name[0] == '.') continue;
    if (!f(static_cast<pid_t>(std::atoi(e->d_name)))) ok = false;
  }
  closedir(d);
  return ok;
}

}  // namespace

bool setRealtimePriority(int priority, std::string& why) {
  if (priority <= 0) return true;
  sched_param sp{};
  sp.sched_priority = priority;
  return forEachThread(why, [&](pid_t tid) {
    if (sched_setscheduler(tid, SCHED_FIFO, &sp) == 0) return true;
    why = std::string("sched_setscheduler(SCHED_FIFO, ") + std::to_string(priority) + "): " + std::strerror(errno);
    return false;
  });
}

bool setCpuAffinity(int cpu, std::string& why) {
  if (cpu < 0) return true;
  if (cpu >= CPU_SETSIZE) {
    why = "CPU " + std::to_string(cpu) + " is beyond CPU_SETSIZE " + std::to_string(CPU_SETSIZE);
    return false;
  }
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return forEachThread(why, [&](pid_t tid) {
    if (sched_setaffinity(tid, sizeof(set), &set) == 0) return true;
    why = "sched_setaffinity(CPU " + std::to_string(cpu) + "): " + std::strerror(errno) +
          (errno == EINVAL ? " (no such CPU online)" : "");
    return false;
  });
}

CpuLatencyRequest::~CpuLatencyRequest() { release(); }

void CpuLatencyRequest::release() {
  if (fd_ >= 0) ::close(fd_);  // closing the file withdraws the request
  fd_ = -1;
}

bool CpuLatencyRequest::request(int max_latency_us, std::string& why, const std::string& device) {
  release();
  if (max_latency_us < 0) return true;
  const int fd = ::open(device.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0) {
    why = "cannot open " + device + ": " + std::strerror(errno);
    return false;
  }
  // The device takes the value as a binary 32-bit integer [us]; the request lasts while the file is open.
  const std::int32_t v = max_latency_us;
  if (::write(fd, &v, sizeof(v)) != static_cast<ssize_t>(sizeof(v))) {
    why = "cannot write " + std::to_string(max_latency_us) + " us to " + device + ": " + std::strerror(errno);
    ::close(fd);
    return false;
  }
  fd_ = fd;
  return true;
}

}  // namespace continuum_avoidance
