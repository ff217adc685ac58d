#pragma once
// The memory budget: how much a job may allocate before it starts. Jobs estimate what they
// will need (estimate_* functions beside the code that allocates: image reads here, bakes in
// bake/bake_memory.h, renders in shade/shade_memory.h) and check it here first, so a request
// that cannot fit is refused with what it needs instead of running the machine out of memory.
// The budget is main's `--max-memory SIZE` (core/parse.h parse_memory_size), by default 75 %
// of the physical memory (or of the cgroup's limit, when that is lower).
#include <cstdint>
#include <string>

namespace relief {

/// Physical memory in bytes, or the cgroup v2/v1 memory limit of this process when lower.
uint64_t physical_memory_bytes();
/// 75 % of physical_memory_bytes().
uint64_t default_memory_budget();

/// The budget check_memory_budget() uses without an explicit one; 0 (the default) means
/// default_memory_budget(). main sets it from --max-memory.
void set_memory_budget(uint64_t bytes);
uint64_t memory_budget();

/// Throws relief::Error (kind Usage, exit 2) when `need` > `budget`: "WHAT needs about
/// 5.00 GiB of memory, more than the budget of 2.00 GiB (--max-memory; ...)".
void check_memory_budget(uint64_t need, const std::string& what, uint64_t budget);
/// The same against memory_budget().
void check_memory_budget(uint64_t need, const std::string& what);

/// Bytes held by the rest of a relief process (code, libraries, allocator slack), counted
/// once in every job's estimate.
inline constexpr uint64_t kProcessBaselineBytes = 96ull << 20;

/// Peak bytes read_image() holds for a width x height x channels image: the float image plus
/// OpenImageIO's decoding buffers (at most one native-format copy).
uint64_t estimate_image_read_bytes(int64_t width, int64_t height, int64_t channels, int64_t bytes_per_sample);

/// a * b * c... saturating at UINT64_MAX (estimates of absurd requests must not wrap).
uint64_t mul_sat(uint64_t a, uint64_t b);
uint64_t add_sat(uint64_t a, uint64_t b);

}  // namespace relief
