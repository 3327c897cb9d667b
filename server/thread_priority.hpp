#pragma once
// Lowers the calling thread's CPU priority: the simulation workers run niced below the HTTP
// threads, so a request never waits behind a simulation for a core (on two cores with two jobs
// running, that wait was the read path's p99). Nice only weighs threads that compete for a
// core: on an otherwise idle machine a niced worker runs as fast as before.
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>

namespace adh::server {

// Adds `increment` to the calling thread's niceness (Linux keeps one per thread, inherited by
// threads it starts), at most up to 19. Raising one's niceness needs no privilege. Returns the
// niceness now in force, or -100 where the kernel refused (the caller logs it; the thread runs on
// at its old priority).
inline int lower_this_thread_priority(int increment) {
  const auto tid = static_cast<id_t>(gettid());
  errno = 0;
  const int now = getpriority(PRIO_PROCESS, tid);
  if (errno != 0) return -100;
  if (increment <= 0) return now;
  const int wanted = std::min(19, now + increment);
  return setpriority(PRIO_PROCESS, tid, wanted) == 0 ? wanted : -100;
}

}  // namespace adh::server
