// Implementation of gtda::parallel_blocks (included by persistence.hpp).
#pragma once

#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace gtda {

template <class State, class MakeState, class Fn>
void parallel_blocks(int64_t count, int64_t block, int n_threads, MakeState make_state, Fn fn) {
    if (count <= 0) return;
    if (block < 1) block = 1;
    const int64_t n_blocks = (count + block - 1) / block;
    if (n_threads < 1) n_threads = 1;
    if (n_threads > n_blocks) n_threads = static_cast<int>(n_blocks);
    std::atomic<int64_t> next{0};
    std::atomic<bool> failed{false};
    std::exception_ptr error;
    std::mutex error_mutex;
    auto worker = [&]() {
        try {
            State state = make_state();
            for (;;) {
                if (failed.load(std::memory_order_relaxed)) return;
                const int64_t b = next.fetch_add(1, std::memory_order_relaxed);
                if (b >= n_blocks) return;
                const int64_t lo = b * block;
                const int64_t hi = lo + block < count ? lo + block : count;
                for (int64_t i = lo; i < hi; ++i) fn(state, i);
            }
        } catch (...) {
            std::lock_guard<std::mutex> lock(error_mutex);
            if (!error) error = std::current_exception();
            failed.store(true);
        }
    };
    if (n_threads == 1) {
        worker();
    } else {
        std::vector<std::thread> threads;
        threads.reserve(static_cast<size_t>(n_threads));
        for (int t = 0; t < n_threads; ++t) threads.emplace_back(worker);
        for (auto& t : threads) t.join();
    }
    if (error) std::rethrow_exception(error);
}

}  // namespace gtda
