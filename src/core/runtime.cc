#include "sratrl/core/runtime.h"

#include <malloc.h>

#include <fstream>

namespace sratrl {

void TuneAllocator() {
  // 1 GiB: allocations below it come from the heap, and the heap is not trimmed back to the OS after each step.
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
}

std::string LoadedBlas() {
  std::ifstream maps("/proc/self/maps");
  std::string line, found = "unknown";
  while (std::getline(maps, line)) {
    if (line.find("libopenblas") != std::string::npos) return "openblas";
    if (line.find("libblas.so") != std::string::npos) found = "reference";
  }
  return found;
}

}  // namespace sratrl
