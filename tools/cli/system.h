#pragma once
/// \file system.h
/// \brief What the tools ask of the system: the threads to use, and the allocator's policy.

namespace turbo::cli {

/// The CPUs a cgroup CPU quota allows this process (rounded up; cgroup v2's cpu.max or v1's
/// cfs quota and period, on the process's own group and its parents), 0 if none limits it or it
/// cannot be read. Containers (docker --cpus, Kubernetes limits) are limited so, not by affinity.
int cgroup_cpus();

/// --threads' default: the cores this process may run on (its CPU affinity, so taskset and
/// cgroup cpusets count, and no more than a cgroup CPU quota allows), at most 8: every loop
/// starts its own threads, and the stages gain little beyond that at the sizes we mesh. The
/// output does not depend on it.
int default_threads();

/// The tools' allocator policy (glibc): blocks below 32 MB come from the heap, and freed memory
/// stays there up to 1 GB instead of going back to the system, so the next layer's arrays of the
/// same size are not faulted in again page by page. The heap's first 64 MB are also asked for
/// transparent huge pages (as `GLIBC_TUNABLES=glibc.malloc.hugetlb=1` would do for the whole
/// heap), unless the environment sets glibc's own top pad. A hint: no value depends on it. The
/// library leaves the allocator alone: a program that links it keeps its own policy.
void tune_allocator();

}  // namespace turbo::cli
