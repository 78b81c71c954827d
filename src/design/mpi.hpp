#pragma once
/// \file
/// `tricept-unc design` on several MPI ranks (docs/design.md, "MPI"): rank 0 runs the search and
/// writes every file; the other ranks evaluate the designs it hands out on their own threads,
/// each kept with twice its thread count in hand, a new one sent for each result (dynamic
/// distribution). Built when CMake finds MPI
/// (TRICEPT_WITH_MPI); MPI starts only when the process was launched by mpirun or srun.

#include "design/eval.hpp"

namespace tricept::app {

/// True when this process was started by an MPI launcher (OMPI_COMM_WORLD_SIZE, PMI_SIZE or
/// PMIX_RANK in the environment).
bool launched_by_mpi();

/// One MPI run: initialises MPI in its constructor and finalises it in its destructor.
class MpiDesignSession {
 public:
  /// Throws UsageError when this build has no MPI.
  MpiDesignSession();
  ~MpiDesignSession();
  MpiDesignSession(const MpiDesignSession&) = delete;
  MpiDesignSession& operator=(const MpiDesignSession&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }
  /// Rank 0: the evaluator's remote, handing designs to ranks 1.. (with one rank, none: local
  /// threads are used instead).
  DesignEvaluator::Remote remote(const DesignSpec& spec);
  /// Ranks 1..: evaluates what rank 0 sends on `threads` threads until it says stop, and returns
  /// 0. A signal does not stop a worker: mpirun passes SIGINT and SIGTERM to every rank, rank 0
  /// stops handing out designs and says stop, and the run's exit code, 130 or 143, is rank 0's
  /// (a worker that alone got the signal finishes the run: its designs are whole).
  int serve(const DesignSpec& spec, int threads);
  /// Rank 0: tells every other rank to stop (also on the way out after an error).
  void stop_workers();

 private:
  int rank_ = 0, size_ = 1;
  bool stopped_ = false;
};

}  // namespace tricept::app
