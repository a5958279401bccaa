#include "app/allocator_tuning.hpp"

#include <malloc.h>

namespace idog::app {

void TuneAllocatorForFrames() {
  // Blocks up to 64 MiB come from the heap, and the heap is not trimmed below 128 MiB free:
  // a 4K frame's buffers fit, and the working set stays mapped.
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 128 << 20);
}

}  // namespace idog::app
