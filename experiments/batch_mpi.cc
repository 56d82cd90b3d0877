#include "experiments/batch_mpi.h"

#include <cstdlib>
#include <string>

#ifdef GEO_HAVE_MPI
#include <mpi.h>
#endif

namespace geo {

#ifdef GEO_HAVE_MPI
namespace {

constexpr int kTagLines = 1;     // a block of finished lines, for rank 0
constexpr int kTagFinished = 2;  // a rank has sent all its lines

/// Every call goes through MPI's profiling names (PMPI_*): Debian's sequential MUMPS (under
/// Ipopt) defines its own MPI_Comm_rank, MPI_Init and MPI_Finalize, single-process ones that would
/// otherwise be called in their place, and every rank would be rank 0.
class MpiTransport final : public BatchTransport {
 public:
  MpiTransport(int* argc, char*** argv) {
    int provided = 0;
    PMPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
    PMPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    PMPI_Comm_size(MPI_COMM_WORLD, &size_);
    MPI_Comm local;
    PMPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, rank_, MPI_INFO_NULL, &local);
    PMPI_Comm_size(local, &local_size_);
    PMPI_Comm_free(&local);
  }
  ~MpiTransport() override { PMPI_Finalize(); }
  MpiTransport(const MpiTransport&) = delete;
  MpiTransport& operator=(const MpiTransport&) = delete;

  int rank() const override { return rank_; }
  int size() const override { return size_; }
  int local_size() const override { return local_size_; }

  void broadcast(std::string& text) override {
    long long length = static_cast<long long>(text.size());
    PMPI_Bcast(&length, 1, MPI_LONG_LONG, 0, MPI_COMM_WORLD);
    text.resize(static_cast<size_t>(length));
    // In pieces below INT_MAX: MPI counts are int.
    constexpr long long kPiece = 1 << 30;
    for (long long at = 0; at < length; at += kPiece) {
      const int count = static_cast<int>(std::min(kPiece, length - at));
      PMPI_Bcast(text.data() + at, count, MPI_CHAR, 0, MPI_COMM_WORLD);
    }
  }
  void send(const std::string& block) override {
    PMPI_Send(block.data(), static_cast<int>(block.size()), MPI_CHAR, 0, kTagLines, MPI_COMM_WORLD);
  }
  void send_finished() override {
    PMPI_Send(nullptr, 0, MPI_CHAR, 0, kTagFinished, MPI_COMM_WORLD);
  }
  bool receive(std::string* block, bool* finished) override {
    int waiting = 0;
    MPI_Status status;
    PMPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &waiting, &status);
    if (!waiting) return false;
    int count = 0;
    PMPI_Get_count(&status, MPI_CHAR, &count);
    block->resize(static_cast<size_t>(count));
    PMPI_Recv(block->data(), count, MPI_CHAR, status.MPI_SOURCE, status.MPI_TAG, MPI_COMM_WORLD,
              MPI_STATUS_IGNORE);
    *finished = status.MPI_TAG == kTagFinished;
    return true;
  }
  bool all(bool ok) override {
    int mine = ok ? 1 : 0, every = 0;
    PMPI_Allreduce(&mine, &every, 1, MPI_INT, MPI_LAND, MPI_COMM_WORLD);
    return every != 0;
  }
  void abort() override { PMPI_Abort(MPI_COMM_WORLD, 1); }

 private:
  int rank_ = 0, size_ = 1, local_size_ = 1;
};

/// Started by mpirun (OpenMPI) or another PMI launcher.
bool under_mpi_launcher() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"}) {
    if (std::getenv(name) != nullptr) return true;
  }
  return false;
}

}  // namespace
#endif

std::unique_ptr<BatchTransport> make_batch_transport(int* argc, char*** argv) {
#ifdef GEO_HAVE_MPI
  if (under_mpi_launcher()) return std::make_unique<MpiTransport>(argc, argv);
#endif
  (void)argc;
  (void)argv;
  return std::make_unique<BatchTransport>();
}

}  // namespace geo
