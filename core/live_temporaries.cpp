#include "core/live_temporaries.h"

#include <atomic>
#include <cstring>
#include <unistd.h>

namespace relief {
namespace {

// Slot states: a slot is claimed (Filling) before its path is copied in and published
// (Live) only once the copy is complete, so a handler never reads a half-written path.
enum SlotState : int { Free = 0, Filling = 1, Live = 2 };

struct Slot {
    std::atomic<int> state{Free};
    char path[kMaxLiveTemporaryPath + 1] = {};
};
static_assert(std::atomic<int>::is_always_lock_free, "signal handlers need lock-free atomics");

Slot g_slots[kMaxLiveTemporaries];

}  // namespace

int register_temporary(const std::string& path) noexcept {
    if (path.empty() || path.size() > kMaxLiveTemporaryPath) return -1;
    for (int i = 0; i < kMaxLiveTemporaries; ++i) {
        int expected = Free;
        if (!g_slots[i].state.compare_exchange_strong(expected, Filling, std::memory_order_acquire)) continue;
        std::memcpy(g_slots[i].path, path.c_str(), path.size() + 1);
        g_slots[i].state.store(Live, std::memory_order_release);
        return i;
    }
    return -1;
}

void unregister_temporary(int slot) noexcept {
    if (slot < 0 || slot >= kMaxLiveTemporaries) return;
    g_slots[slot].state.store(Free, std::memory_order_release);
}

int remove_live_temporaries() noexcept {
    int removed = 0;
    for (auto& s : g_slots)
        if (s.state.load(std::memory_order_acquire) == Live && ::unlink(s.path) == 0) ++removed;
    return removed;
}

int live_temporary_count() noexcept {
    int n = 0;
    for (const auto& s : g_slots) n += s.state.load(std::memory_order_acquire) == Live;
    return n;
}

}  // namespace relief
