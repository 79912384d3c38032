// renderer/util/memory.h: the machine's memory, for refusing work it cannot hold before
// allocating it, and the process's peak use, for reports.
#pragma once

#include <sys/resource.h>
#include <unistd.h>

namespace relief {

/// Physical memory in bytes (0 when the system does not say).
inline double physical_memory_bytes() {
    const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
    return pages > 0 && page > 0 ? double(pages) * double(page) : 0.0;
}

/// The most memory this process has held at once (its peak resident set), in bytes.
inline double peak_memory_bytes() {
    rusage usage{};
    return getrusage(RUSAGE_SELF, &usage) == 0 ? double(usage.ru_maxrss) * 1024.0 : 0.0;
}

}  // namespace relief
