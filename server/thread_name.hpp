#pragma once
// Names the calling thread (at most 15 characters, what Linux keeps), so perf, top -H and gdb
// show which of the daemon's threads spends the time: adh-io-N (HTTP I/O), adh-http-N (request
// handlers), adh-worker-N (simulations), adh-ledger (the store's writer), adh-slurm (the Slurm
// tracker). The main thread keeps the executable's name, which tools find the process by.
#include <pthread.h>

#include <string>

namespace adh::server {

inline void name_this_thread(const std::string& name) {
  pthread_setname_np(pthread_self(), name.substr(0, 15).c_str());
}

}  // namespace adh::server
