#include "common/work_sharing.hpp"

#include <algorithm>

namespace wovenform::common {

void WorkSharing::run_part(Job& j, int c, std::unique_lock<std::mutex>& lk) const {
  lk.unlock();
  try {
    (*j.body)(c);
  } catch (...) {
    j.error[c] = std::current_exception();
  }
  lk.lock();
  if (++j.done == j.n) done_.notify_all();
}

void WorkSharing::parallel_for(int n, const std::function<void(int)>& body) const {
  if (n <= 0) return;
  if (serving_.load() == 0) {
    for (int c = 0; c < n; ++c) body(c);
    return;
  }
  Job job{&body, n, 0, 0, std::vector<std::exception_ptr>(n)};
  std::unique_lock<std::mutex> lk(mutex_);
  jobs_.push_back(&job);
  work_.notify_all();
  while (job.next < n) run_part(job, job.next++, lk);
  // Every part is taken: no server may find the job any more; wait for those still running.
  jobs_.erase(std::find(jobs_.begin(), jobs_.end(), &job));
  done_.wait(lk, [&] { return job.done == n; });
  lk.unlock();
  for (const auto& e : job.error)
    if (e) std::rethrow_exception(e);
}

void WorkSharing::serve() {
  std::unique_lock<std::mutex> lk(mutex_);
  ++serving_;
  for (;;) {
    Job* j = nullptr;
    work_.wait(lk, [&] {
      j = nullptr;
      for (Job* k : jobs_)
        if (k->next < k->n) j = k;
      return stop_ || j;
    });
    if (stop_) break;
    run_part(*j, j->next++, lk);
    ++served_;
  }
  --serving_;
}

void WorkSharing::stop() {
  std::lock_guard<std::mutex> lk(mutex_);
  stop_ = true;
  work_.notify_all();
}

}  // namespace wovenform::common
