// A fixed pool of worker threads for data-parallel loops (stepping a batch of environments).
//
// parallel_for(n, fn) runs fn(i) for i in [0, n) and returns when all are done. Item i always
// runs on worker (i % size()), so per-item thread-affine state (a GL context, say) stays on one
// thread. With size() == 1 everything runs on the calling thread.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace hrssm {

class ThreadPool {
 public:
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return size_; }
  void parallel_for(int n, const std::function<void(int)>& fn);

 private:
  void worker_loop(int worker);

  int size_;
  std::vector<std::thread> workers_;
  std::mutex mu_;
  std::condition_variable start_cv_, done_cv_;
  const std::function<void(int)>* job_ = nullptr;
  int job_n_ = 0;
  uint64_t generation_ = 0;
  int pending_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
};

}  // namespace hrssm
