#pragma once
// Running many independent trials on all cores (compare, sweep): one trial per thread at a time.
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace imacatch::app {

// std::thread::hardware_concurrency(), at least 1.
unsigned default_jobs();

// Calls fn(i) for i in [0, n) on min(jobs, n) threads (work taken in index order from a shared
// counter). fn must not throw; on_done(done, n) runs under a lock after each call (progress).
void parallel_for(std::size_t n, unsigned jobs, const std::function<void(std::size_t)>& fn,
                  const std::function<void(std::size_t, std::size_t)>& on_done = {});

// "A,B,,C" -> {"A","B","C"} (spaces trimmed, empty items dropped).
std::vector<std::string> split_list(const std::string& s);

// True when stderr is a terminal.
bool stderr_is_tty();

}  // namespace imacatch::app
