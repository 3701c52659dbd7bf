// Contact and geometry kernels are small and called once per contact (or per batch of
// contacts): always inline them into the batch loop (GCC otherwise keeps the history rotation
// out of line, a third of the time).
#pragma once

#define GL_KERNEL inline __attribute__((always_inline))
