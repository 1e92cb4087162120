#include "common/mpi_ranks.hpp"

#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <thread>

#ifdef WOVENFORM_HAVE_MPI
#define OMPI_SKIP_MPICXX 1  // the C interface only (Open MPI's mpi.h adds C++ bindings otherwise)
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace wovenform::common::ranks {
namespace {
bool started = false, done = false;
int my_rank = 0, n_ranks = 1;

bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "MPI_LOCALNRANKS"})
    if (std::getenv(v)) return true;
  return false;
}

[[noreturn]] void no_mpi(const char* what) {
  throw std::logic_error(std::string("ranks::") + what + " without MPI (one process)");
}
}  // namespace

void init(int& argc, char**& argv) {
#ifdef WOVENFORM_HAVE_MPI
  if (started || !launched_by_mpi()) return;
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  MPI_Comm_rank(MPI_COMM_WORLD, &my_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &n_ranks);
  started = true;
#else
  (void)argc, (void)argv;
#endif
}

void finalize() {
#ifdef WOVENFORM_HAVE_MPI
  if (started) MPI_Finalize();
  started = false;
#endif
}

void abort_all(int code) {
#ifdef WOVENFORM_HAVE_MPI
  if (started && n_ranks > 1) MPI_Abort(MPI_COMM_WORLD, code);
#endif
  (void)code;
}

void mark_others_done() { done = true; }
bool others_done() { return done || n_ranks == 1; }

void end_after_failure(int code) {
  if (others_done())
    finalize();
  else
    abort_all(code);
}

bool active() { return started; }
int rank() { return my_rank; }
int size() { return n_ranks; }

double timeout_s() {
  if (const char* v = std::getenv("WOVENFORM_RANK_TIMEOUT_S")) {
    char* end = nullptr;
    const double t = std::strtod(v, &end);
    if (end != v && t > 0) return t;
  }
  return 86400;
}

void send(int to, int tag, const std::string& text) {
#ifdef WOVENFORM_HAVE_MPI
  if (!started) no_mpi("send");
  MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, to, tag, MPI_COMM_WORLD);
#else
  (void)to, (void)tag, (void)text;
  no_mpi("send");
#endif
}

bool receive(int tag, double timeout, int& from, std::string& text) {
#ifdef WOVENFORM_HAVE_MPI
  if (!started) no_mpi("receive");
  // Polled, not a blocking receive: a rank killed without its message must not hold this one
  // forever.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
  int flag = 0;
  MPI_Status st;
  while (true) {
    MPI_Iprobe(MPI_ANY_SOURCE, tag, MPI_COMM_WORLD, &flag, &st);
    if (flag) break;
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  int n = 0;
  MPI_Get_count(&st, MPI_CHAR, &n);
  text.assign(static_cast<std::size_t>(n), '\0');
  MPI_Recv(text.data(), n, MPI_CHAR, st.MPI_SOURCE, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  from = st.MPI_SOURCE;
  return true;
#else
  (void)tag, (void)timeout, (void)from, (void)text;
  no_mpi("receive");
#endif
}

void broadcast(std::string& text) {
#ifdef WOVENFORM_HAVE_MPI
  if (!started) no_mpi("broadcast");
  unsigned long n = text.size();
  MPI_Bcast(&n, 1, MPI_UNSIGNED_LONG, 0, MPI_COMM_WORLD);
  text.resize(n);
  MPI_Bcast(text.data(), static_cast<int>(n), MPI_CHAR, 0, MPI_COMM_WORLD);
#else
  (void)text;
  no_mpi("broadcast");
#endif
}

}  // namespace wovenform::common::ranks
