// Memory policy of the relief executable: large C++ allocations ask the kernel for
// transparent huge pages.
//
// A 2048^2 bake touches ~250 MB of fresh memory (the high poly's file and arrays, the
// result fields, the encoded map, the PNG row buffer). With 4 KiB pages that is ~46,000
// page faults, which cost several microseconds each on this project's (virtualized)
// machines. This machine kind runs THP in "madvise" mode, so memory is only
// backed by 2 MiB pages where the program asks for it. The replacement operator new below
// asks for every allocation of 4 MiB or more (madvise(MADV_HUGEPAGE) on the whole 2 MiB
// pages inside the block, before anything touches it). Measured on the bumpy-sphere bake
// at 2048^2, one thread, 3 runs each: 53,300 -> 20,600 page faults, 2.70 -> 2.43 s CPU for
// the whole process (the rest are the shared libraries' pages and C libraries' mallocs).
// posix_memalign is replaced the same way (below); on the 4M-triangle sculpt bake that took
// the page faults from 36,200 to 23,800 and the BVH phase from 0.34-0.67 s to 0.21-0.28 s
// (docs/bake.md, "Large high polys"). Smaller allocations are untouched, and memory still
// comes from malloc and goes back through free, so nothing else changes. Only the
// executable has this (tests and benchmarks link the libraries without it).
#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <new>

#if defined(__linux__)
#include <sys/mman.h>
#endif

// Under AddressSanitizer the sanitizer's own operator new/delete stay in place: it checks
// new/delete pairing, which a replacement that frees with free() would defeat.
#if !defined(__SANITIZE_ADDRESS__)
namespace {

constexpr std::size_t kLargeBytes = std::size_t(4) << 20;
constexpr std::uintptr_t kHugePage = std::uintptr_t(2) << 20;

void advise_huge(void* p, std::size_t n) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    if (n >= kLargeBytes) {
        const std::uintptr_t lo = (reinterpret_cast<std::uintptr_t>(p) + kHugePage - 1) & ~(kHugePage - 1);
        const std::uintptr_t hi = (reinterpret_cast<std::uintptr_t>(p) + n) & ~(kHugePage - 1);
        if (hi > lo) ::madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);  // advisory: errors ignored
    }
#else
    (void)p, (void)n;
#endif
}

void* allocate(std::size_t n) {
    void* p = std::malloc(n ? n : 1);
    if (!p) throw std::bad_alloc();
    advise_huge(p, n);
    return p;
}

}  // namespace

#if defined(__GLIBC__)
// posix_memalign too, which the executable's definition replaces for every library: Embree
// takes its BVH builder's arrays through _mm_malloc (the scene's nodes come from its own
// mmap, already advised), OpenImageIO and oneTBB some buffers. glibc's implementation
// behind it is __libc_memalign (exported since glibc 2.2.5); the result is freed with free()
// as any posix_memalign block is.
extern "C" void* __libc_memalign(std::size_t alignment, std::size_t n);
extern "C" int posix_memalign(void** out, std::size_t alignment, std::size_t n) {
    if (alignment < sizeof(void*) || (alignment & (alignment - 1)) != 0) return EINVAL;
    void* p = __libc_memalign(alignment, n);
    if (!p) return ENOMEM;
    advise_huge(p, n);
    *out = p;
    return 0;
}
#endif

void* operator new(std::size_t n) { return allocate(n); }
void* operator new[](std::size_t n) { return allocate(n); }
// The nothrow forms too, so every form that operator delete may free comes from malloc here
// (std::stable_sort's temporary buffer uses them).
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
    try {
        return allocate(n);
    } catch (const std::bad_alloc&) {
        return nullptr;
    }
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
#endif
