// jemalloc's compiled-in options for skelseg, skelsegd and the benchmarks (CMake's
// skelseg_use_jemalloc). jemalloc reads this symbol when it starts; MALLOC_CONF in the
// environment still overrides it (e.g. MALLOC_CONF=thp:default).
//
// Why another allocator: the pipeline's time on a virtual machine goes largely into the
// first touch of fresh memory (volumes, fields, meshes, encoded outputs). Measured on this
// project's 2-core VM (2026-12-15): 40 MB touched page by page, 4 KiB pages 155 ms, 2 MiB
// transparent huge pages 11 ms. glibc's malloc asks for huge pages only through
// GLIBC_TUNABLES=glibc.malloc.hugetlb=1, which must be in the environment before the
// process starts; jemalloc takes the request from the binary itself. With it the
// benchmark's cold run took 1.6-2.1 s against 2.3-2.7 s and the one-node edit 0.72-1.16 s
// against 1.00-1.25 s (bench/README.md, "Allocator"). Systems whose transparent huge pages
// are off ("never") simply get 4 KiB pages.
//
// thp:always        madvise(MADV_HUGEPAGE) on jemalloc's extents (the kernel's "madvise"
//                   mode, Debian's default, then backs them with 2 MiB pages);
// metadata_thp:always  likewise for jemalloc's own metadata.
// Freed memory is kept for jemalloc's default 10 s (dirty_decay_ms) and then returned.
extern "C" {
// NOLINTNEXTLINE: the name and type are jemalloc's interface.
extern const char* malloc_conf;
const char* malloc_conf = "thp:always,metadata_thp:always";
}
