// What this process holds of the machine, read from the kernel: resident memory now (the
// resident pages of /proc/self/statm) and at its peak (getrusage's ru_maxrss), CPU time (user +
// system), open file descriptors (/proc/self/fd). For the soak test and the commands' summaries.
#pragma once

namespace vtol {

struct ProcessResources {
  double rss_mb = 0;       // resident now, 10^6 bytes
  double peak_rss_mb = 0;  // the highest resident size so far
  double cpu_s = 0;        // user + system
  int open_files = 0;
};

ProcessResources process_resources();

}  // namespace vtol
