// renderer/util/memory.h: the machine's memory, for refusing work it cannot hold before
// allocating it.
#pragma once

#include <unistd.h>

namespace relief {

/// Physical memory in bytes (0 when the system does not say).
inline double physical_memory_bytes() {
    const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
    return pages > 0 && page > 0 ? double(pages) * double(page) : 0.0;
}

}  // namespace relief
