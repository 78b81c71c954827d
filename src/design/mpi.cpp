#include "design/mpi.hpp"

#include <cstdlib>

#include "io/errors.hpp"

#if defined(TRICEPT_WITH_MPI)
#include <mpi.h>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>

#include "io/interrupt.hpp"
#include "tricept/support/parallel.hpp"
#endif

namespace tricept::app {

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
  // Each worker says how many threads it runs; it is kept with up to twice that many designs in
  // hand (those running and as many queued), one more sent as each result comes back.
  std::vector<int> capacity(static_cast<std::size_t>(size_), 0);
  for (int r = 1; r < size_; ++r) {
    MPI_Status st;
    wait_message(r, kTagHello, st);
    int threads = 1;
    MPI_Recv(&threads, 1, MPI_INT, r, kTagHello, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    capacity[static_cast<std::size_t>(r)] = 2 * std::max(threads, 1);
  }
  const std::size_t np = spec.parameters.size();
  return [this, capacity, np](const std::vector<std::pair<long, std::vector<double>>>& todo,
                              const std::function<void(DesignRecord&&)>& done) {
    std::size_t next = 0;
    std::vector<int> in_hand(static_cast<std::size_t>(size_), 0);
    long outstanding = 0;
    const auto fill = [&](int r) {
      while (in_hand[static_cast<std::size_t>(r)] < capacity[static_cast<std::size_t>(r)] && next < todo.size() &&
             !cancelled(interrupt_flag())) {
        const auto& [id, x] = todo[next++];
        std::vector<double> msg{static_cast<double>(id)};
        msg.insert(msg.end(), x.begin(), x.end());
        MPI_Send(msg.data(), static_cast<int>(msg.size()), MPI_DOUBLE, r, kTagWork, MPI_COMM_WORLD);
        ++in_hand[static_cast<std::size_t>(r)];
        ++outstanding;
      }
    };
    for (int r = 1; r < size_; ++r) fill(r);
    std::vector<double> msg(record_doubles(np));
    while (outstanding > 0) {
      MPI_Status st;
      wait_message(MPI_ANY_SOURCE, kTagResult, st);
      MPI_Recv(msg.data(), static_cast<int>(msg.size()), MPI_DOUBLE, st.MPI_SOURCE, kTagResult, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      --in_hand[static_cast<std::size_t>(st.MPI_SOURCE)];
      --outstanding;
      done(record_from_doubles(msg.data(), np));
      fill(st.MPI_SOURCE);  // the next design (none once interrupted)
    }
  };
}

int MpiDesignSession::serve(const DesignSpec& spec, int threads) {
  const int t = resolve_threads(threads);
  MPI_Send(&t, 1, MPI_INT, 0, kTagHello, MPI_COMM_WORLD);
  const std::size_t np = spec.parameters.size();
  // The main thread alone talks MPI (MPI_THREAD_FUNNELED): it queues the designs it receives and
  // sends each result as soon as a thread has it; t threads evaluate from the queue. A signal
  // reaches every rank: the workers carry on until rank 0, which stops handing out designs,
  // says stop.
  std::mutex mutex;
  std::condition_variable ready;
  std::deque<std::pair<long, std::vector<double>>> queue;
  std::deque<std::vector<double>> results;
  bool stop = false;
  std::vector<std::thread> pool;
  for (int k = 0; k < t; ++k)
    pool.emplace_back([&] {
      for (;;) {
        std::pair<long, std::vector<double>> work;
        {
          std::unique_lock<std::mutex> lock(mutex);
          ready.wait(lock, [&] { return stop || !queue.empty(); });
          if (queue.empty()) return;
          work = std::move(queue.front());
          queue.pop_front();
        }
        std::vector<double> r = record_to_doubles(evaluate_design(spec, work.first, work.second));
        const std::lock_guard<std::mutex> lock(mutex);
        results.push_back(std::move(r));
      }
    });
  std::vector<double> msg(1 + np);
  for (;;) {
    bool busy = false;
    int flag = 0;
    MPI_Status st;
    MPI_Iprobe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
    if (flag) {
      busy = true;
      int count = 0;
      MPI_Get_count(&st, MPI_DOUBLE, &count);
      msg.resize(static_cast<std::size_t>(std::max(count, 1)));
      MPI_Recv(msg.data(), count, MPI_DOUBLE, 0, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      if (st.MPI_TAG == kTagStop) break;
      const std::lock_guard<std::mutex> lock(mutex);
      queue.emplace_back(static_cast<long>(msg[0]), std::vector<double>(msg.begin() + 1, msg.begin() + 1 + static_cast<std::ptrdiff_t>(np)));
      ready.notify_one();
    }
    std::deque<std::vector<double>> out;
    {
      const std::lock_guard<std::mutex> lock(mutex);
      out.swap(results);
    }
    for (const std::vector<double>& r : out) {
      busy = true;
      MPI_Send(r.data(), static_cast<int>(r.size()), MPI_DOUBLE, 0, kTagResult, MPI_COMM_WORLD);
    }
    if (!busy) std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  {
    const std::lock_guard<std::mutex> lock(mutex);
    stop = true;
  }
  ready.notify_all();
  for (std::thread& th : pool) th.join();
  return 0;
}

#endif

}  // namespace tricept::app
