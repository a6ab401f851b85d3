#include "deep/train/world_comm.hpp"

#include <climits>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "lib/error.hpp"

#ifdef MICE_HAVE_MPI
#include <mpi.h>
#endif

namespace mice::deep {

namespace {

// The size and rank a launcher announces: Open MPI, PMIx, PMI (MPICH, Intel MPI).
int launcher_value(const char* const* names) {
  for (const char* const* n = names; *n != nullptr; ++n)
    if (const char* v = std::getenv(*n)) return std::atoi(v);
  return -1;
}
int launcher_size() {
  static const char* const names[] = {"OMPI_COMM_WORLD_SIZE", "PMIX_SIZE", "PMI_SIZE", nullptr};
  return launcher_value(names);
}
int launcher_rank() {
  static const char* const names[] = {"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK", nullptr};
  return launcher_value(names);
}

#ifdef MICE_HAVE_MPI
// MPI_COMM_WORLD. Collectives are called from one thread (MPI_THREAD_FUNNELED).
class MpiComm final : public Comm {
 public:
  MpiComm() {
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  ~MpiComm() override {
    int finalized = 0;
    MPI_Finalized(&finalized);
    if (!finalized) MPI_Finalize();
  }
  int rank() const override { return rank_; }
  int size() const override { return size_; }

  // One MPI_Allreduce per chunk. Open MPI's algorithms give every rank the same bits
  // (each sum is formed once and sent, or pairwise in both orders, and addition
  // commutes); the trainer checks after every epoch that the ranks' parameters are still
  // identical.
  void allreduce_sum(double* data, Index n) override { allreduce_chunks(data, n, MPI_DOUBLE); }
  void allreduce_sum(float* data, Index n) override { allreduce_chunks(data, n, MPI_FLOAT); }
  void broadcast(double* data, Index n, int root) override {
    for (Index begin = 0; begin < n; begin += kChunk) {
      const int count = static_cast<int>(std::min<Index>(kChunk, n - begin));
      MPI_Bcast(data + begin, count, MPI_DOUBLE, root, MPI_COMM_WORLD);
    }
  }
  std::vector<std::string> allgather(const std::string& text) override {
    const int mine = static_cast<int>(text.size());
    std::vector<int> lengths(static_cast<std::size_t>(size_)), offsets(lengths.size());
    MPI_Allgather(&mine, 1, MPI_INT, lengths.data(), 1, MPI_INT, MPI_COMM_WORLD);
    int total = 0;
    for (std::size_t r = 0; r < lengths.size(); ++r) {
      offsets[r] = total;
      total += lengths[r];
    }
    std::string all(static_cast<std::size_t>(total), '\0');
    MPI_Allgatherv(text.data(), mine, MPI_CHAR, all.data(), lengths.data(), offsets.data(),
                   MPI_CHAR, MPI_COMM_WORLD);
    std::vector<std::string> out;
    for (std::size_t r = 0; r < lengths.size(); ++r)
      out.push_back(
          all.substr(static_cast<std::size_t>(offsets[r]), static_cast<std::size_t>(lengths[r])));
    return out;
  }
  [[noreturn]] void abort(int status) override {
    MPI_Abort(MPI_COMM_WORLD, status);
    std::exit(status);
  }

 private:
  template <typename T>
  static void allreduce_chunks(T* data, Index n, MPI_Datatype type) {
    for (Index begin = 0; begin < n; begin += kChunk) {
      const int count = static_cast<int>(std::min<Index>(kChunk, n - begin));
      MPI_Allreduce(MPI_IN_PLACE, data + begin, count, type, MPI_SUM, MPI_COMM_WORLD);
    }
  }
  static constexpr Index kChunk = INT_MAX / 2;
  int rank_ = 0, size_ = 1;
};
#endif

}  // namespace

bool built_with_mpi() {
#ifdef MICE_HAVE_MPI
  return true;
#else
  return false;
#endif
}

bool secondary_rank_from_environment() { return launcher_rank() > 0; }

Comm& world_comm() {
  if (launcher_size() < 1) return serial_comm();
#ifdef MICE_HAVE_MPI
  static MpiComm comm;
  return comm;
#else
  if (launcher_size() > 1)
    throw InputError("mpirun",
                     "this build of mice has no MPI (install libopenmpi-dev and "
                     "rebuild); started as one of " +
                         std::to_string(launcher_size()) + " processes");
  return serial_comm();
#endif
}

}  // namespace mice::deep
