// rt::Communicator and rt::HaloExchange over MPI (see mpi_communicator.hpp).
#include "runtime/mpi/mpi_communicator.hpp"

#include <fmt/format.h>

#include <array>
#include <chrono>
#include <map>
#include <stdexcept>
#include <vector>

namespace hjc::mpi {
namespace {

void check(int rc, const char* what) {
  if (rc == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING];
  int len = 0;
  MPI_Error_string(rc, text, &len);
  throw std::runtime_error(fmt::format("MPI: {} failed: {}", what, std::string(text, static_cast<std::size_t>(len))));
}

/// The halos of one rank's part over a Cartesian communicator. For each
/// split axis: the two neighbours, and per element size the four subarray
/// types (send to low, receive from low, send to high, receive from high),
/// each spanning the whole part on the other axes.
class MpiHalos final : public rt::HaloExchange {
 public:
  MpiHalos(MPI_Comm comm, const rt::Grid& part, const rt::Decomposition& d) : d_(d) {
    const int dims = d.dims;
    std::array<int, rt::kMaxDims> ranks{}, periods{};
    for (int k = 0; k < dims; ++k) {
      ranks[static_cast<std::size_t>(k)] = d.ranks[static_cast<std::size_t>(k)];
      periods[static_cast<std::size_t>(k)] = d.periodic[static_cast<std::size_t>(k)] ? 1 : 0;
    }
    check(MPI_Cart_create(comm, dims, ranks.data(), periods.data(), 0, &cart_), "MPI_Cart_create");
    int me = 0;
    MPI_Comm_rank(cart_, &me);
    std::array<int, rt::kMaxDims> coords{};
    MPI_Cart_coords(cart_, me, dims, coords.data());
    for (int k = 0; k < dims; ++k)
      if (coords[static_cast<std::size_t>(k)] != d.coords[static_cast<std::size_t>(k)])
        throw std::logic_error("MPI_Cart_create placed this rank elsewhere than the decomposition");
    for (int k = 0; k < dims; ++k) {
      sizes_[static_cast<std::size_t>(k)] = static_cast<int>(part.extent(k));
      if (d.ranks[static_cast<std::size_t>(k)] > 1) {
        Axis a;
        a.axis = k;
        MPI_Cart_shift(cart_, k, 1, &a.low, &a.high);
        axes_.push_back(a);
      }
    }
    std::size_t face = 1;
    bytes_ = 0;
    for (const Axis& a : axes_) {
      face = part.size() / part.extent(a.axis);
      const std::size_t layers = d.halo_lo[static_cast<std::size_t>(a.axis)] + d.halo_hi[static_cast<std::size_t>(a.axis)];
      bytes_ += face * layers * sizeof(double);
    }
  }
  ~MpiHalos() override {
    for (auto& [size, types] : types_)
      for (auto& per_axis : types)
        for (MPI_Datatype& t : per_axis)
          if (t != MPI_DATATYPE_NULL) MPI_Type_free(&t);
    int finalized = 0;
    MPI_Finalized(&finalized);
    if (!finalized && cart_ != MPI_COMM_NULL) MPI_Comm_free(&cart_);
  }

  void exchange(void* values, std::size_t element_bytes) override {
    start(values, element_bytes);
    finish();
  }
  void start(void* values, std::size_t element_bytes) override {
    const auto started = std::chrono::steady_clock::now();
    if (pending_) throw std::logic_error("halo exchange: started twice");
    values_ = values;
    types_now_ = &types_for(element_bytes);
    in_flight_ = 0;
    if (!axes_.empty()) post(0);
    pending_ = true;
    seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  }
  bool advance() override {
    const auto started = std::chrono::steady_clock::now();
    if (!pending_) throw std::logic_error("halo exchange: advanced before it started");
    bool posted = false;
    if (in_flight_ < axes_.size()) {
      check(MPI_Waitall(4, req_, MPI_STATUSES_IGNORE), "MPI_Waitall");
      if (++in_flight_ < axes_.size()) {
        post(in_flight_);
        posted = true;
      }
    }
    seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return posted;
  }
  void finish() override {
    if (!pending_) throw std::logic_error("halo exchange: finished before it started");
    while (advance()) {
    }
    pending_ = false;
  }
  void poll() override {
    if (!pending_ || in_flight_ >= axes_.size()) return;
    int done = 0;
    MPI_Testall(4, req_, &done, MPI_STATUSES_IGNORE);
  }
  std::size_t bytes_per_exchange() const override { return bytes_; }

  /// The four messages of split axis i (into req_): receive the low halo
  /// from the low neighbour (who sends its top owned layers up), and alike.
  void post(std::size_t i) {
    const Axis& a = axes_[i];
    const auto& t = (*types_now_)[i];
    const int tag = 100 + a.axis * 2;
    check(MPI_Irecv(values_, 1, t[1], a.low, tag, cart_, &req_[0]), "MPI_Irecv");
    check(MPI_Irecv(values_, 1, t[3], a.high, tag + 1, cart_, &req_[1]), "MPI_Irecv");
    check(MPI_Isend(values_, 1, t[2], a.high, tag, cart_, &req_[2]), "MPI_Isend");
    check(MPI_Isend(values_, 1, t[0], a.low, tag + 1, cart_, &req_[3]), "MPI_Isend");
  }
  double seconds() const override { return seconds_; }

 private:
  struct Axis {
    int axis = 0, low = MPI_PROC_NULL, high = MPI_PROC_NULL;
  };
  using Types = std::vector<std::array<MPI_Datatype, 4>>;

  std::vector<std::array<MPI_Datatype, 4>>& types_for(std::size_t element_bytes) {
    auto it = types_.find(element_bytes);
    if (it != types_.end()) return it->second;
    MPI_Datatype base = element_bytes == 8 ? MPI_DOUBLE : element_bytes == 4 ? MPI_FLOAT : MPI_BYTE;
    if (element_bytes != 8 && element_bytes != 4 && element_bytes != 1)
      throw std::logic_error("halo exchange: elements of 1, 4 or 8 bytes");
    Types t;
    for (const Axis& a : axes_) {
      const auto ku = static_cast<std::size_t>(a.axis);
      const int lo = static_cast<int>(d_.halo_lo[ku]), hi = static_cast<int>(d_.halo_hi[ku]);
      const int owned = static_cast<int>(d_.count[ku]), w = static_cast<int>(rt::kGhostWidth);
      // {start, width} along the axis: send low, receive low, send high, receive high
      const int regions[4][2] = {{lo, lo ? w : 0}, {0, lo}, {lo + owned - w, hi ? w : 0}, {lo + owned, hi}};
      std::array<MPI_Datatype, 4> four{};
      for (int r = 0; r < 4; ++r) {
        if (regions[r][1] == 0) {  // no neighbour there: an empty message to MPI_PROC_NULL
          check(MPI_Type_contiguous(0, base, &four[static_cast<std::size_t>(r)]), "MPI_Type_contiguous");
        } else {
          std::array<int, rt::kMaxDims> sub = sizes_, starts{};
          sub[ku] = regions[r][1];
          starts[ku] = regions[r][0];
          check(MPI_Type_create_subarray(d_.dims, sizes_.data(), sub.data(), starts.data(), MPI_ORDER_C, base,
                                         &four[static_cast<std::size_t>(r)]),
                "MPI_Type_create_subarray");
        }
        check(MPI_Type_commit(&four[static_cast<std::size_t>(r)]), "MPI_Type_commit");
      }
      t.push_back(four);
    }
    return types_.emplace(element_bytes, std::move(t)).first->second;
  }

  rt::Decomposition d_;
  MPI_Comm cart_ = MPI_COMM_NULL;
  std::array<int, rt::kMaxDims> sizes_{};
  std::vector<Axis> axes_;
  std::map<std::size_t, Types> types_;
  std::size_t bytes_ = 0;
  double seconds_ = 0;
  // the exchange in flight (start() .. finish())
  bool pending_ = false;
  std::size_t in_flight_ = 0;  // the split axis whose messages travel (axes_.size(): none)
  void* values_ = nullptr;
  const Types* types_now_ = nullptr;
  MPI_Request req_[4]{MPI_REQUEST_NULL, MPI_REQUEST_NULL, MPI_REQUEST_NULL, MPI_REQUEST_NULL};
};

class MpiCommunicator final : public rt::Communicator {
 public:
  explicit MpiCommunicator(MPI_Comm comm) {
    check(MPI_Comm_dup(comm, &comm_), "MPI_Comm_dup");
    MPI_Comm_rank(comm_, &rank_);
    MPI_Comm_size(comm_, &size_);
  }
  ~MpiCommunicator() override {
    int finalized = 0;
    MPI_Finalized(&finalized);
    if (!finalized) MPI_Comm_free(&comm_);
  }
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void min(std::span<double> v) const override {
    check(MPI_Allreduce(MPI_IN_PLACE, v.data(), static_cast<int>(v.size()), MPI_DOUBLE, MPI_MIN, comm_), "MPI_Allreduce");
  }
  void max(std::span<double> v) const override {
    check(MPI_Allreduce(MPI_IN_PLACE, v.data(), static_cast<int>(v.size()), MPI_DOUBLE, MPI_MAX, comm_), "MPI_Allreduce");
  }
  void sum(std::span<std::uint64_t> v) const override {
    check(MPI_Allreduce(MPI_IN_PLACE, v.data(), static_cast<int>(v.size()), MPI_UINT64_T, MPI_SUM, comm_),
          "MPI_Allreduce");
  }
  void broadcast(std::string& text, int root) const override {
    unsigned long long n = text.size();
    check(MPI_Bcast(&n, 1, MPI_UNSIGNED_LONG_LONG, root, comm_), "MPI_Bcast");
    text.resize(n);
    if (n) check(MPI_Bcast(text.data(), static_cast<int>(n), MPI_CHAR, root, comm_), "MPI_Bcast");
  }
  std::unique_ptr<rt::HaloExchange> halos(const rt::Grid& part, const rt::Decomposition& d) const override {
    return std::make_unique<MpiHalos>(comm_, part, d);
  }
  const void* native() const override { return &comm_; }

 private:
  MPI_Comm comm_ = MPI_COMM_NULL;
  int rank_ = 0, size_ = 1;
};

}  // namespace

Session::Session(int* argc, char*** argv) {
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (initialized) return;
  int provided = 0;
  check(MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
  owns_ = true;
  // errors come back as codes (check() turns them into exceptions) instead of aborting
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
}

Session::~Session() {
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (owns_ && !finalized) MPI_Finalize();
}

int Session::rank() const {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

int Session::size() const {
  int s = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &s);
  return s;
}

std::shared_ptr<const rt::Communicator> communicator(MPI_Comm comm) { return std::make_shared<MpiCommunicator>(comm); }

}  // namespace hjc::mpi
