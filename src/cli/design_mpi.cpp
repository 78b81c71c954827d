#include "design_mpi.hpp"

#include <cstdlib>

#include "errors.hpp"

#if defined(TRICEPT_WITH_MPI)
#include <mpi.h>

#include <chrono>
#include <deque>
#include <thread>

#include "interrupt.hpp"
#include "tricept/support/parallel.hpp"
#endif

namespace tricept::cli {

bool launched_by_mpi() {
  return std::getenv("OMPI_COMM_WORLD_SIZE") != nullptr || std::getenv("PMI_SIZE") != nullptr ||
         std::getenv("PMIX_RANK") != nullptr;
}

#if !defined(TRICEPT_WITH_MPI)

MpiDesignSession::MpiDesignSession() {
  throw UsageError("design: started by an MPI launcher, but this tricept-unc was built without MPI "
                   "(Debian: apt-get install libopenmpi-dev openmpi-bin, then rebuild; docs/design.md)");
}
MpiDesignSession::~MpiDesignSession() = default;
DesignEvaluator::Remote MpiDesignSession::remote(const DesignSpec&) { return {}; }
int MpiDesignSession::serve(const DesignSpec&, int) { return 0; }
void MpiDesignSession::stop_workers() {}

#else

namespace {

enum Tag : int { kTagWork = 1, kTagResult = 2, kTagStop = 3, kTagHello = 4 };

/// Polls for a message without spinning a core (Open MPI's blocking receive busy-waits, which
/// on an oversubscribed node takes the workers' CPU).
bool wait_message(int source, int tag, MPI_Status& status) {
  for (;;) {
    int flag = 0;
    MPI_Iprobe(source, tag, MPI_COMM_WORLD, &flag, &status);
    if (flag) return true;
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
}

}  // namespace

MpiDesignSession::MpiDesignSession() {
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiDesignSession::~MpiDesignSession() {
  if (rank_ == 0) stop_workers();
  MPI_Finalize();
}

void MpiDesignSession::stop_workers() {
  if (stopped_ || rank_ != 0) return;
  stopped_ = true;
  double nothing = 0.0;
  for (int r = 1; r < size_; ++r) MPI_Send(&nothing, 1, MPI_DOUBLE, r, kTagStop, MPI_COMM_WORLD);
}

DesignEvaluator::Remote MpiDesignSession::remote(const DesignSpec& spec) {
  if (size_ <= 1) return {};
  // Each worker says how many threads it runs; it is then given chunks of that many designs.
  std::vector<int> chunk(static_cast<std::size_t>(size_), 1);
  for (int r = 1; r < size_; ++r) {
    MPI_Status st;
    wait_message(r, kTagHello, st);
    MPI_Recv(&chunk[static_cast<std::size_t>(r)], 1, MPI_INT, r, kTagHello, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  }
  const std::size_t np = spec.parameters.size();
  return [this, chunk, np](const std::vector<std::pair<long, std::vector<double>>>& todo,
                           const std::function<void(DesignRecord&&)>& done) {
    std::deque<std::size_t> queue;
    for (std::size_t k = 0; k < todo.size(); ++k) queue.push_back(k);
    std::vector<int> busy(static_cast<std::size_t>(size_), 0);
    long outstanding = 0;
    const auto send = [&](int r) {
      std::vector<double> msg;
      int n = 0;
      while (n < chunk[static_cast<std::size_t>(r)] && !queue.empty() && !cancelled(interrupt_flag())) {
        const auto& [id, x] = todo[queue.front()];
        queue.pop_front();
        msg.push_back(static_cast<double>(id));
        msg.insert(msg.end(), x.begin(), x.end());
        ++n;
      }
      if (n == 0) return;
      MPI_Send(msg.data(), static_cast<int>(msg.size()), MPI_DOUBLE, r, kTagWork, MPI_COMM_WORLD);
      busy[static_cast<std::size_t>(r)] = n;
      outstanding += n;
    };
    for (int r = 1; r < size_; ++r) send(r);
    const std::size_t width = record_doubles(np);
    while (outstanding > 0) {
      MPI_Status st;
      wait_message(MPI_ANY_SOURCE, kTagResult, st);
      int count = 0;
      MPI_Get_count(&st, MPI_DOUBLE, &count);
      std::vector<double> msg(static_cast<std::size_t>(count));
      MPI_Recv(msg.data(), count, MPI_DOUBLE, st.MPI_SOURCE, kTagResult, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      outstanding -= busy[static_cast<std::size_t>(st.MPI_SOURCE)];
      busy[static_cast<std::size_t>(st.MPI_SOURCE)] = 0;
      for (std::size_t k = 0; k + width <= msg.size(); k += width) done(record_from_doubles(msg.data() + k, np));
      send(st.MPI_SOURCE);  // the next chunk (none once interrupted)
    }
  };
}

int MpiDesignSession::serve(const DesignSpec& spec, int threads) {
  const int t = resolve_threads(threads);
  MPI_Send(&t, 1, MPI_INT, 0, kTagHello, MPI_COMM_WORLD);
  const std::size_t np = spec.parameters.size();
  for (;;) {
    MPI_Status st;
    wait_message(0, MPI_ANY_TAG, st);
    int count = 0;
    MPI_Get_count(&st, MPI_DOUBLE, &count);
    std::vector<double> msg(static_cast<std::size_t>(std::max(count, 1)));
    MPI_Recv(msg.data(), count, MPI_DOUBLE, 0, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (st.MPI_TAG == kTagStop) return 0;
    // A signal reaches every rank: a worker finishes its chunk (rank 0 stops handing out more).
    std::vector<std::pair<long, std::vector<double>>> work;
    for (std::size_t k = 0; k + 1 + np <= static_cast<std::size_t>(count); k += 1 + np)
      work.emplace_back(static_cast<long>(msg[k]), std::vector<double>(msg.begin() + static_cast<std::ptrdiff_t>(k + 1),
                                                                      msg.begin() + static_cast<std::ptrdiff_t>(k + 1 + np)));
    std::vector<std::vector<double>> results(work.size());
    parallel_for(static_cast<int>(work.size()), t, [&](int i) {
      const auto& [id, x] = work[static_cast<std::size_t>(i)];
      results[static_cast<std::size_t>(i)] = record_to_doubles(evaluate_design(spec, id, x));
    });
    std::vector<double> reply;
    for (const auto& r : results) reply.insert(reply.end(), r.begin(), r.end());
    MPI_Send(reply.data(), static_cast<int>(reply.size()), MPI_DOUBLE, 0, kTagResult, MPI_COMM_WORLD);
  }
}

#endif

}  // namespace tricept::cli
