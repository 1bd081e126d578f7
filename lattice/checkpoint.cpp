// Checkpoint and restart of lattice runs (format in lattice/checkpoint.hpp).
#include "lattice/checkpoint.hpp"

#include "io/hash.hpp"

#include <fcntl.h>
#include <omp.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace tearlab::lattice {

namespace fs = std::filesystem;

namespace {

constexpr char kMagic[16] = "TEARLAB-LATCKPT";  // 15 characters and the terminating NUL
using io::kByteOrderMark;
constexpr std::uint32_t kTagModel = io::four_cc("MODL"), kTagDynamics = io::four_cc("DYNA"),
                        kTagLoop = io::four_cc("LOOP"), kTagEnd = io::four_cc("END ");

using Fnv = io::Fnv1a64;

std::string errno_text(const char* call) { return std::string(call) + ": " + std::strerror(errno); }

// ------------------------------------------------------------------ writing

/// Buffered writer to a file descriptor that hashes every byte it writes.
class Writer {
 public:
  Writer(int fd, const fs::path& path) : fd_(fd), path_(path) { buf_.reserve(kBuf); }

  void bytes(const void* p, std::size_t n) {
    hash_.add(p, n);
    size_ += n;
    const auto* c = static_cast<const char*>(p);
    if (buf_.size() + n > kBuf) flush();
    if (n >= kBuf) {
      write_all(c, n);
      return;
    }
    buf_.insert(buf_.end(), c, c + n);
  }
  template <class T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes(&v, sizeof v);
  }
  void u32(std::uint32_t v) { pod(v); }
  void u64(std::uint64_t v) { pod(v); }
  void i64(std::int64_t v) { pod(v); }
  void f64(double v) { pod(v); }
  void vec3(const Vec3& v) { bytes(v.data(), 3 * sizeof(double)); }
  /// rows, cols, then the column-major elements.
  template <class M>
  void matrix(const M& a) {
    u64(static_cast<std::uint64_t>(a.rows()));
    u64(static_cast<std::uint64_t>(a.cols()));
    bytes(a.data(), static_cast<std::size_t>(a.size()) * sizeof(double));
  }
  void pairs(const std::vector<contact::IndexPair>& v) {
    u64(v.size());
    for (const contact::IndexPair& p : v) {
      pod(static_cast<std::int32_t>(p.i));
      pod(static_cast<std::int32_t>(p.j));
    }
  }
  /// Writes the checksum (not itself hashed), flushes, and puts the file size into the field at
  /// `size_offset` (written as zeros, and hashed as zeros).
  void finish(std::size_t size_offset) {
    const std::uint64_t h = hash_.h;
    const auto* c = reinterpret_cast<const char*>(&h);
    buf_.insert(buf_.end(), c, c + sizeof h);
    size_ += sizeof h;
    flush();
    const std::uint64_t total = size_;
    if (::pwrite(fd_, &total, sizeof total, static_cast<off_t>(size_offset)) != static_cast<ssize_t>(sizeof total))
      throw std::runtime_error(path_.string() + ": " + errno_text("pwrite"));
  }

 private:
  static constexpr std::size_t kBuf = std::size_t{1} << 20;
  void flush() {
    write_all(buf_.data(), buf_.size());
    buf_.clear();
  }
  void write_all(const char* p, std::size_t n) {
    while (n > 0) {
      const ssize_t w = ::write(fd_, p, n);
      if (w < 0) {
        if (errno == EINTR) continue;
        throw std::runtime_error(path_.string() + ": " + errno_text("write"));
      }
      p += w;
      n -= static_cast<std::size_t>(w);
    }
  }
  int fd_;
  fs::path path_;
  std::vector<char> buf_;
  Fnv hash_;
  std::uint64_t size_ = 0;
};

/// Offset of the file-size field: after the magic, the byte-order mark and the version.
constexpr std::size_t kSizeOffset = sizeof kMagic + 2 * sizeof(std::uint32_t);

void write_reaction(Writer& w, const contact::ToolReaction& r) {
  w.vec3(r.force);
  w.f64(r.work);
  w.f64(r.friction_loss);
  w.f64(r.damping_loss);
  w.i64(r.contacts);
  w.i64(r.sliding);
}

void write_payload(Writer& w, const Dynamics& dyn, const RunLoopState& loop) {
  const Model& m = dyn.model();
  w.u32(kTagModel);
  w.matrix(m.X);
  w.matrix(m.V);
  w.matrix(m.W);
  w.matrix(m.Q);
  w.u64(m.fixed.size());
  w.bytes(m.fixed.data(), m.fixed.size());
  w.u64(m.bonds.size());
  for (const BondRecord& r : m.bonds) {
    const Bond b = m.bond(r);  // the format holds every bond's directors (and n0)
    w.pod(b.i);
    w.pod(b.j);
    for (double x : {b.L0, b.L0_ref, b.k_n, b.k_s, b.k_b, b.k_t, b.M_p}) w.f64(x);
    for (const Vec3* v : {&b.d_i, &b.d_j, &b.e_i, &b.e_j, &b.n0}) w.vec3(*v);
    w.f64(b.plastic_work);
    w.f64(b.break_time);
    w.pod(b.mode);
    w.pod(static_cast<std::uint8_t>(b.rotated ? 1 : 0));
  }
  std::vector<std::pair<std::uint64_t, double>> rr(m.reduced_range.begin(), m.reduced_range.end());
  std::sort(rr.begin(), rr.end());
  w.u64(rr.size());
  for (const auto& [k, r] : rr) {
    w.u64(k);
    w.f64(r);
  }

  const DynamicsState s = dyn.state();
  w.u32(kTagDynamics);
  w.f64(s.time);
  w.i64(s.steps);
  w.matrix(s.F);
  w.matrix(s.T);
  w.matrix(s.hist_tool);
  w.matrix(s.hist_sub);
  w.pairs(s.excluded);
  w.pod(static_cast<std::uint8_t>(s.verlet.valid ? 1 : 0));
  w.i64(s.verlet.rebuilds);
  w.matrix(s.verlet.reference);
  w.pairs(s.verlet.pairs);
  write_reaction(w, s.tool_reaction);
  write_reaction(w, s.substrate_reaction);
  const ForceSummary& l = s.last;
  for (double x : {l.bond_energy.axial, l.bond_energy.shear, l.bond_energy.bending, l.bond_energy.torsion,
                   l.repulsion_energy, l.plastic_work, l.fracture_energy})
    w.f64(x);
  w.u64(l.broken.size());
  for (int b : l.broken) w.pod(static_cast<std::int32_t>(b));
  for (double x : {s.plastic, s.fracture, s.damping, s.initial}) w.f64(x);
  w.u64(s.pending_breaks.size());
  for (const BreakEvent& e : s.pending_breaks) {
    w.pod(static_cast<std::int32_t>(e.bond));
    w.f64(e.time);
    w.pod(static_cast<std::int32_t>(e.mode));
  }
  w.i64(s.broken_total);

  w.u32(kTagLoop);
  w.f64(loop.next_history);
  w.f64(loop.next_frame);
  w.f64(loop.next_checkpoint);
  w.i64(loop.intact_bond_updates);
  w.u32(kTagEnd);
}

void fsync_directory(const fs::path& dir, const fs::path& target) {
  const int dfd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0) throw std::runtime_error(target.string() + ": " + errno_text("open (directory)"));
  const int rc = ::fsync(dfd);
  const int err = errno;
  ::close(dfd);
  if (rc != 0) {
    errno = err;
    throw std::runtime_error(target.string() + ": " + errno_text("fsync (directory)"));
  }
}

// ------------------------------------------------------------------ reading

/// Reader of a checkpoint file that hashes every byte it reads and refuses to read (or allocate)
/// past the end of the file.
class Reader {
 public:
  explicit Reader(const fs::path& path) : path_(path), in_(path, std::ios::binary) {
    std::error_code ec;
    if (!fs::exists(path, ec)) throw CheckpointError(path, "no checkpoint file (the run wrote none yet?)");
    if (!in_) throw CheckpointError(path, "cannot open the checkpoint file for reading");
    const auto size = fs::file_size(path, ec);
    if (ec) throw CheckpointError(path, "cannot determine the size of the checkpoint file: " + ec.message());
    size_ = remaining_ = static_cast<std::uint64_t>(size);
  }

  void bytes(void* p, std::size_t n) {
    if (n > remaining_) throw truncated();
    in_.read(static_cast<char*>(p), static_cast<std::streamsize>(n));
    if (!in_) throw truncated();
    hash_.add(p, n);
    remaining_ -= n;
  }
  template <class T>
  T pod() {
    static_assert(std::is_trivially_copyable_v<T>);
    T v;
    bytes(&v, sizeof v);
    return v;
  }
  std::uint32_t u32() { return pod<std::uint32_t>(); }
  std::uint64_t u64() { return pod<std::uint64_t>(); }
  std::int64_t i64() { return pod<std::int64_t>(); }
  double f64() { return pod<double>(); }
  Vec3 vec3() {
    Vec3 v;
    bytes(v.data(), 3 * sizeof(double));
    return v;
  }
  /// An element count whose elements (of `elem_size` bytes each) must fit in the rest of the file.
  std::size_t count(std::size_t elem_size, const char* what) {
    const std::uint64_t c = u64();
    if (elem_size > 0 && c > remaining_ / elem_size)
      throw CheckpointError(path_, std::string("corrupt checkpoint: the count of ") + what + " (" +
                                       std::to_string(c) + ") exceeds the file size");
    return static_cast<std::size_t>(c);
  }
  /// A rows x cols matrix with the given number of rows and columns.
  template <class M>
  void matrix(M& a, Eigen::Index rows, Eigen::Index cols, const char* what) {
    const std::uint64_t r = u64(), c = u64();
    if (r != static_cast<std::uint64_t>(rows) || c != static_cast<std::uint64_t>(cols))
      throw CheckpointError(path_, std::string("corrupt checkpoint: ") + what + " is " + std::to_string(r) + " x " +
                                       std::to_string(c) + ", expected " + std::to_string(rows) + " x " +
                                       std::to_string(cols));
    if (static_cast<std::uint64_t>(rows * cols) > remaining_ / sizeof(double)) throw truncated();
    a.resize(rows, cols);
    bytes(a.data(), static_cast<std::size_t>(a.size()) * sizeof(double));
  }
  std::vector<contact::IndexPair> pairs(const char* what) {
    std::vector<contact::IndexPair> v(count(8, what));
    for (contact::IndexPair& p : v) {
      p.i = pod<std::int32_t>();
      p.j = pod<std::int32_t>();
    }
    return v;
  }
  void expect_tag(std::uint32_t t, const char* section) {
    if (u32() != t)
      throw CheckpointError(path_, std::string("corrupt checkpoint: section '") + section + "' not found where expected");
  }
  /// The file-size field: read as is, hashed as zeros (see Writer::finish).
  std::uint64_t size_field() {
    std::uint64_t v = 0;
    if (sizeof v > remaining_) throw truncated();
    in_.read(reinterpret_cast<char*>(&v), sizeof v);
    if (!in_) throw truncated();
    const std::uint64_t zero = 0;
    hash_.add(&zero, sizeof zero);
    remaining_ -= sizeof v;
    return v;
  }
  std::uint64_t file_size() const { return size_; }
  std::uint64_t hash() const { return hash_.h; }
  std::uint64_t remaining() const { return remaining_; }
  const fs::path& path() const { return path_; }
  CheckpointError truncated() const {
    return CheckpointError(path_, "truncated or corrupt checkpoint file (it ends before its data do)");
  }

 private:
  fs::path path_;
  std::ifstream in_;
  std::uint64_t size_ = 0, remaining_ = 0;
  Fnv hash_;
};

CheckpointInfo read_header(Reader& r) {
  char magic[sizeof kMagic];
  try {
    r.bytes(magic, sizeof magic);
  } catch (const CheckpointError&) {
    throw CheckpointError(r.path(), "not a tearlab lattice checkpoint (file too short)");
  }
  if (std::memcmp(magic, kMagic, sizeof kMagic) != 0)
    throw CheckpointError(r.path(), "not a tearlab lattice checkpoint (wrong magic string)");
  if (r.u32() != kByteOrderMark)
    throw CheckpointError(r.path(), "checkpoint written on a machine of another byte order");
  CheckpointInfo h;
  h.version = r.u32();
  if (h.version != kCheckpointVersion)
    throw CheckpointError(r.path(), "checkpoint format version " + std::to_string(h.version) +
                                        ", this tearlab reads version " + std::to_string(kCheckpointVersion));
  const std::uint64_t size = r.size_field();
  if (size > r.file_size())
    throw CheckpointError(r.path(), "truncated checkpoint file (" + std::to_string(r.file_size()) + " of its " +
                                        std::to_string(size) + " bytes)");
  if (size < r.file_size())
    throw CheckpointError(r.path(), "corrupt checkpoint file (" + std::to_string(r.file_size()) +
                                        " bytes, its header says " + std::to_string(size) + ")");
  h.scenario_hash = r.u64();
  h.reference_fingerprint = r.u64();
  h.sites = r.i64();
  h.bonds = r.i64();
  h.steps = r.i64();
  h.time = r.f64();
  h.dt = r.f64();
  h.threads = r.pod<std::int32_t>();
  return h;
}

contact::ToolReaction read_reaction(Reader& r) {
  contact::ToolReaction t;
  t.force = r.vec3();
  t.work = r.f64();
  t.friction_loss = r.f64();
  t.damping_loss = r.f64();
  t.contacts = static_cast<long>(r.i64());
  t.sliding = static_cast<long>(r.i64());
  return t;
}

/// The Model's mutable state as stored in the file.
struct ModelData {
  Eigen::Matrix3Xd X, V, W;
  Eigen::Matrix4Xd Q;
  std::vector<std::uint8_t> fixed;
  std::vector<Bond> bonds;
  std::vector<std::pair<std::uint64_t, double>> reduced_range;
};

constexpr std::size_t kBondBytes = 2 * 4 + 7 * 8 + 15 * 8 + 2 * 8 + 1 + 1;
// Tripwires: a field added to these structs must be added to the checkpoint (write_payload,
// load_checkpoint) with a new kCheckpointVersion, then the sizes here updated.
static_assert(sizeof(Bond) == 208, "Bond changed: update the lattice checkpoint format");
// BondRecord is not written as such (write_payload writes each bond's Bond, Model::bond()), but a
// field added to it must be written and read back too.
static_assert(sizeof(BondRecord) == 104, "BondRecord changed: update write_payload and load_checkpoint");
static_assert(sizeof(contact::ToolReaction) == 64, "ToolReaction changed: update the lattice checkpoint format");
static_assert(sizeof(BreakEvent) == 24, "BreakEvent changed: update the lattice checkpoint format");

std::string hex(std::uint64_t v) {
  char b[19];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(v));
  return b;
}

}  // namespace

CheckpointError::CheckpointError(const fs::path& path, const std::string& reason)
    : std::runtime_error(path.string() + ": " + reason), path_(path), reason_(reason) {}

std::uint64_t checkpoint_hash(std::string_view bytes) { return io::fnv1a64(bytes); }

std::uint64_t reference_fingerprint(const Model& m) {
  Fnv f;
  f.add_pod(static_cast<std::int64_t>(m.n));
  f.add(m.X_ref.data(), static_cast<std::size_t>(m.X_ref.size()) * sizeof(double));
  f.add(m.mass.data(), static_cast<std::size_t>(m.mass.size()) * sizeof(double));
  f.add(m.inertia.data(), static_cast<std::size_t>(m.inertia.size()) * sizeof(double));
  f.add(m.fixed.data(), m.fixed.size());
  for (const BondRecord& r : m.bonds) {
    const Bond b = m.bond(r);
    f.add_pod(b.i);
    f.add_pod(b.j);
    for (double x : {b.L0_ref, b.k_n, b.k_s, b.k_b, b.k_t, b.M_p}) f.add_pod(x);
    f.add(b.n0.data(), 3 * sizeof(double));
  }
  return f.h;
}

void write_checkpoint(const fs::path& path, std::uint64_t scenario_hash, const Dynamics& dyn,
                      const RunLoopState& loop, bool sync) {
  static std::atomic<unsigned long> counter{0};
  const fs::path dir = path.parent_path();
  const fs::path tmp = dir / ("." + path.filename().string() + ".tmp." + std::to_string(::getpid()) + "." +
                              std::to_string(counter++));
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) throw std::runtime_error(path.string() + ": " + errno_text("open (temporary file)"));
  try {
    Writer w(fd, path);
    const Model& m = dyn.model();
    w.bytes(kMagic, sizeof kMagic);
    w.u32(kByteOrderMark);
    w.u32(kCheckpointVersion);
    w.u64(0);  // file size, filled in by finish()
    w.u64(scenario_hash);
    w.u64(reference_fingerprint(m));
    w.i64(m.n);
    w.i64(static_cast<std::int64_t>(m.bonds.size()));
    w.i64(dyn.steps());
    w.f64(dyn.time());
    w.f64(dyn.params().dt);
    w.pod(static_cast<std::int32_t>(omp_get_max_threads()));
    write_payload(w, dyn, loop);
    w.finish(kSizeOffset);
    if (sync && ::fsync(fd) != 0) throw std::runtime_error(path.string() + ": " + errno_text("fsync"));
    if (::close(fd) != 0) {
      const int err = errno;
      ::unlink(tmp.c_str());
      errno = err;
      throw std::runtime_error(path.string() + ": " + errno_text("close"));
    }
  } catch (...) {
    ::close(fd);  // may fail with EBADF after a failed close above; harmless
    ::unlink(tmp.c_str());
    throw;
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    errno = err;
    throw std::runtime_error(path.string() + ": " + errno_text("rename"));
  }
  if (sync) fsync_directory(dir, path);
}

CheckpointInfo read_checkpoint_info(const fs::path& path) {
  Reader r(path);
  return read_header(r);
}

CheckpointInfo verify_checkpoint(const fs::path& path) {
  Reader r(path);
  const CheckpointInfo h = read_header(r);
  constexpr std::size_t kTail = sizeof(std::uint32_t) + sizeof(std::uint64_t);  // end tag, checksum
  if (r.remaining() < kTail) throw r.truncated();
  std::vector<char> chunk(std::size_t{1} << 20);
  std::uint64_t left = r.remaining() - kTail;
  while (left > 0) {
    const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(left, chunk.size()));
    r.bytes(chunk.data(), n);
    left -= n;
  }
  const std::uint32_t last_tag = r.u32();
  const std::uint64_t expect = r.hash();
  if (r.u64() != expect) throw CheckpointError(path, "corrupt checkpoint (checksum mismatch)");
  if (last_tag != kTagEnd) throw CheckpointError(path, "corrupt checkpoint (no end marker)");
  return h;
}

CheckpointInfo load_checkpoint(const fs::path& path, std::uint64_t scenario_hash, Dynamics& dyn,
                               RunLoopState& loop) {
  Reader r(path);
  const CheckpointInfo h = read_header(r);
  Model& m = dyn.model();
  if (h.scenario_hash != scenario_hash)
    throw CheckpointError(path, "written for another scenario (scenario hash " + hex(h.scenario_hash) +
                                    ", the resolved scenario has " + hex(scenario_hash) + ")");
  if (h.sites != m.n || h.bonds != static_cast<std::int64_t>(m.bonds.size()))
    throw CheckpointError(path, "written for a lattice of " + std::to_string(h.sites) + " sites and " +
                                    std::to_string(h.bonds) + " bonds, the scenario gives " + std::to_string(m.n) +
                                    " sites and " + std::to_string(m.bonds.size()) + " bonds");
  if (h.reference_fingerprint != reference_fingerprint(m))
    throw CheckpointError(path, "written for another reference lattice (same counts, different sites or bond "
                                "constants: a tearlab built with other lattice code?)");
  if (std::memcmp(&h.dt, &dyn.params().dt, sizeof h.dt) != 0)
    throw CheckpointError(path, "written with time step " + std::to_string(h.dt) + ", the scenario gives " +
                                    std::to_string(dyn.params().dt));
  if (!(h.steps >= 0) || !std::isfinite(h.time))
    throw CheckpointError(path, "corrupt checkpoint header (step count or time)");

  const auto n = static_cast<Eigen::Index>(m.n);
  ModelData md;
  DynamicsState s;
  RunLoopState lp;
  r.expect_tag(kTagModel, "model");
  r.matrix(md.X, 3, n, "X");
  r.matrix(md.V, 3, n, "V");
  r.matrix(md.W, 3, n, "W");
  r.matrix(md.Q, 4, n, "Q");
  md.fixed.resize(r.count(1, "fixed flags"));
  if (md.fixed.size() != static_cast<std::size_t>(m.n))
    throw CheckpointError(path, "corrupt checkpoint: " + std::to_string(md.fixed.size()) + " fixed flags for " +
                                    std::to_string(m.n) + " sites");
  r.bytes(md.fixed.data(), md.fixed.size());
  md.bonds.resize(r.count(kBondBytes, "bonds"));
  if (md.bonds.size() != m.bonds.size())
    throw CheckpointError(path, "corrupt checkpoint: " + std::to_string(md.bonds.size()) + " bonds stored for " +
                                    std::to_string(m.bonds.size()));
  for (Bond& b : md.bonds) {
    b.i = r.pod<std::int32_t>();
    b.j = r.pod<std::int32_t>();
    for (double* x : {&b.L0, &b.L0_ref, &b.k_n, &b.k_s, &b.k_b, &b.k_t, &b.M_p}) *x = r.f64();
    for (Vec3* v : {&b.d_i, &b.d_j, &b.e_i, &b.e_j, &b.n0}) *v = r.vec3();
    b.plastic_work = r.f64();
    b.break_time = r.f64();
    b.mode = r.pod<std::int8_t>();
    b.rotated = r.pod<std::uint8_t>() != 0;
  }
  md.reduced_range.resize(r.count(16, "reduced repulsion ranges"));
  for (auto& [k, v] : md.reduced_range) {
    k = r.u64();
    v = r.f64();
  }

  r.expect_tag(kTagDynamics, "dynamics");
  s.time = r.f64();
  s.steps = r.i64();
  r.matrix(s.F, 3, n, "F");
  r.matrix(s.T, 3, n, "T");
  r.matrix(s.hist_tool, 3, n, "the tool contact history");
  r.matrix(s.hist_sub, 3, n, "the substrate contact history");
  s.excluded = r.pairs("excluded pairs");
  s.verlet.valid = r.pod<std::uint8_t>() != 0;
  s.verlet.rebuilds = r.i64();
  {
    const std::uint64_t rows = r.u64(), cols = r.u64();
    if (rows != 3 || (cols != 0 && cols != static_cast<std::uint64_t>(n)) || cols > r.remaining() / 24)
      throw CheckpointError(path, "corrupt checkpoint: neighbour list reference of " + std::to_string(rows) + " x " +
                                      std::to_string(cols));
    s.verlet.reference.resize(3, static_cast<Eigen::Index>(cols));
    r.bytes(s.verlet.reference.data(), static_cast<std::size_t>(s.verlet.reference.size()) * sizeof(double));
  }
  s.verlet.pairs = r.pairs("neighbour pairs");
  s.tool_reaction = read_reaction(r);
  s.substrate_reaction = read_reaction(r);
  ForceSummary& l = s.last;
  for (double* x : {&l.bond_energy.axial, &l.bond_energy.shear, &l.bond_energy.bending, &l.bond_energy.torsion,
                    &l.repulsion_energy, &l.plastic_work, &l.fracture_energy})
    *x = r.f64();
  l.broken.resize(r.count(4, "broken bonds of the last evaluation"));
  for (int& b : l.broken) b = r.pod<std::int32_t>();
  for (double* x : {&s.plastic, &s.fracture, &s.damping, &s.initial}) *x = r.f64();
  s.pending_breaks.resize(r.count(16, "pending breaks"));
  for (BreakEvent& e : s.pending_breaks) {
    e.bond = r.pod<std::int32_t>();
    e.time = r.f64();
    e.mode = r.pod<std::int32_t>();
  }
  s.broken_total = r.i64();

  r.expect_tag(kTagLoop, "loop");
  lp.next_history = r.f64();
  lp.next_frame = r.f64();
  lp.next_checkpoint = r.f64();
  lp.intact_bond_updates = r.i64();
  r.expect_tag(kTagEnd, "end");
  const std::uint64_t expect = r.hash();
  if (r.u64() != expect) throw CheckpointError(path, "corrupt checkpoint (checksum mismatch)");
  if (r.remaining() != 0) throw CheckpointError(path, "corrupt checkpoint (trailing bytes after the checksum)");

  // Consistency of the (checksummed) content with the model and with itself.
  if (s.time != h.time || s.steps != h.steps)
    throw CheckpointError(path, "corrupt checkpoint: header and dynamics disagree on the time");
  for (std::size_t b = 0; b < md.bonds.size(); ++b)
    if (md.bonds[b].i != m.bonds[b].i || md.bonds[b].j != m.bonds[b].j)
      throw CheckpointError(path, "corrupt checkpoint: bond " + std::to_string(b) + " joins other sites");

  try {
    dyn.restore(std::move(s));  // validates everything before it changes anything
  } catch (const std::exception& e) {
    throw CheckpointError(path, std::string("corrupt checkpoint: ") + e.what());
  }
  m.X = std::move(md.X);
  m.V = std::move(md.V);
  m.W = std::move(md.W);
  m.Q = std::move(md.Q);
  m.fixed = std::move(md.fixed);
  m.bond_frames.clear();
  for (std::size_t b = 0; b < md.bonds.size(); ++b) {
    BondRecord& rec = m.bonds[b];  // i, j and the constants are the model's (checked by the fingerprint)
    rec.frame = -1;
    rec.journal_mark = 0;
    m.store_bond(rec, md.bonds[b]);
  }
  m.reduced_range.clear();
  m.reduced_range.reserve(md.reduced_range.size());
  for (const auto& [k, v] : md.reduced_range) m.reduced_range.emplace(k, v);
  loop = lp;
  return h;
}

}  // namespace tearlab::lattice
