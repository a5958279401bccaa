// Process-wide allocator settings for frame processing. Each camera frame allocates a few
// buffers of a megabyte or more (the Hough accumulator, edge maps). With glibc's defaults those
// come from mmap and go back to the kernel after every frame, so every frame pays for page
// faults on fresh zeroed pages: measured here, 9.0 ms a frame instead of 3.5 ms for the paper
// pipeline (bench/vp_bench). Keeping them on the heap makes the memory reused frame to frame.
#pragma once

namespace idog::app {

// Call once at start-up, before any frame is processed. Safe to call more than once.
void TuneAllocatorForFrames();

}  // namespace idog::app
