// Contact and geometry kernels are small and called once per contact (or per batch of
// contacts): always inline them into the batch loop (GCC otherwise keeps the history rotation
// out of line, a third of the time). Not under the sanitizer: there, forced inlining of every
// law composition into its batch loop makes one object take more than ten minutes to compile.
#pragma once

#if defined(__SANITIZE_ADDRESS__)
#define GL_KERNEL inline
#else
#define GL_KERNEL inline __attribute__((always_inline))
#endif
