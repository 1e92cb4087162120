#pragma once
/// Threads of a loop over independent tasks (the load cases of the virtual tests) that find no
/// task left serve the tasks still running: a task splits a loop of its own (an explicit step's
/// elements and contact slaves) over its thread and the serving ones. The loop is cut into a
/// fixed number of parts by the task, so what it computes does not depend on who runs them.
/// No threads are created: the servers are the task loop's own, waiting for work instead of
/// for the end of the loop.
#include <atomic>
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <vector>

namespace wovenform::common {

class WorkSharing {
 public:
  /// body(0) .. body(n - 1) on the calling thread and the threads serving now; returns when all
  /// have run. An exception of a part is rethrown (the lowest part's, after all have run).
  /// Without servers: in order on the calling thread.
  void parallel_for(int n, const std::function<void(int)>& body) const;
  /// Runs parts of the other threads' parallel_for calls until stop().
  void serve();
  /// Ends serve() on every thread (when no task is left running).
  void stop();
  /// Threads in serve() now.
  int serving() const { return serving_.load(); }
  /// Parts run by serving threads since construction.
  long parts_served() const { return served_.load(); }

 private:
  struct Job {
    const std::function<void(int)>* body;
    int n, next, done;
    std::vector<std::exception_ptr> error;
  };
  /// Runs part c of job j (lock released meanwhile); lk is held on entry and on return.
  void run_part(Job& j, int c, std::unique_lock<std::mutex>& lk) const;
  mutable std::mutex mutex_;
  mutable std::condition_variable work_, done_;
  mutable std::vector<Job*> jobs_;  ///< jobs with parts not yet taken
  std::atomic<int> serving_{0};
  std::atomic<long> served_{0};
  bool stop_ = false;
};

/// body(0) .. body(n - 1) through sharing->parallel_for, or in order on the calling thread
/// without one.
inline void run_parts(const WorkSharing* sharing, int n, const std::function<void(int)>& body) {
  if (sharing)
    sharing->parallel_for(n, body);
  else
    for (int c = 0; c < n; ++c) body(c);
}

}  // namespace wovenform::common
