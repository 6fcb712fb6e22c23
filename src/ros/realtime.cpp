#include "continuum_avoidance/ros/realtime.h"

#include <dirent.h>
#include <sched.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

namespace continuum_avoidance {

bool setRealtimePriority(int priority, std::string& why) {
  if (priority <= 0) return true;
  sched_param sp{};
  sp.sched_priority = priority;
  DIR* d = opendir("/proc/self/task");
  if (!d) {
    why = std::string("cannot list /proc/self/task: ") + std::strerror(errno);
    return false;
  }
  bool ok = true;
  while (dirent* e = readdir(d)) {
    if (e->d_name[0] == '.') continue;
    const pid_t tid = static_cast<pid_t>(std::atoi(e->d_name));
    if (sched_setscheduler(tid, SCHED_FIFO, &sp) != 0) {
      why = std::string("sched_setscheduler(SCHED_FIFO, ") + std::to_string(priority) + "): " + std::strerror(errno);
      ok = false;
    }
  }
  closedir(d);
  return ok;
}

}  // namespace continuum_avoidance
