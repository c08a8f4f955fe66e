// ASAN_POISON_MEMORY_REGION and ASAN_UNPOISON_MEMORY_REGION for memory the engine carves out of
// its own blocks (huge-page slabs, clip arenas), so that ASan reports a read past one table into
// the next as it does for heap blocks; no-ops in a build without ASan.
#pragma once

#if __has_include(<sanitizer/asan_interface.h>)
#include <sanitizer/asan_interface.h>
#endif
#ifndef ASAN_POISON_MEMORY_REGION
#define ASAN_POISON_MEMORY_REGION(addr, size) ((void)(addr), (void)(size))
#define ASAN_UNPOISON_MEMORY_REGION(addr, size) ((void)(addr), (void)(size))
#endif
