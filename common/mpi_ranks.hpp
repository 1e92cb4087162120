#pragma once
/// The processes of an MPI launch (`mpirun -n N wovenform ...`, Slurm's `srun`): this process's
/// rank, their number, and text messages between them. A process not started by an MPI
/// launcher, or a build without MPI (WOVENFORM_MPI off), is one process of rank 0 and never
/// touches MPI, so the program behaves exactly as without it.
/// Only the main thread calls these (MPI_THREAD_FUNNELED); the threads of a rank are OpenMP's.
#include <string>

namespace wovenform::common::ranks {

/// Starts MPI when the environment says an MPI launcher started this process (Open MPI's
/// OMPI_COMM_WORLD_SIZE, PMI_SIZE or PMIX_RANK of Slurm and PMIx launchers, MPICH's
/// MPI_LOCALNRANKS); otherwise does nothing. Call once, first thing in main.
void init(int& argc, char**& argv);
/// Ends MPI after a normal run (every rank calls it); nothing without MPI.
void finalize();
/// Ends every rank of the launch with `code` (a rank that fails alone cannot tell the others,
/// which would wait for it); returns only without MPI.
void abort_all(int code);
/// The other ranks need nothing more from this one (rank 0: every case has come; the others:
/// theirs has been sent): a failure here can end with finalize() and its own exit code.
void mark_others_done();
bool others_done();
/// After a failure: finalize() when the others need nothing more, abort_all(code) otherwise.
void end_after_failure(int code);

bool active();  ///< MPI was started (even with one rank)
int rank();     ///< 0 without MPI
int size();     ///< 1 without MPI
inline bool root() { return rank() == 0; }

/// How long rank 0 waits for a message from another rank before it gives up [s] (default one
/// day; environment WOVENFORM_RANK_TIMEOUT_S).
double timeout_s();

/// Sends `text` to rank `to` with `tag`.
void send(int to, int tag, const std::string& text);
/// The next message with `tag` from any rank into `text` (and its sender): false when none came
/// within timeout_s.
bool receive(int tag, double timeout_s, int& from, std::string& text);
/// Rank 0's `text` to every rank.
void broadcast(std::string& text);

}  // namespace wovenform::common::ranks
